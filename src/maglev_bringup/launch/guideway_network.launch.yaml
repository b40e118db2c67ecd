# The maglev network over a flexible guideway stepped by its own node: the
# simulator (guideway_node:=true, lockstep), the guideway node and the PID
# nodes in one container. The scenario must name a staggered guideway.
#   ros2 launch maglev_bringup guideway_network.launch.yaml scenario:=ls20_girder_80kmh
# The run ends (and every node stops) when the simulator finishes.
launch:
- arg: {name: scenario, default: ls20_girder_80kmh, description: "packaged scenario name or YAML path (with a guideway)"}
- arg: {name: duration, default: "0.0", description: "s of simulated time; 0 = the scenario's"}
- arg: {name: gains, default: "", description: "gain set name or YAML path; empty = the vehicle's"}
- arg: {name: spans_period, default: "10", description: "control steps between /maglev/guideway/spans messages"}
- node:
    pkg: maglev_sim
    exec: guideway
    name: guideway
    output: screen
    param:
    - {name: scenario, value: $(var scenario)}
    - {name: duration, value: $(var duration)}
    - {name: spans_period, value: $(var spans_period)}
- node:
    pkg: maglev_control
    exec: pid_container
    name: pid_container_0
    output: screen
    param:
    - {name: gains, value: $(var gains)}
- node:
    pkg: maglev_sim
    exec: simulator
    name: simulator
    output: screen
    on_exit: shutdown
    param:
    - {name: scenario, value: $(var scenario)}
    - {name: duration, value: $(var duration)}
    - {name: guideway_node, value: true}

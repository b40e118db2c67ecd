# The maglev network for any vehicle: the simulator and the PID nodes of
# every control point, hosted in `containers` processes (composition).
#   ros2 launch maglev_bringup network.launch.yaml scenario:=ls20_german_high_80kmh
#   (foxglove:=true also serves the live topics on ws://127.0.0.1:8765 for Foxglove)
# The run ends (and every node stops) when the simulator finishes. The Foxglove
# bridge, an observer, runs at the lowest priority (see demo.launch.yaml).
launch:
- arg: {name: scenario, default: hs77_harmonic_600kmh, description: "packaged scenario name or YAML path"}
- arg: {name: mode, default: lockstep, description: "lockstep | realtime"}
- arg: {name: duration, default: "0.0", description: "s of simulated time; 0 = the scenario's"}
- arg: {name: gains, default: "", description: "gain set name or YAML path; empty = the vehicle's"}
- arg: {name: controller_params, default: "$(find-pkg-share maglev_bringup)/config/controllers.yaml",
        description: "ROS parameter file for the PID nodes (per-node gains)"}
- arg: {name: foxglove, default: "false", description: "true = also serve the live topics to Foxglove (foxglove_bridge)"}
- arg: {name: foxglove_address, default: 127.0.0.1, description: "address the Foxglove WebSocket server listens on"}
- arg: {name: foxglove_port, default: "8765", description: "port of the Foxglove WebSocket server"}
- arg: {name: observer_prefix, default: "python3 -m maglev_common.observer", description: "command the Foxglove bridge runs under; '' = none"}
- node:
    pkg: maglev_bringup
    exec: foxglove_bridge
    name: foxglove_bridge
    launch-prefix: $(var observer_prefix)
    output: screen
    if: $(var foxglove)
    param:
    - {name: address, value: $(var foxglove_address)}
    - {name: port, value: $(var foxglove_port)}
- node:
    pkg: maglev_control
    exec: pid_container
    name: pid_container_0
    output: screen
    param:
    - {name: partition, value: "0/2"}
    - {name: gains, value: $(var gains)}
    - {from: $(var controller_params)}
- node:
    pkg: maglev_control
    exec: pid_container
    name: pid_container_1
    output: screen
    param:
    - {name: partition, value: "1/2"}
    - {name: gains, value: $(var gains)}
    - {from: $(var controller_params)}
- node:
    pkg: maglev_sim
    exec: simulator
    name: simulator
    output: screen
    on_exit: shutdown
    param:
    - {name: scenario, value: $(var scenario)}
    - {name: mode, value: $(var mode)}
    - {name: duration, value: $(var duration)}

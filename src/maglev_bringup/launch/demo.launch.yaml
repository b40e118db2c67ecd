# The main job: the whole maglev network on one scenario, recorded to a bag.
#   ros2 launch maglev_bringup demo.launch.yaml bag:=/tmp/maglev_demo_bag
#   (foxglove:=true also serves the live topics on ws://127.0.0.1:8765 for Foxglove)
# Simulator (lockstep), every PID node (one container process), the DN/CDN
# monitor and a recorder of all topics. The simulator holds step 0 until the
# monitor and the recorder read its vibration topics, the PID container until
# the recorder reads its answers (the bag holds every step), and every node stops
# when the simulator finishes. The observers (monitor, recorder, Foxglove
# bridge) run at the lowest priority (nice 19) in the batch scheduling
# policy with the shortest scheduler slice (maglev_common.observer): a woken
# observer gives its core back to the control loop within 0.1 ms, yet it
# always gets some CPU (a recorder closes its bag on a busy machine too).
# Their results depend on the steps, never on when they ran. An empty
# observer_prefix:= runs them like any process. The recorder compresses its
# chunks with lz4 (bag_compression): zstd, rosbag2's default, took about 40 %
# of the recorder's CPU, which the loop then missed on a 2-core machine.
launch:
- arg: {name: scenario, default: hs77_demo_sections, description: "packaged scenario name or YAML path"}
- arg: {name: bag, description: "output bag directory (must not exist)"}
- arg: {name: duration, default: "0.0", description: "s of simulated time; 0 = the scenario's"}
- arg: {name: window, default: "4.0", description: "monitor window, s"}
- arg: {name: hop, default: "1.0", description: "monitor hop, s"}
- arg: {name: foxglove, default: "false", description: "true = also serve the live topics to Foxglove (foxglove_bridge)"}
- arg: {name: foxglove_address, default: 127.0.0.1, description: "address the Foxglove WebSocket server listens on"}
- arg: {name: foxglove_port, default: "8765", description: "port of the Foxglove WebSocket server"}
- arg: {name: observer_prefix, default: "python3 -m maglev_common.observer",
        description: "command the monitor, the recorder and the Foxglove bridge run under; '' = none"}
- arg: {name: bag_compression, default: lz4, description: "MCAP chunk compression of the bag: lz4, zstd or none"}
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
    pkg: maglev_monitor
    exec: monitor
    name: monitor
    launch-prefix: $(var observer_prefix)
    output: screen
    param:
    - {name: window, value: $(var window)}
    - {name: hop, value: $(var hop)}
- node:
    pkg: maglev_bag
    exec: recorder
    name: recorder
    launch-prefix: $(var observer_prefix)
    output: screen
    param:
    - {name: all, value: true}
    - {name: output, value: $(var bag)}
    - {name: compression, value: $(var bag_compression)}
- node:
    pkg: maglev_control
    exec: pid_container
    name: pid_container
    output: screen
    param:
    - name: wait_for_subscribers  # the simulator and the recorder on the answers, before the first frame
      value: 2
- node:
    pkg: maglev_sim
    exec: simulator
    name: simulator
    output: screen
    on_exit: shutdown
    param:
    - {name: scenario, value: $(var scenario)}
    - {name: duration, value: $(var duration)}
    - name: wait_for_subscribers  # monitor and recorder on the vibration, recorder on frames and clock
      value: [/maglev/body_accelerations:2, /maglev/magnet_forces:2, /maglev/sensors:2, /clock:1]

# Per-control-point gains of the PID nodes, as ROS parameters. Every node
# takes its defaults from the gain set of its vehicle (maglev_control/gains);
# a block here overrides them for one node, e.g.
#   /maglev/control/cp07_smag4L_rear:
#     ros__parameters:
#       kp: 9000.0
/**:
  ros__parameters: {}

# Default cascade PID gains for the hs77 vehicle (all control points of a
# kind share them). Checked stable for ems, ems_pm and ems_sc by
# `stability_check hs77`; kp must exceed about i0/delta0 (3.5e3 A/m).
description: hs77 defaults
control_period: 0.001
levitation: {kp: 8000.0, ki: 40000.0, kd: 90.0, ka: 0.0, kc: 300.0}
guidance: {kp: 8000.0, ki: 20000.0, kd: 40.0, ka: 0.0, kc: 60.0}
magnet_types:
  # the permanent magnet's extra air path roughly halves the coil inductance
  ems_pm: {levitation: {kc: 150.0}}

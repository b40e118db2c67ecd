# Default cascade PID gains for the ls20 vehicle (levitation only; lateral
# guidance is passive). kp must exceed about i0/delta0 (3.7e3 A/m).
description: ls20 defaults
control_period: 0.001
levitation: {kp: 15000.0, ki: 40000.0, kd: 60.0, ka: 0.0, kc: 300.0}
magnet_types:
  # the permanent magnet's extra air path cuts the inductance to about 1/3
  ems_pm: {levitation: {kc: 100.0}}

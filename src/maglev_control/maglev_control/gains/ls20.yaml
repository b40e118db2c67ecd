# Default cascade PID gains for the ls20 vehicle (levitation only; lateral
# guidance is passive). kp must exceed about i0/delta0 (3.7e3 A/m).
description: ls20 defaults
control_period: 0.001
levitation: {kp: 20000.0, ki: 60000.0, kd: 50.0, ka: 0.0, kc: 300.0}

description: hs77 at rest on a smooth guideway after a 1 mm rigid drop (equilibrium check)
vehicle: hs77
magnet_type: ems
speed_kmh: 0.0
duration: 3.0
initial_drop: 0.001

# ls20 crossing the seed 001 girder (three simply supported 25 m spans) from
# rigid ground: largest mid-span deflection and acceleration of the first
# span against speed (50-100 km/h) for the car-body loads of seed 003
# (24, 30 and 33 t). Seed 003 finds a few mm, growing with the load and
# nearly flat with speed, and bridge accelerations below 1 m/s^2.
#   ros2 run maglev_sim guideway_sweep ls20_girder_speed_load -o sweep_girder
base:
  vehicle: ls20
  guideway: ls20_girder
  guideway_start: 8.0
span: 0
speeds_kmh: [50.0, 60.0, 70.0, 80.0, 90.0, 100.0]
body: carbody
masses: [24000.0, 30000.0, 33000.0]

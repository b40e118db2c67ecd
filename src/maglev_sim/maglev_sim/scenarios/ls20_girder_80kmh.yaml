description: >-
  ls20 at 80 km/h over the German high-disturbance spectrum on seed 001's three 25 m box girders
  (7.47 Hz), starting on the first span in its static deflection; the guideway is stepped
  staggered (in-process, or by the guideway node with the simulator's guideway_node:=true)
vehicle: ls20
magnet_type: ems
speed_kmh: 80.0
duration: 3.0
guideway: ls20_girder
guideway_start: -10.0   # m: the vehicle (control points at -6..6 m) starts on span 1
track:
  components:
    - {type: german_spectrum, level: high, direction: vertical, seed: 1}
    - {type: german_spectrum, level: high, direction: lateral, seed: 2}

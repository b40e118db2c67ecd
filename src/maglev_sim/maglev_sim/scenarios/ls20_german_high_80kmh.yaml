description: ls20 at 80 km/h over the German high-disturbance spectrum (vertical and alignment)
vehicle: ls20
magnet_type: ems
speed_kmh: 80.0
duration: 10.0
track:
  components:
    - {type: german_spectrum, level: high, direction: vertical, seed: 1}
    - {type: german_spectrum, level: high, direction: lateral, seed: 2}

description: ls20 at 80 km/h over a 15 mm local dip (4 m long, both rails) of an otherwise smooth guideway
vehicle: ls20
magnet_type: ems
speed_kmh: 80.0
duration: 4.0
track:
  components:
    - {type: local_defect, position: 40.0, depth: 0.015, length: 4.0}

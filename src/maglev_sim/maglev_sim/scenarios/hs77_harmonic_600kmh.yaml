description: hs77 at 600 km/h over a 100 m vertical harmonic irregularity of 2 mm on both rails
vehicle: hs77
magnet_type: ems
speed_kmh: 600.0
duration: 10.0
track:
  components:
    - {type: harmonic, direction: vertical, wavelength: 100.0, amplitude: 0.002}

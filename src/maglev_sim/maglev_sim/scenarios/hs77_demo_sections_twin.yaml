description: >
  The linearised twin of the demo (hs77_demo_sections): magnet force and coil
  linearised at the operating point, so the response is linear by
  construction and any alarm the monitor raises on it is a false one.
  `ros2 run maglev_monitor truth hs77_demo_sections` runs both and compares.
model: linearised
vehicle: hs77
magnet_type: ems
speed_kmh: 600.0
duration: 22.0
track:
  components:
    - {type: harmonic, direction: vertical, wavelength: 80.0, amplitude: 0.003, start: 800.0, end: 1600.0}
    - {type: harmonic, direction: vertical, wavelength: 20.0, amplitude: 0.006, start: 2166.7, end: 3000.0}

description: >
  hs77 at 600 km/h over a smooth line with two irregular sections: 80 m
  waves of 3 mm from 800 to 1600 m (about 5-10 s) and 140 m waves of 3 mm
  from 2500 to 3200 m (about 15-19 s). Entering and leaving each section
  excites transient, modulated vibration that the monitor's CDN reads above
  0.1 and 0.2; the steady forced response inside a section and the smooth
  track in between read NORMAL.
vehicle: hs77
magnet_type: ems
speed_kmh: 600.0
duration: 22.0
track:
  components:
    - {type: harmonic, direction: vertical, wavelength: 80.0, amplitude: 0.003, start: 800.0, end: 1600.0}
    - {type: harmonic, direction: vertical, wavelength: 140.0, amplitude: 0.003, start: 2500.0, end: 3200.0}

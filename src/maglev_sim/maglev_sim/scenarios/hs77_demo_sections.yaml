description: >
  hs77 at 600 km/h over a smooth line with two irregular sections. 80 m waves of 3 mm from 800 to 1600 m
  (about 5-10 s): entering and leaving them excites a linear transient
  (the vehicle and its linearised twin differ by under 1 %) that must stay
  NORMAL. 20 m waves of 6 mm from 2167 to 3000 m (13-18 s): the magnets
  swing far enough along their (current / gap)^2 law to leave any linear
  law (the vehicle departs from its twin by several per cent), which must
  raise WARNING and CRITICAL well before any contact.
vehicle: hs77
magnet_type: ems
speed_kmh: 600.0
duration: 22.0
track:
  components:
    - {type: harmonic, direction: vertical, wavelength: 80.0, amplitude: 0.003, start: 800.0, end: 1600.0}
    - {type: harmonic, direction: vertical, wavelength: 20.0, amplitude: 0.006, start: 2166.7, end: 3000.0}

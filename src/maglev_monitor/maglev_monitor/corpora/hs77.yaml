# Calibration corpus of the hs77 monitor (ros2 run maglev_monitor calibrate hs77 -o <dir>).
# Every case runs the vehicle and its linearised twin; every 8 s window (1 s hop) is a row.
# A third of each family's cases (seeded shuffle) is held back from every choice of parameters.
monitor: {config: hs77}
duration: 16.0
methods: [bandlimit+surrogate+periodic+magnet, bandlimit+surrogate+periodic]   # the default first
holdout: 3
seed: 0
families:
  - name: harmonic           # steady forced response: amplitude x wavelength x speed
    base: {vehicle: hs77}
    vary: {amplitude: [0.0005, 0.001, 0.002, 0.004, 0.008], wavelength: [10.0, 20.0, 50.0, 100.0, 200.0],
           speed_kmh: [300.0, 450.0, 600.0]}
  - name: sections           # irregular sections entered and left: linear transients
    base: {vehicle: hs77}
    vary: {amplitude: [0.001, 0.003, 0.006], wavelength: [20.0, 80.0, 140.0], speed_kmh: [400.0, 600.0]}
    fixed: {section: [4.0, 10.0]}
  - name: defect             # a local dip of growing depth, reached after 6 s
    base: {vehicle: hs77}
    vary: {depth: [0.002, 0.005, 0.01, 0.015, 0.02], length: [2.0, 8.0], speed_kmh: [200.0, 400.0]}
  - name: random             # German spectra at several levels, speeds and seeds
    base: {vehicle: hs77}
    vary: {level: [low, high], speed_kmh: [200.0, 350.0, 500.0], seed: [1, 2, 3]}
  - name: kp                 # levitation kp around the sampled loop's stability bound
    base: {vehicle: hs77, speed_kmh: 350.0}
    vary: {kp_factor: [0.9, 0.95, 1.0, 1.05, 1.1, 1.2, 1.35, 1.5], seed: [1, 2]}
    fixed: {level: low}
  - name: magnet_type        # permanent-magnet hybrid and superconducting bias
    base: {vehicle: hs77, speed_kmh: 600.0}
    vary: {magnet_type: [ems_pm, ems_sc], amplitude: [0.001, 0.003, 0.006], wavelength: [20.0, 80.0]}
  - name: sensors            # the default sensor models (what a controller and the monitor read)
    base: {vehicle: hs77}
    vary: {amplitude: [0.001, 0.004, 0.008], wavelength: [20.0, 100.0], speed_kmh: [450.0, 600.0]}
    fixed: {sensors: default}

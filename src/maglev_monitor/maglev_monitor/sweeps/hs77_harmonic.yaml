# DN / CDN of the hs77 vehicle at 600 km/h over a vertical harmonic guideway
# irregularity, after the maglev CDN study's parameter analysis:
#   wavelength family: 1 mm amplitude, wavelengths 10..200 m (excitation
#     f = v / wavelength: 16.7 Hz at 10 m down to 0.83 Hz at 200 m);
#   amplitude family: 1..5 mm at a 20 m wavelength (8.3 Hz), where the
#     suspension magnets' gap swings, and so the force nonlinearity, grow with
#     the amplitude (at 32 m and longer the magnets follow the rail and the
#     response is linear in the amplitude; at 16 m and shorter 4 mm lifts a
#     magnet off its rail at this speed);
# each for the three suspension magnet types (EMS, EMS + permanent magnet,
# EMS + superconducting magnet), each case run at 8 entry phases.
#   ros2 run maglev_monitor sweep hs77_harmonic -o sweep_hs77
base:
  vehicle: hs77
  speed_kmh: 600.0
  duration: 16.0          # 8 s windows every 1 s; windows starting before `settle` are skipped
monitor: {config: hs77, window: 8.0, hop: 1.0}
settle: 2.0               # s; `mean` averages the windows starting after it
entry_phases: 8           # the run-in response depends on where in the wave the vehicle enters
statistics: [first, mean] # figures for the run-in window and the settled mean (all three in the CSV)
families:
  - name: wavelength
    vary:
      wavelength: [10.0, 12.5, 16.0, 20.0, 25.0, 32.0, 40.0, 50.0, 64.0, 80.0, 100.0, 120.0, 140.0, 160.0, 180.0, 200.0]
      magnet_type: [ems, ems_pm, ems_sc]
    fixed: {amplitude: 0.001}
  - name: amplitude
    vary:
      amplitude: [0.001, 0.002, 0.003, 0.004, 0.005]
      magnet_type: [ems, ems_pm, ems_sc]
    fixed: {wavelength: 20.0}

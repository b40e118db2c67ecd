description: >
  The demo (hs77_demo_sections: 3 mm waves of 80 m from 800 to 1600 m, 6 mm
  waves of 20 m from 2167 to 3000 m) read through the packaged sensor classes.
  Measured in-process: the cascade controllers pass the sensors' white noise
  into their coil voltage commands (RMS 60 % of the converter limit, at the
  limit 14 % of the time at the worst point; 0.1 % RMS without sensors), so
  the converters clip throughout, on the vehicle and on its twin: every
  window is nonlinear by the truth's rule and the monitor reads CRITICAL
  from the first window. What controllers need first is measurement
  filtering; the magnet part itself reads sensor noise as no nonlinearity.
vehicle: hs77
magnet_type: ems
speed_kmh: 600.0
duration: 22.0
track:
  components:
    - {type: harmonic, direction: vertical, wavelength: 80.0, amplitude: 0.003, start: 800.0, end: 1600.0}
    - {type: harmonic, direction: vertical, wavelength: 20.0, amplitude: 0.006, start: 2166.7, end: 3000.0}
# Sensors as measured: the controllers and the monitor read these, not the truth
# (SI units; g = 9.80665 m/s^2). Values from real sensor classes:
sensors:
  seed: 1
  # eddy-current / inductive gap sensor of EMS levitation: white noise of tens
  # of micrometres, a resolution of a few
  gap: {noise: 20.0e-6, resolution: 2.0e-6}
  # the gap electronics' rate channel (filtered derivative of the gap signal,
  # about 100 Hz): some mm/s
  gap_rate: {noise: 3.0e-3}
  # MEMS accelerometer at the magnet: 100 ug/sqrt(Hz) over the 500 Hz Nyquist
  # band (0.022 m/s^2 RMS), 16 bits over +-2 g, 2 mg zero-g offset left after
  # calibration (a per-sensor random constant)
  accel: {noise_density: 9.8e-4, resolution: 6.0e-4, bias_std: 0.02}
  # closed-loop Hall current transducer (LEM class): noise 0.5 % of the
  # converter range, 12-bit converter (both per point from its range: 0.35 A
  # and 17 mA for a 70 A levitation coil)
  current: {}
  # the bodies' accelerometers the monitor reads: servo (force-balance) ride-quality
  # class, 5 ug/sqrt(Hz) over 100 Hz (0.0005 m/s^2 RMS), 24 bits over +-2 g, 0.5 mg offset
  body_accel: {}

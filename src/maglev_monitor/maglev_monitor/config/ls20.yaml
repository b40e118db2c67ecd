# Rolling DN / CDN monitor for the ls20 low-speed vehicle: no bogies and no guide
# magnets (its modules levitate and guide), so the CDN combines carbody and
# module vibration; only levitation control points carry a magnet force.
#
# Channels are sampled at source_rate_hz; each is low-pass filtered and
# decimated to rate_hz before the DN.  Keep rate_hz near ten times the
# highest frequency of interest: the DN reads intra-wave modulation at twice
# the carrier frequency, which must stay well below Nyquist.
# source says where the channel lives in the simulator's messages:
#   {topic: body_accelerations, body: <body name>, axis: vertical | lateral}
#   {topic: body_accelerations, kind: <body kind>, axis: ..., reduce: mean | sum}
#   {topic: magnet_forces, control_point: <control point name>}
#   {topic: magnet_forces, body: <magnet body> | kind: levitation | guidance, reduce: mean | sum}
# Names are checked against the vehicle layout when the first messages arrive.
# noise_floor (RMS, channel units): a quieter window has no meaningful DN (it
# would be the DN of round-off: a symmetric vehicle on a vertical-only track
# has lateral accelerations of 1e-16 m/s^2) and reads invalid instead.

vehicle: ls20
source_rate_hz: 1000.0
window_s: 8.0     # holds several periods of the ~1 Hz carbody modes
hop_s: 1.0
# DN method (maglev_monitor.methods): plain | parts joined by '+' from
# bandlimit, floor, surrogate, periodic and one of ensemble | complete_ensemble
# | mask; bandlimit low-passes each channel to its band_hz before sifting (white
# sensor noise above the band mixes into the modes); surrogate tests a DN above
# surrogate_gate against phase-randomised copies of the window (a linear
# random signal reads as large a DN); periodic spares a periodic window that
# test (its copies keep its harmonics: README: DN methods).
method: bandlimit+surrogate+periodic+magnet
# magnet (the default's window-level part, maglev_monitor.linearity): the window's magnet forces are fitted by
# a plane in (current, gap) per control point; the residual's share of the force's variation, and the share
# of samples at a converter limit (current range, voltage), are what the linearised twin lacks. Their value
# on the DN scale (scale x force share + saturation_scale x samples at a limit, the latter at most
# saturation_cap) enters the CDN undiluted; below gate every channel's DN reads 0 (its modes are linear,
# whatever their intra-wave modulation). The same value over the last alarm_window_s, every alarm_step_s,
# is the magnet_linearity alarm. Calibrated on the corpus (ros2 run maglev_monitor calibrate hs77).
magnets:
  scale: 2.83            # 2 sqrt(2): a DN reads 2.83 times a signal's share outside its linear part (DN oracle)
  saturation_scale: 10.0 # 1 % of the samples at a converter limit adds 0.1 (WARNING), 2 % 0.2
  saturation_cap: 0.25   # a clipped window reads CRITICAL; how often it clips is no degree of nonlinearity
  gate: 0.1              # the DNs count only over windows whose magnet value reaches WARNING
  alarm_window_s: 0.5    # the alarm's trailing window, evaluated every alarm_step_s ...
  alarm_step_s: 0.05
  alarm_hold_s: 1.0      # ... and left once its value has stayed below a level this long

dn:
  energy_share_min: 0.01   # IMFs with < 1 % of the energy are ignored
  trim_periods: 1.0        # drop one dominant period at each window end
  trim_min_s: 0.25         # ... and at least this (decimation/EMD edge effects)
  min_periods: 3.0         # slower IMFs (< 3 periods per window) are ignored
  extend_fraction: 0.25    # mirror-extend the window before sifting (end effects)
  deviation_cap: 1.0       # per-sample bound on the weighted frequency deviation (0: none)
  min_samples_per_period: 32   # coarser IMFs are spline-upsampled for quadrature
  min_samples: 64
  min_extrema: 8
  max_imfs: 8
  surrogates: 19           # rank test at p = 0.05: significant only above all 19 surrogates
  surrogate_quantile: 1.0
  surrogate_gate: 0.1      # the warning threshold: a lower DN raises no alarm and is not tested
  periodic_min: 0.95       # windows repeating after whole periods with this correlation keep their DN
  surrogate_persist: 2     # a pass counts from the second window in a row (a chance pass, p = 0.05, rarely repeats)

alarm:
  warning: 0.1      # NORMAL <= 0.1 < WARNING
  critical: 0.2     # WARNING <= 0.2 < CRITICAL
  hysteresis: 0.01  # a level is left only 0.01 below its threshold

# The gap itself, every sample: excursion = max over control points of |gap - nominal| / nominal
# (1 at contact). Raised on the alarm topic as source gap_margin; catches what no CDN window can
# (a gap lost within a window's length). A level is left once the excursion's peak over the last
# hold_s has fallen below its threshold minus the hysteresis.
gap_margin:
  warning: 0.5      # half the nominal gap used
  critical: 0.75    # three quarters used: close to contact (or on the way to losing levitation)
  hysteresis: 0.05
  hold_s: 1.0

cdn:
  rule: weighted_mean   # weighted_mean | rms | max
  min_components: 2     # fewer valid components make the CDN invalid
  components:
    - {channel: carbody_vertical_accel, weight: 1.0}
    - {channel: module_vertical_accel, weight: 1.0}
    - {channel: carbody_lateral_accel, weight: 1.0}
    - {channel: module_lateral_accel, weight: 1.0}

channels:
  - name: carbody_vertical_accel
    role: vertical_carbody
    source: {topic: body_accelerations, body: carbody, axis: vertical}
    rate_hz: 50.0
    band_hz: 15.0
    noise_floor: 1.0e-4   # m/s^2
  - name: module_vertical_accel
    role: vertical_module
    source: {topic: body_accelerations, body: mod1L, axis: vertical}
    rate_hz: 200.0
    band_hz: 40.0
    noise_floor: 1.0e-4
  - name: carbody_lateral_accel
    role: lateral_carbody
    source: {topic: body_accelerations, body: carbody, axis: lateral}
    rate_hz: 50.0
    band_hz: 15.0
    noise_floor: 1.0e-4
  - name: module_lateral_accel
    role: lateral_module
    source: {topic: body_accelerations, body: mod1L, axis: lateral}
    rate_hz: 200.0
    band_hz: 40.0
    noise_floor: 1.0e-4
  - name: suspension_force
    role: suspension_force
    source: {topic: magnet_forces, control_point: cp00_mod1L_front}
    rate_hz: 200.0
    band_hz: 40.0
    noise_floor: 1.0e-2   # N

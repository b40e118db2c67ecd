# Rolling DN / CDN monitor for the hs77 high-speed vehicle.
#
# Channels are sampled at source_rate_hz; each is low-pass filtered and
# decimated to rate_hz before the DN.  Keep rate_hz near ten times the
# highest frequency of interest: the DN reads intra-wave modulation at twice
# the carrier frequency, which must stay well below Nyquist.
# source.field / source.index tell the ROS adapter where the channel lives in
# the simulator's monitor message (field name, element index).

vehicle: hs77
source_rate_hz: 1000.0
window_s: 8.0     # holds several periods of the ~1 Hz carbody modes
hop_s: 1.0

dn:
  energy_share_min: 0.01   # IMFs with < 1 % of the energy are ignored
  trim_periods: 1.0        # drop one dominant period at each window end
  trim_min_s: 0.25         # ... and at least this (decimation/EMD edge effects)
  min_periods: 3.0         # slower IMFs (< 3 periods per window) are ignored
  extend_fraction: 0.25    # mirror-extend the window before sifting (end effects)
  min_samples_per_period: 32   # coarser IMFs are spline-upsampled for quadrature
  min_samples: 64
  min_extrema: 8
  max_imfs: 8

alarm:
  warning: 0.1      # NORMAL <= 0.1 < WARNING
  critical: 0.2     # WARNING <= 0.2 < CRITICAL
  hysteresis: 0.01  # a level is left only 0.01 below its threshold

cdn:
  rule: weighted_mean   # weighted_mean | rms | max
  min_components: 3     # fewer valid components make the CDN invalid
  components:
    - {channel: carbody_vertical_accel, weight: 1.0}
    - {channel: bogie_vertical_accel, weight: 1.0}
    - {channel: suspension_magnet_vertical_accel, weight: 1.0}
    - {channel: carbody_lateral_accel, weight: 1.0}
    - {channel: bogie_lateral_accel, weight: 1.0}
    - {channel: guide_magnet_lateral_accel, weight: 1.0}

channels:
  - name: carbody_vertical_accel
    role: vertical_carbody
    source: {field: carbody_accel, index: 0}    # z
    rate_hz: 50.0
  - name: bogie_vertical_accel
    role: vertical_bogie
    source: {field: bogie_accel_z, index: 0}    # bogie 1
    rate_hz: 200.0
  - name: suspension_magnet_vertical_accel
    role: vertical_suspension_magnet
    source: {field: suspension_magnet_accel_z, index: 0}   # magnet 1 left
    rate_hz: 200.0
  - name: carbody_lateral_accel
    role: lateral_carbody
    source: {field: carbody_accel, index: 1}    # y
    rate_hz: 50.0
  - name: bogie_lateral_accel
    role: lateral_bogie
    source: {field: bogie_accel_y, index: 0}
    rate_hz: 200.0
  - name: guide_magnet_lateral_accel
    role: lateral_guide_magnet
    source: {field: guide_magnet_accel_y, index: 0}
    rate_hz: 200.0
  - name: suspension_force
    role: suspension_force
    source: {field: suspension_force, index: 0}
    rate_hz: 200.0
  - name: guidance_force
    role: guidance_force
    source: {field: guidance_force, index: 0}
    rate_hz: 200.0

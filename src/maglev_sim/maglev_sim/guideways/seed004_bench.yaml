# Test bench of seed 004: the "guideway" is a track-beam platform, a rigid
# beam mass on steel springs (20 springs of 1 MN/m; the runs use a support
# stiffness of 4 to 20 MN/m and platform masses of 2.4 to 8.4 t). One mode:
# the beam moves as a whole, omega = sqrt(K / M).
#   M = 5000 kg (ours, inside 2.4-8.4 t), K = 4.0e6 N/m -> f = 4.5 Hz alone
# A scenario or a test may change mass and stiffness (e.g. 20 MN/m; or the
# light, stiff 1000 kg on 100 MN/m beam the paper reports unstable).
# The beam spans the whole vehicle: every control point sees the same rail.
name: seed004_bench
description: >-
  Seed 004 bench: rigid 5 t track beam on springs of 4 MN/m total,
  20 m long under the whole vehicle, 2 % damping.
type: bench
bench:
  mass: 5000.0
  stiffness: 4.0e6
  start: -10.0
  length: 20.0
damping_ratio: 0.02

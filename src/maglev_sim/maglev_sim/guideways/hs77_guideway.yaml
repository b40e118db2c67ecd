# High-speed guideway for hs77: Transrapid-type prestressed concrete beams,
# simply supported, 24.8 m spans (the single-span length of a 24.768 m
# Transrapid beam rounded), repeated along the whole run. Values are ours,
# plausible for such a beam (hollow box about 2.2 m high, 2.8 m wide at the
# top), to be replaced when better data is available:
#   m  = 5500 kg/m (beam, stator packs, functional components)
#   EI vertical 1.2e11 N m^2 -> f1 = (pi / (2 L^2)) sqrt(EI / m)
#                               = (pi / (2 * 24.8^2)) sqrt(1.2e11 / 5500) = 11.9 Hz
#   EI lateral  1.8e11 N m^2 -> f1 = 14.6 Hz (the wide top flange is stiffer sideways)
# Critical speed (Fryba) v_cr = 2 f1 L = 592 m/s; at 600 km/h alpha = v / v_cr = 0.28.
# Guidance magnets load the lateral bending, suspension magnets the vertical.
name: hs77_guideway
description: >-
  Transrapid-type concrete guideway, simply supported 24.8 m spans,
  f1 vertical 11.9 Hz, lateral 14.6 Hz, 6 modes, 2 % modal damping.
type: spans
spans:
  lengths: [24.8]
  start: 0.0
mass_per_metre: 5500.0
vertical: {EI: 1.2e11}
lateral: {EI: 1.8e11}
modes: 6
damping_ratio: 0.02
window_behind: 2

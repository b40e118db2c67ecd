# Low-speed line girder (seed 001): single-box, single-cell, constant-height
# simply supported concrete girders of 25 m (the line also has 20 and 22 m
# spans; 25 m is the one modelled), three spans, Euler-Bernoulli modes.
#
# Section: top width 1.3 m, bottom width 1.4 m, height 2.1 m; C50 concrete
# E = 3.55e4 MPa, unit weight 26.5 kN/m^3; secondary dead load 12 kN/m.
#
# Mass per metre. Walls (ours): top and bottom slab 0.25 m, webs 0.20 m
# -> net area A = 1.315 m^2 (trapezoidal outline minus the cell).
#   m = 26.5e3 / 9.81 * 1.315 + 12e3 / 9.81 = 3552.2 + 1223.2 = 4775 kg/m
#
# Bending stiffness: an equivalent section. The bare box above gives
# I = 0.717 m^4, EI = 2.55e10 N m^2 and f1 = 5.8 Hz, below the 7.47 Hz the
# paper reports for its girder (the rails, track panel and deck it models
# but does not detail add stiffness). We keep the mass and choose the EI that
# reproduces the reported first vertical and first lateral frequencies:
#   f1 = (pi / (2 L^2)) sqrt(EI / m)  =>  EI = m (2 f1 L^2 / pi)^2
#   vertical, f1 = 7.47 Hz: EI = 4775 * (2 * 7.47 * 625 / pi)^2 = 4.22e10 N m^2
#                           (I_eq = EI / E = 1.19 m^4); check: f1 = 7.47 Hz
#   lateral,  f1 = 5.16 Hz: EI = 4775 * (2 * 5.16 * 625 / pi)^2 = 2.01e10 N m^2
#                           (I_eq = 0.567 m^4); check: f1 = 5.16 Hz
# The n^2 law then gives 29.9 Hz for the 2nd vertical mode (paper: 28.44 Hz,
# shear and rotary inertia lower it) and 20.6 Hz for the 2nd lateral (19.57).
# ls20 has no guidance magnets, so the lateral bending is only loaded by
# vehicles that have them.
name: ls20_girder
description: >-
  Seed 001 low-speed girder: three simply supported 25 m concrete box spans,
  f1 vertical 7.47 Hz, lateral 5.16 Hz, 10 modes, 2 % modal damping.
type: spans
spans:
  lengths: [25.0]
  count: 3
  start: 20.0          # m: the vehicle starts on rigid ground and rolls onto span 1
mass_per_metre: 4775.0
vertical: {EI: 4.22e10}
lateral: {EI: 2.01e10}
modes: 10
damping_ratio: 0.02    # ours: prestressed concrete, 1-2 % usual
window_behind: 2

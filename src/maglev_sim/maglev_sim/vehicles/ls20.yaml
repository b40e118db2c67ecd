# ls20: medium-low-speed EMS vehicle, 20 control points, levitation only.
# Carbody on 5 levitation frames; each frame is a left and a right module
# (z, theta, y) coupled by two anti-roll beams. Lateral guidance is passive:
# the lateral component of the levitation force (arctan model).
# Values are defaults of the right order of magnitude, to be replaced when
# better data is available. Coordinates: x forward, y left, z down (m).
name: ls20
description: >-
  Carbody (25 t) on 5 frames x 2 modules (1.2 t each), air springs at the
  module ends, two control points (front/rear half) per module.
gravity: 9.81
magnets:
  levitation:
    nominal_gap: 0.008
    turns: 360
    pole_area: 0.028
    resistance: 1.0
    voltage_limit: 330.0
    current_limit_factor: 2.0
    lateral_model: arctan
    pole_width: 0.028
    permanent_magnet: {coercivity: 9.0e5, relative_permeability: 1.05, bias_fraction: 0.8}
    superconducting: {turns: 2000, bias_fraction: 0.8}
bodies:
  - {name: carbody, mass: 25000.0, inertia: [3.0e4, 4.0e5, 4.0e5], position: [0.0, 0.0, -1.2], dofs: [z, y, phi, theta, psi]}
  - {name: mod1L, mass: 1200.0, inertia: [0.0, 680.0, 0.0], position: [5.4, 0.95, 0.0], dofs: [z, theta, y]}
  - {name: mod1R, mass: 1200.0, inertia: [0.0, 680.0, 0.0], position: [5.4, -0.95, 0.0], dofs: [z, theta, y]}
  - {name: mod2L, mass: 1200.0, inertia: [0.0, 680.0, 0.0], position: [2.7, 0.95, 0.0], dofs: [z, theta, y]}
  - {name: mod2R, mass: 1200.0, inertia: [0.0, 680.0, 0.0], position: [2.7, -0.95, 0.0], dofs: [z, theta, y]}
  - {name: mod3L, mass: 1200.0, inertia: [0.0, 680.0, 0.0], position: [0.0, 0.95, 0.0], dofs: [z, theta, y]}
  - {name: mod3R, mass: 1200.0, inertia: [0.0, 680.0, 0.0], position: [0.0, -0.95, 0.0], dofs: [z, theta, y]}
  - {name: mod4L, mass: 1200.0, inertia: [0.0, 680.0, 0.0], position: [-2.7, 0.95, 0.0], dofs: [z, theta, y]}
  - {name: mod4R, mass: 1200.0, inertia: [0.0, 680.0, 0.0], position: [-2.7, -0.95, 0.0], dofs: [z, theta, y]}
  - {name: mod5L, mass: 1200.0, inertia: [0.0, 680.0, 0.0], position: [-5.4, 0.95, 0.0], dofs: [z, theta, y]}
  - {name: mod5R, mass: 1200.0, inertia: [0.0, 680.0, 0.0], position: [-5.4, -0.95, 0.0], dofs: [z, theta, y]}
connections:
  # air springs at the front and rear end of every module
  - {name: air1Lf, body_a: carbody, body_b: mod1L, point: [6.0, 0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air1Lr, body_a: carbody, body_b: mod1L, point: [4.8, 0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air1Rf, body_a: carbody, body_b: mod1R, point: [6.0, -0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air1Rr, body_a: carbody, body_b: mod1R, point: [4.8, -0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air2Lf, body_a: carbody, body_b: mod2L, point: [3.3, 0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air2Lr, body_a: carbody, body_b: mod2L, point: [2.1, 0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air2Rf, body_a: carbody, body_b: mod2R, point: [3.3, -0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air2Rr, body_a: carbody, body_b: mod2R, point: [2.1, -0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air3Lf, body_a: carbody, body_b: mod3L, point: [0.6, 0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air3Lr, body_a: carbody, body_b: mod3L, point: [-0.6, 0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air3Rf, body_a: carbody, body_b: mod3R, point: [0.6, -0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air3Rr, body_a: carbody, body_b: mod3R, point: [-0.6, -0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air4Lf, body_a: carbody, body_b: mod4L, point: [-2.1, 0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air4Lr, body_a: carbody, body_b: mod4L, point: [-3.3, 0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air4Rf, body_a: carbody, body_b: mod4R, point: [-2.1, -0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air4Rr, body_a: carbody, body_b: mod4R, point: [-3.3, -0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air5Lf, body_a: carbody, body_b: mod5L, point: [-4.8, 0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air5Lr, body_a: carbody, body_b: mod5L, point: [-6.0, 0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air5Rf, body_a: carbody, body_b: mod5R, point: [-4.8, -0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  - {name: air5Rr, body_a: carbody, body_b: mod5R, point: [-6.0, -0.95, -0.5], stiffness: {z: 1.0e5, y: 5.0e4}, damping: {z: 6.0e3, y: 4.0e3}}
  # anti-roll beams: couple left and right module of a frame (front and rear)
  - {name: arb1f, body_a: mod1L, point_a: [6.0, 0.95, 0.0], body_b: mod1R, point_b: [6.0, -0.95, 0.0], stiffness: {z: 1.0e6, y: 2.0e6}, damping: {z: 1.0e4, y: 1.0e4}}
  - {name: arb1r, body_a: mod1L, point_a: [4.8, 0.95, 0.0], body_b: mod1R, point_b: [4.8, -0.95, 0.0], stiffness: {z: 1.0e6, y: 2.0e6}, damping: {z: 1.0e4, y: 1.0e4}}
  - {name: arb2f, body_a: mod2L, point_a: [3.3, 0.95, 0.0], body_b: mod2R, point_b: [3.3, -0.95, 0.0], stiffness: {z: 1.0e6, y: 2.0e6}, damping: {z: 1.0e4, y: 1.0e4}}
  - {name: arb2r, body_a: mod2L, point_a: [2.1, 0.95, 0.0], body_b: mod2R, point_b: [2.1, -0.95, 0.0], stiffness: {z: 1.0e6, y: 2.0e6}, damping: {z: 1.0e4, y: 1.0e4}}
  - {name: arb3f, body_a: mod3L, point_a: [0.6, 0.95, 0.0], body_b: mod3R, point_b: [0.6, -0.95, 0.0], stiffness: {z: 1.0e6, y: 2.0e6}, damping: {z: 1.0e4, y: 1.0e4}}
  - {name: arb3r, body_a: mod3L, point_a: [-0.6, 0.95, 0.0], body_b: mod3R, point_b: [-0.6, -0.95, 0.0], stiffness: {z: 1.0e6, y: 2.0e6}, damping: {z: 1.0e4, y: 1.0e4}}
  - {name: arb4f, body_a: mod4L, point_a: [-2.1, 0.95, 0.0], body_b: mod4R, point_b: [-2.1, -0.95, 0.0], stiffness: {z: 1.0e6, y: 2.0e6}, damping: {z: 1.0e4, y: 1.0e4}}
  - {name: arb4r, body_a: mod4L, point_a: [-3.3, 0.95, 0.0], body_b: mod4R, point_b: [-3.3, -0.95, 0.0], stiffness: {z: 1.0e6, y: 2.0e6}, damping: {z: 1.0e4, y: 1.0e4}}
  - {name: arb5f, body_a: mod5L, point_a: [-4.8, 0.95, 0.0], body_b: mod5R, point_b: [-4.8, -0.95, 0.0], stiffness: {z: 1.0e6, y: 2.0e6}, damping: {z: 1.0e4, y: 1.0e4}}
  - {name: arb5r, body_a: mod5L, point_a: [-6.0, 0.95, 0.0], body_b: mod5R, point_b: [-6.0, -0.95, 0.0], stiffness: {z: 1.0e6, y: 2.0e6}, damping: {z: 1.0e4, y: 1.0e4}}
control_points:
  - {name: cp00_mod1L_front, body: mod1L, kind: levitation, side: left, position: [6.05, 0.95, 0.0]}
  - {name: cp01_mod1L_rear, body: mod1L, kind: levitation, side: left, position: [4.75, 0.95, 0.0]}
  - {name: cp02_mod1R_front, body: mod1R, kind: levitation, side: right, position: [6.05, -0.95, 0.0]}
  - {name: cp03_mod1R_rear, body: mod1R, kind: levitation, side: right, position: [4.75, -0.95, 0.0]}
  - {name: cp04_mod2L_front, body: mod2L, kind: levitation, side: left, position: [3.35, 0.95, 0.0]}
  - {name: cp05_mod2L_rear, body: mod2L, kind: levitation, side: left, position: [2.05, 0.95, 0.0]}
  - {name: cp06_mod2R_front, body: mod2R, kind: levitation, side: right, position: [3.35, -0.95, 0.0]}
  - {name: cp07_mod2R_rear, body: mod2R, kind: levitation, side: right, position: [2.05, -0.95, 0.0]}
  - {name: cp08_mod3L_front, body: mod3L, kind: levitation, side: left, position: [0.65, 0.95, 0.0]}
  - {name: cp09_mod3L_rear, body: mod3L, kind: levitation, side: left, position: [-0.65, 0.95, 0.0]}
  - {name: cp10_mod3R_front, body: mod3R, kind: levitation, side: right, position: [0.65, -0.95, 0.0]}
  - {name: cp11_mod3R_rear, body: mod3R, kind: levitation, side: right, position: [-0.65, -0.95, 0.0]}
  - {name: cp12_mod4L_front, body: mod4L, kind: levitation, side: left, position: [-2.05, 0.95, 0.0]}
  - {name: cp13_mod4L_rear, body: mod4L, kind: levitation, side: left, position: [-3.35, 0.95, 0.0]}
  - {name: cp14_mod4R_front, body: mod4R, kind: levitation, side: right, position: [-2.05, -0.95, 0.0]}
  - {name: cp15_mod4R_rear, body: mod4R, kind: levitation, side: right, position: [-3.35, -0.95, 0.0]}
  - {name: cp16_mod5L_front, body: mod5L, kind: levitation, side: left, position: [-4.75, 0.95, 0.0]}
  - {name: cp17_mod5L_rear, body: mod5L, kind: levitation, side: left, position: [-6.05, 0.95, 0.0]}
  - {name: cp18_mod5R_front, body: mod5R, kind: levitation, side: right, position: [-4.75, -0.95, 0.0]}
  - {name: cp19_mod5R_rear, body: mod5R, kind: levitation, side: right, position: [-6.05, -0.95, 0.0]}

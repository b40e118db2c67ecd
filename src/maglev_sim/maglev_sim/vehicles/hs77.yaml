# hs77: high-speed EMS vehicle, one section, 77 DOF, 52 control points.
# Transrapid-class order of magnitude; every value here is a default to be
# replaced when better data is available. Coordinates: x forward, y left,
# z down (m); a body's position is its centre of mass.
name: hs77
description: >-
  Carbody on 4 bogies (levitation frames) via air springs; 7 suspension
  magnets and 6 guide magnets per side hang on 8 bogie brackets per side
  through primary springs. Each magnet has a front and a rear control point.
gravity: 9.81
magnets:
  levitation:
    nominal_gap: 0.010
    turns: 300
    pole_area: 0.06
    resistance: 0.5
    voltage_limit: 300.0
    current_limit_factor: 2.0        # current limits 0 .. 2 i0 (hybrids: +-2 i0 of the pure EMS)
    permanent_magnet: {coercivity: 9.0e5, relative_permeability: 1.05, bias_fraction: 0.8}
    superconducting: {turns: 2000, bias_fraction: 0.8}
  guidance:
    nominal_gap: 0.010
    turns: 200
    pole_area: 0.04
    resistance: 0.5
    voltage_limit: 300.0
    bias_current: 30.0
    current_limit_factor: 2.0
bodies:
  - {name: carbody, mass: 40000.0, inertia: [1.0e5, 2.0e6, 2.0e6], position: [0.0, 0.0, -1.5], dofs: [z, y, phi, theta, psi]}
  - {name: bogie1, mass: 1500.0, inertia: [800.0, 1500.0, 1800.0], position: [9.0, 0.0, -0.3], dofs: [z, y, phi, theta, psi]}
  - {name: bogie2, mass: 1500.0, inertia: [800.0, 1500.0, 1800.0], position: [3.0, 0.0, -0.3], dofs: [z, y, phi, theta, psi]}
  - {name: bogie3, mass: 1500.0, inertia: [800.0, 1500.0, 1800.0], position: [-3.0, 0.0, -0.3], dofs: [z, y, phi, theta, psi]}
  - {name: bogie4, mass: 1500.0, inertia: [800.0, 1500.0, 1800.0], position: [-9.0, 0.0, -0.3], dofs: [z, y, phi, theta, psi]}
  - {name: smag1L, mass: 600.0, inertia: [0.0, 450.0, 0.0], position: [9.0, 1.2, 0.0], dofs: [z, theta]}
  - {name: smag2L, mass: 600.0, inertia: [0.0, 450.0, 0.0], position: [6.0, 1.2, 0.0], dofs: [z, theta]}
  - {name: smag3L, mass: 600.0, inertia: [0.0, 450.0, 0.0], position: [3.0, 1.2, 0.0], dofs: [z, theta]}
  - {name: smag4L, mass: 600.0, inertia: [0.0, 450.0, 0.0], position: [0.0, 1.2, 0.0], dofs: [z, theta]}
  - {name: smag5L, mass: 600.0, inertia: [0.0, 450.0, 0.0], position: [-3.0, 1.2, 0.0], dofs: [z, theta]}
  - {name: smag6L, mass: 600.0, inertia: [0.0, 450.0, 0.0], position: [-6.0, 1.2, 0.0], dofs: [z, theta]}
  - {name: smag7L, mass: 600.0, inertia: [0.0, 450.0, 0.0], position: [-9.0, 1.2, 0.0], dofs: [z, theta]}
  - {name: smag1R, mass: 600.0, inertia: [0.0, 450.0, 0.0], position: [9.0, -1.2, 0.0], dofs: [z, theta]}
  - {name: smag2R, mass: 600.0, inertia: [0.0, 450.0, 0.0], position: [6.0, -1.2, 0.0], dofs: [z, theta]}
  - {name: smag3R, mass: 600.0, inertia: [0.0, 450.0, 0.0], position: [3.0, -1.2, 0.0], dofs: [z, theta]}
  - {name: smag4R, mass: 600.0, inertia: [0.0, 450.0, 0.0], position: [0.0, -1.2, 0.0], dofs: [z, theta]}
  - {name: smag5R, mass: 600.0, inertia: [0.0, 450.0, 0.0], position: [-3.0, -1.2, 0.0], dofs: [z, theta]}
  - {name: smag6R, mass: 600.0, inertia: [0.0, 450.0, 0.0], position: [-6.0, -1.2, 0.0], dofs: [z, theta]}
  - {name: smag7R, mass: 600.0, inertia: [0.0, 450.0, 0.0], position: [-9.0, -1.2, 0.0], dofs: [z, theta]}
  - {name: gmag1L, mass: 400.0, inertia: [0.0, 0.0, 300.0], position: [9.0, 1.45, 0.1], dofs: [y, psi]}
  - {name: gmag2L, mass: 400.0, inertia: [0.0, 0.0, 300.0], position: [6.0, 1.45, 0.1], dofs: [y, psi]}
  - {name: gmag3L, mass: 400.0, inertia: [0.0, 0.0, 300.0], position: [3.0, 1.45, 0.1], dofs: [y, psi]}
  - {name: gmag4L, mass: 400.0, inertia: [0.0, 0.0, 300.0], position: [-3.0, 1.45, 0.1], dofs: [y, psi]}
  - {name: gmag5L, mass: 400.0, inertia: [0.0, 0.0, 300.0], position: [-6.0, 1.45, 0.1], dofs: [y, psi]}
  - {name: gmag6L, mass: 400.0, inertia: [0.0, 0.0, 300.0], position: [-9.0, 1.45, 0.1], dofs: [y, psi]}
  - {name: gmag1R, mass: 400.0, inertia: [0.0, 0.0, 300.0], position: [9.0, -1.45, 0.1], dofs: [y, psi]}
  - {name: gmag2R, mass: 400.0, inertia: [0.0, 0.0, 300.0], position: [6.0, -1.45, 0.1], dofs: [y, psi]}
  - {name: gmag3R, mass: 400.0, inertia: [0.0, 0.0, 300.0], position: [3.0, -1.45, 0.1], dofs: [y, psi]}
  - {name: gmag4R, mass: 400.0, inertia: [0.0, 0.0, 300.0], position: [-3.0, -1.45, 0.1], dofs: [y, psi]}
  - {name: gmag5R, mass: 400.0, inertia: [0.0, 0.0, 300.0], position: [-6.0, -1.45, 0.1], dofs: [y, psi]}
  - {name: gmag6R, mass: 400.0, inertia: [0.0, 0.0, 300.0], position: [-9.0, -1.45, 0.1], dofs: [y, psi]}
connections:
  # secondary suspension: one air spring per bogie and side
  - {name: air1L, body_a: carbody, body_b: bogie1, point: [8.5, 1.0, -0.8], stiffness: {z: 2.0e5, y: 1.0e5}, damping: {z: 9.4e3, y: 7.0e3}}
  - {name: air1R, body_a: carbody, body_b: bogie1, point: [8.5, -1.0, -0.8], stiffness: {z: 2.0e5, y: 1.0e5}, damping: {z: 9.4e3, y: 7.0e3}}
  - {name: air2L, body_a: carbody, body_b: bogie2, point: [3.0, 1.0, -0.8], stiffness: {z: 2.0e5, y: 1.0e5}, damping: {z: 9.4e3, y: 7.0e3}}
  - {name: air2R, body_a: carbody, body_b: bogie2, point: [3.0, -1.0, -0.8], stiffness: {z: 2.0e5, y: 1.0e5}, damping: {z: 9.4e3, y: 7.0e3}}
  - {name: air3L, body_a: carbody, body_b: bogie3, point: [-3.0, 1.0, -0.8], stiffness: {z: 2.0e5, y: 1.0e5}, damping: {z: 9.4e3, y: 7.0e3}}
  - {name: air3R, body_a: carbody, body_b: bogie3, point: [-3.0, -1.0, -0.8], stiffness: {z: 2.0e5, y: 1.0e5}, damping: {z: 9.4e3, y: 7.0e3}}
  - {name: air4L, body_a: carbody, body_b: bogie4, point: [-8.5, 1.0, -0.8], stiffness: {z: 2.0e5, y: 1.0e5}, damping: {z: 9.4e3, y: 7.0e3}}
  - {name: air4R, body_a: carbody, body_b: bogie4, point: [-8.5, -1.0, -0.8], stiffness: {z: 2.0e5, y: 1.0e5}, damping: {z: 9.4e3, y: 7.0e3}}
  # primary suspension: suspension magnet ends on brackets (vertical)
  - {name: prim_s1L_b1, body_a: bogie1, body_b: smag1L, point: [10.5, 1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s1L_b2, body_a: bogie1, body_b: smag1L, point: [7.5, 1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s2L_b2, body_a: bogie1, body_b: smag2L, point: [7.5, 1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s2L_b3, body_a: bogie2, body_b: smag2L, point: [4.5, 1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s3L_b3, body_a: bogie2, body_b: smag3L, point: [4.5, 1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s3L_b4, body_a: bogie2, body_b: smag3L, point: [1.5, 1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s4L_b4, body_a: bogie2, body_b: smag4L, point: [1.5, 1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s4L_b5, body_a: bogie3, body_b: smag4L, point: [-1.5, 1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s5L_b5, body_a: bogie3, body_b: smag5L, point: [-1.5, 1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s5L_b6, body_a: bogie3, body_b: smag5L, point: [-4.5, 1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s6L_b6, body_a: bogie3, body_b: smag6L, point: [-4.5, 1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s6L_b7, body_a: bogie4, body_b: smag6L, point: [-7.5, 1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s7L_b7, body_a: bogie4, body_b: smag7L, point: [-7.5, 1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s7L_b8, body_a: bogie4, body_b: smag7L, point: [-10.5, 1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s1R_b1, body_a: bogie1, body_b: smag1R, point: [10.5, -1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s1R_b2, body_a: bogie1, body_b: smag1R, point: [7.5, -1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s2R_b2, body_a: bogie1, body_b: smag2R, point: [7.5, -1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s2R_b3, body_a: bogie2, body_b: smag2R, point: [4.5, -1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s3R_b3, body_a: bogie2, body_b: smag3R, point: [4.5, -1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s3R_b4, body_a: bogie2, body_b: smag3R, point: [1.5, -1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s4R_b4, body_a: bogie2, body_b: smag4R, point: [1.5, -1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s4R_b5, body_a: bogie3, body_b: smag4R, point: [-1.5, -1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s5R_b5, body_a: bogie3, body_b: smag5R, point: [-1.5, -1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s5R_b6, body_a: bogie3, body_b: smag5R, point: [-4.5, -1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s6R_b6, body_a: bogie3, body_b: smag6R, point: [-4.5, -1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s6R_b7, body_a: bogie4, body_b: smag6R, point: [-7.5, -1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s7R_b7, body_a: bogie4, body_b: smag7R, point: [-7.5, -1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  - {name: prim_s7R_b8, body_a: bogie4, body_b: smag7R, point: [-10.5, -1.2, 0.0], stiffness: {z: 5.0e6}, damping: {z: 2.0e4}}
  # primary suspension: guide magnet ends on brackets (lateral)
  - {name: prim_g1L_b1, body_a: bogie1, body_b: gmag1L, point: [10.5, 1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g1L_b2, body_a: bogie1, body_b: gmag1L, point: [7.5, 1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g2L_b2, body_a: bogie1, body_b: gmag2L, point: [7.5, 1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g2L_b3, body_a: bogie2, body_b: gmag2L, point: [4.5, 1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g3L_b3, body_a: bogie2, body_b: gmag3L, point: [4.5, 1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g3L_b4, body_a: bogie2, body_b: gmag3L, point: [1.5, 1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g4L_b5, body_a: bogie3, body_b: gmag4L, point: [-1.5, 1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g4L_b6, body_a: bogie3, body_b: gmag4L, point: [-4.5, 1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g5L_b6, body_a: bogie3, body_b: gmag5L, point: [-4.5, 1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g5L_b7, body_a: bogie4, body_b: gmag5L, point: [-7.5, 1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g6L_b7, body_a: bogie4, body_b: gmag6L, point: [-7.5, 1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g6L_b8, body_a: bogie4, body_b: gmag6L, point: [-10.5, 1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g1R_b1, body_a: bogie1, body_b: gmag1R, point: [10.5, -1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g1R_b2, body_a: bogie1, body_b: gmag1R, point: [7.5, -1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g2R_b2, body_a: bogie1, body_b: gmag2R, point: [7.5, -1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g2R_b3, body_a: bogie2, body_b: gmag2R, point: [4.5, -1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g3R_b3, body_a: bogie2, body_b: gmag3R, point: [4.5, -1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g3R_b4, body_a: bogie2, body_b: gmag3R, point: [1.5, -1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g4R_b5, body_a: bogie3, body_b: gmag4R, point: [-1.5, -1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g4R_b6, body_a: bogie3, body_b: gmag4R, point: [-4.5, -1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g5R_b6, body_a: bogie3, body_b: gmag5R, point: [-4.5, -1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g5R_b7, body_a: bogie4, body_b: gmag5R, point: [-7.5, -1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g6R_b7, body_a: bogie4, body_b: gmag6R, point: [-7.5, -1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
  - {name: prim_g6R_b8, body_a: bogie4, body_b: gmag6R, point: [-10.5, -1.45, 0.1], stiffness: {y: 5.0e6}, damping: {y: 2.0e4}}
control_points:
  # levitation: two per suspension magnet (front, rear half), left side then right
  - {name: cp00_smag1L_front, body: smag1L, kind: levitation, side: left, position: [9.75, 1.2, 0.0]}
  - {name: cp01_smag1L_rear, body: smag1L, kind: levitation, side: left, position: [8.25, 1.2, 0.0]}
  - {name: cp02_smag2L_front, body: smag2L, kind: levitation, side: left, position: [6.75, 1.2, 0.0]}
  - {name: cp03_smag2L_rear, body: smag2L, kind: levitation, side: left, position: [5.25, 1.2, 0.0]}
  - {name: cp04_smag3L_front, body: smag3L, kind: levitation, side: left, position: [3.75, 1.2, 0.0]}
  - {name: cp05_smag3L_rear, body: smag3L, kind: levitation, side: left, position: [2.25, 1.2, 0.0]}
  - {name: cp06_smag4L_front, body: smag4L, kind: levitation, side: left, position: [0.75, 1.2, 0.0]}
  - {name: cp07_smag4L_rear, body: smag4L, kind: levitation, side: left, position: [-0.75, 1.2, 0.0]}
  - {name: cp08_smag5L_front, body: smag5L, kind: levitation, side: left, position: [-2.25, 1.2, 0.0]}
  - {name: cp09_smag5L_rear, body: smag5L, kind: levitation, side: left, position: [-3.75, 1.2, 0.0]}
  - {name: cp10_smag6L_front, body: smag6L, kind: levitation, side: left, position: [-5.25, 1.2, 0.0]}
  - {name: cp11_smag6L_rear, body: smag6L, kind: levitation, side: left, position: [-6.75, 1.2, 0.0]}
  - {name: cp12_smag7L_front, body: smag7L, kind: levitation, side: left, position: [-8.25, 1.2, 0.0]}
  - {name: cp13_smag7L_rear, body: smag7L, kind: levitation, side: left, position: [-9.75, 1.2, 0.0]}
  - {name: cp14_smag1R_front, body: smag1R, kind: levitation, side: right, position: [9.75, -1.2, 0.0]}
  - {name: cp15_smag1R_rear, body: smag1R, kind: levitation, side: right, position: [8.25, -1.2, 0.0]}
  - {name: cp16_smag2R_front, body: smag2R, kind: levitation, side: right, position: [6.75, -1.2, 0.0]}
  - {name: cp17_smag2R_rear, body: smag2R, kind: levitation, side: right, position: [5.25, -1.2, 0.0]}
  - {name: cp18_smag3R_front, body: smag3R, kind: levitation, side: right, position: [3.75, -1.2, 0.0]}
  - {name: cp19_smag3R_rear, body: smag3R, kind: levitation, side: right, position: [2.25, -1.2, 0.0]}
  - {name: cp20_smag4R_front, body: smag4R, kind: levitation, side: right, position: [0.75, -1.2, 0.0]}
  - {name: cp21_smag4R_rear, body: smag4R, kind: levitation, side: right, position: [-0.75, -1.2, 0.0]}
  - {name: cp22_smag5R_front, body: smag5R, kind: levitation, side: right, position: [-2.25, -1.2, 0.0]}
  - {name: cp23_smag5R_rear, body: smag5R, kind: levitation, side: right, position: [-3.75, -1.2, 0.0]}
  - {name: cp24_smag6R_front, body: smag6R, kind: levitation, side: right, position: [-5.25, -1.2, 0.0]}
  - {name: cp25_smag6R_rear, body: smag6R, kind: levitation, side: right, position: [-6.75, -1.2, 0.0]}
  - {name: cp26_smag7R_front, body: smag7R, kind: levitation, side: right, position: [-8.25, -1.2, 0.0]}
  - {name: cp27_smag7R_rear, body: smag7R, kind: levitation, side: right, position: [-9.75, -1.2, 0.0]}
  # guidance: two per guide magnet, left side then right
  - {name: cp28_gmag1L_front, body: gmag1L, kind: guidance, side: left, position: [9.75, 1.45, 0.1]}
  - {name: cp29_gmag1L_rear, body: gmag1L, kind: guidance, side: left, position: [8.25, 1.45, 0.1]}
  - {name: cp30_gmag2L_front, body: gmag2L, kind: guidance, side: left, position: [6.75, 1.45, 0.1]}
  - {name: cp31_gmag2L_rear, body: gmag2L, kind: guidance, side: left, position: [5.25, 1.45, 0.1]}
  - {name: cp32_gmag3L_front, body: gmag3L, kind: guidance, side: left, position: [3.75, 1.45, 0.1]}
  - {name: cp33_gmag3L_rear, body: gmag3L, kind: guidance, side: left, position: [2.25, 1.45, 0.1]}
  - {name: cp34_gmag4L_front, body: gmag4L, kind: guidance, side: left, position: [-2.25, 1.45, 0.1]}
  - {name: cp35_gmag4L_rear, body: gmag4L, kind: guidance, side: left, position: [-3.75, 1.45, 0.1]}
  - {name: cp36_gmag5L_front, body: gmag5L, kind: guidance, side: left, position: [-5.25, 1.45, 0.1]}
  - {name: cp37_gmag5L_rear, body: gmag5L, kind: guidance, side: left, position: [-6.75, 1.45, 0.1]}
  - {name: cp38_gmag6L_front, body: gmag6L, kind: guidance, side: left, position: [-8.25, 1.45, 0.1]}
  - {name: cp39_gmag6L_rear, body: gmag6L, kind: guidance, side: left, position: [-9.75, 1.45, 0.1]}
  - {name: cp40_gmag1R_front, body: gmag1R, kind: guidance, side: right, position: [9.75, -1.45, 0.1]}
  - {name: cp41_gmag1R_rear, body: gmag1R, kind: guidance, side: right, position: [8.25, -1.45, 0.1]}
  - {name: cp42_gmag2R_front, body: gmag2R, kind: guidance, side: right, position: [6.75, -1.45, 0.1]}
  - {name: cp43_gmag2R_rear, body: gmag2R, kind: guidance, side: right, position: [5.25, -1.45, 0.1]}
  - {name: cp44_gmag3R_front, body: gmag3R, kind: guidance, side: right, position: [3.75, -1.45, 0.1]}
  - {name: cp45_gmag3R_rear, body: gmag3R, kind: guidance, side: right, position: [2.25, -1.45, 0.1]}
  - {name: cp46_gmag4R_front, body: gmag4R, kind: guidance, side: right, position: [-2.25, -1.45, 0.1]}
  - {name: cp47_gmag4R_rear, body: gmag4R, kind: guidance, side: right, position: [-3.75, -1.45, 0.1]}
  - {name: cp48_gmag5R_front, body: gmag5R, kind: guidance, side: right, position: [-5.25, -1.45, 0.1]}
  - {name: cp49_gmag5R_rear, body: gmag5R, kind: guidance, side: right, position: [-6.75, -1.45, 0.1]}
  - {name: cp50_gmag6R_front, body: gmag6R, kind: guidance, side: right, position: [-8.25, -1.45, 0.1]}
  - {name: cp51_gmag6R_rear, body: gmag6R, kind: guidance, side: right, position: [-9.75, -1.45, 0.1]}

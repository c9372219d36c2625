# Two 3 m cables sagging side by side between end supports, tied at their midpoints by a
# 0.4 m interlink. Each midpoint must be clamped 1 m up: lifting one alone tears the link.
format: dlotamp-problem/1
name: two-cables
tolerances:
  taut_ratio: 0.98
  interlink_margin: 0.0
  grip_to_reference: 0.05
clamps:
  - {id: k1, pose: {position: [1.0, 0.0, 1.2], tangent: [1, 0, 0]}}
  - {id: k2, pose: {position: [1.0, 0.3, 1.2], tangent: [1, 0, 0]}}
cables:
  - id: c1
    length: 3.0
    bending_stiffness: 0.2
    torsional_stiffness: 0.15
    weight: 1.0
    grip_points: [{id: c1g1, s: 1.5}, {id: c1g2, s: 0.8}]
    reference_points: [{id: c1r1, s: 1.5, clamp: k1}]
    supports:
      - {s: 0.0, pose: {position: [0.0, 0.0, 1.0], tangent: [1, 0, 0]}}
      - {s: 3.0, pose: {position: [2.0, 0.0, 1.0], tangent: [1, 0, 0]}}
  - id: c2
    length: 3.0
    bending_stiffness: 0.2
    torsional_stiffness: 0.15
    weight: 1.0
    grip_points: [{id: c2g1, s: 1.5}, {id: c2g2, s: 0.8}]
    reference_points: [{id: c2r1, s: 1.5, clamp: k2}]
    supports:
      - {s: 0.0, pose: {position: [0.0, 0.3, 1.0], tangent: [1, 0, 0]}}
      - {s: 3.0, pose: {position: [2.0, 0.3, 1.0], tangent: [1, 0, 0]}}
manipulators:
  - {id: m1, pose: {position: [1.0, -0.6, 1.5], tangent: [1, 0, 0]}}
  - {id: m2, pose: {position: [1.0, 0.9, 1.5], tangent: [1, 0, 0]}}
interlinks:
  - {id: l1, between: [{cable: c1, s: 1.5}, {cable: c2, s: 1.5}], length: 0.4}

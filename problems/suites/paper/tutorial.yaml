# The problem built step by step in docs/format.md ("Write your own problem"): two 2.5 m
# cables sag side by side between supports 1.8 m apart, tied by one 0.35 m interlink. Each
# must be clamped 0.8 m higher; lifting one alone tears the interlink, so two arms are needed.
format: dlotamp-problem/1
name: tutorial
tolerances:
  grip_to_reference: 0.1
clamps:
  - {id: k1, pose: {position: [0.8, 0.0, 1.3], tangent: [1, 0, 0]}}
  - {id: k2, pose: {position: [0.8, 0.25, 1.3], tangent: [1, 0, 0]}}
cables:
  - id: c1
    length: 2.5
    bending_stiffness: 0.3
    torsional_stiffness: 0.2
    weight: 0.8
    grip_points: [{id: c1g1, s: 1.0}, {id: c1g2, s: 1.6}]
    reference_points: [{id: c1r1, s: 1.0, clamp: k1}]
    supports:
      - {s: 0.0, pose: {position: [0.0, 0.0, 1.2], tangent: [1, 0, 0]}}
      - {s: 2.5, pose: {position: [1.8, 0.0, 1.2], tangent: [1, 0, 0]}}
  - id: c2
    length: 2.5
    bending_stiffness: 0.3
    torsional_stiffness: 0.2
    weight: 0.8
    grip_points: [{id: c2g1, s: 1.0}, {id: c2g2, s: 1.6}]
    reference_points: [{id: c2r1, s: 1.0, clamp: k2}]
    supports:
      - {s: 0.0, pose: {position: [0.0, 0.25, 1.2], tangent: [1, 0, 0]}}
      - {s: 2.5, pose: {position: [1.8, 0.25, 1.2], tangent: [1, 0, 0]}}
manipulators:
  - id: m1
    pose: {position: [0.9, -0.5, 1.5], tangent: [1, 0, 0]}
    reach: {center: [0.9, -0.5, 1.0], radius: 1.5}
  - id: m2
    pose: {position: [0.9, 0.75, 1.5], tangent: [1, 0, 0]}
    reach: {center: [0.9, 0.75, 1.0], radius: 1.5}
interlinks:
  - {id: l1, between: [{cable: c1, s: 1.2}, {cable: c2, s: 1.2}], length: 0.35}
goal:
  - {cable: c1, reference: c1r1}
  - {cable: c2, reference: c2r1}

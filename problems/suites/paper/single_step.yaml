# Two cables in two bays, one interlink per bay: every conflict is resolved by a
# single-step alignment (paper Alg. 2), no repositioning needed.
format: dlotamp-problem/1
name: single-step
clamps:
- {id: kc1r1, pose: {position: [0.8, 0.0, 0.85], tangent: [1, 0, 0]}}
- {id: kc1r2, pose: {position: [2.4, 0.0, 0.85], tangent: [1, 0, 0]}}
- {id: kc2r1, pose: {position: [0.8, 0.3, 0.85], tangent: [1, 0, 0]}}
- {id: kc2r2, pose: {position: [2.4, 0.3, 0.85], tangent: [1, 0, 0]}}
cables:
- id: c1
  length: 4.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - {id: c1g1, s: 1.0}
  - {id: c1g3, s: 2.5}
  - {id: c1g2, s: 3.0}
  reference_points:
  - {id: c1r1, s: 1.0, clamp: kc1r1}
  - {id: c1r2, s: 3.0, clamp: kc1r2}
  supports:
  - {s: 0.0, pose: {position: [0.0, 0.0, 1.0], tangent: [1, 0, 0]}}
  - {s: 2.0, pose: {position: [1.6, 0.0, 1.0], tangent: [1, 0, 0]}}
  - {s: 4.0, pose: {position: [3.2, 0.0, 1.0], tangent: [1, 0, 0]}}
- id: c2
  length: 4.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - {id: c2g1, s: 1.0}
  - {id: c2g3, s: 2.5}
  - {id: c2g2, s: 3.0}
  reference_points:
  - {id: c2r1, s: 1.0, clamp: kc2r1}
  - {id: c2r2, s: 3.0, clamp: kc2r2}
  supports:
  - {s: 0.0, pose: {position: [0.0, 0.3, 1.0], tangent: [1, 0, 0]}}
  - {s: 2.0, pose: {position: [1.6, 0.3, 1.0], tangent: [1, 0, 0]}}
  - {s: 4.0, pose: {position: [3.2, 0.3, 1.0], tangent: [1, 0, 0]}}
manipulators:
- {id: m1, pose: {position: [1.6, -0.6, 1.5], tangent: [1, 0, 0]}}
- {id: m2, pose: {position: [1.6, 0.9, 1.5], tangent: [1, 0, 0]}}
interlinks:
- id: l1
  between:
  - {cable: c1, s: 1.0}
  - {cable: c2, s: 1.0}
  length: 0.4
- id: l2
  between:
  - {cable: c1, s: 2.9}
  - {cable: c2, s: 3.1}
  length: 0.4

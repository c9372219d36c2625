# The scenario of Shah & Shah (ICRA 2016) §VI in spirit: three cables, two manipulators.
# Each cable hangs in three bays between permanent supports (z = 1.0 m); the clamps are
# 0.85 m high on the structure. Interlinks: l1 (c1-c2, bay 1), l2 (c2-c3, bay 2), and in the
# long bay 3 l3 (c1-c2) and l4 (c2-c3).
# Episode 1: aligning c1r1 makes l1 taut -> single-step: c2r1 is clamped in the same sets.
# Episode 2: aligning c1r3 makes l3 taut; no single-step works (c2r3 stretches l4), so c2 is
# repositioned by m2, and {c2r3, c3r3} (Algorithm 4) are aligned before m2 lets go.
format: dlotamp-problem/1
name: paper-3x2
clamps:
- {id: kc1r1, pose: {position: [0.8, 0.0, 0.85], tangent: [1, 0, 0]}}
- {id: kc1r2, pose: {position: [2.4, 0.0, 0.85], tangent: [1, 0, 0]}}
- {id: kc1r3, pose: {position: [4.8, 0.0, 0.85], tangent: [1, 0, 0]}}
- {id: kc2r1, pose: {position: [0.8, 0.3, 0.85], tangent: [1, 0, 0]}}
- {id: kc2r2, pose: {position: [2.4, 0.3, 0.85], tangent: [1, 0, 0]}}
- {id: kc2r3, pose: {position: [5.12, 0.3, 0.85], tangent: [1, 0, 0]}}
- {id: kc3r1, pose: {position: [2.4, 0.6, 0.85], tangent: [1, 0, 0]}}
- {id: kc3r2, pose: {position: [4.16, 0.6, 0.85], tangent: [1, 0, 0]}}
- {id: kc3r3, pose: {position: [5.44, 0.6, 0.85], tangent: [1, 0, 0]}}
cables:
- id: c1
  length: 8.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - {id: c1g1, s: 1.0}
  - {id: c1g2, s: 3.0}
  - {id: c1g3, s: 6.0}
  reference_points:
  - {id: c1r1, s: 1.0, clamp: kc1r1}
  - {id: c1r2, s: 3.0, clamp: kc1r2}
  - {id: c1r3, s: 6.0, clamp: kc1r3}
  supports:
  - {s: 0.0, pose: {position: [0.0, 0.0, 1.0], tangent: [1, 0, 0]}}
  - {s: 2.0, pose: {position: [1.6, 0.0, 1.0], tangent: [1, 0, 0]}}
  - {s: 4.0, pose: {position: [3.2, 0.0, 1.0], tangent: [1, 0, 0]}}
  - {s: 8.0, pose: {position: [6.4, 0.0, 1.0], tangent: [1, 0, 0]}}
- id: c2
  length: 8.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - {id: c2g1, s: 1.0}
  - {id: c2g2, s: 3.0}
  - {id: c2g3, s: 5.2}
  - {id: c2g4, s: 5.6}
  - {id: c2g5, s: 6.4}
  reference_points:
  - {id: c2r1, s: 1.0, clamp: kc2r1}
  - {id: c2r2, s: 3.0, clamp: kc2r2}
  - {id: c2r3, s: 6.4, clamp: kc2r3}
  supports:
  - {s: 0.0, pose: {position: [0.0, 0.3, 1.0], tangent: [1, 0, 0]}}
  - {s: 2.0, pose: {position: [1.6, 0.3, 1.0], tangent: [1, 0, 0]}}
  - {s: 4.0, pose: {position: [3.2, 0.3, 1.0], tangent: [1, 0, 0]}}
  - {s: 8.0, pose: {position: [6.4, 0.3, 1.0], tangent: [1, 0, 0]}}
- id: c3
  length: 8.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - {id: c3g1, s: 3.0}
  - {id: c3g2, s: 5.2}
  - {id: c3g3, s: 6.8}
  reference_points:
  - {id: c3r1, s: 3.0, clamp: kc3r1}
  - {id: c3r2, s: 5.2, clamp: kc3r2}
  - {id: c3r3, s: 6.8, clamp: kc3r3}
  supports:
  - {s: 0.0, pose: {position: [0.0, 0.6, 1.0], tangent: [1, 0, 0]}}
  - {s: 2.0, pose: {position: [1.6, 0.6, 1.0], tangent: [1, 0, 0]}}
  - {s: 4.0, pose: {position: [3.2, 0.6, 1.0], tangent: [1, 0, 0]}}
  - {s: 8.0, pose: {position: [6.4, 0.6, 1.0], tangent: [1, 0, 0]}}
manipulators:
- {id: m1, pose: {position: [3.0, -0.6, 1.6], tangent: [1, 0, 0]}}
- {id: m2, pose: {position: [3.0, 1.2, 1.6], tangent: [1, 0, 0]}}
interlinks:
- id: l1
  between:
  - {cable: c1, s: 1.0}
  - {cable: c2, s: 1.0}
  length: 0.4
- id: l2
  between:
  - {cable: c2, s: 3.0}
  - {cable: c3, s: 3.0}
  length: 0.4
- id: l3
  between:
  - {cable: c1, s: 6.0}
  - {cable: c2, s: 6.0}
  length: 0.45
- id: l4
  between:
  - {cable: c2, s: 6.8}
  - {cable: c3, s: 6.8}
  length: 0.4

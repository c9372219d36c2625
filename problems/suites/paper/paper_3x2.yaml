# The scenario of Shah & Shah (ICRA 2016) §VI in spirit: three cables, two manipulators.
# Each cable hangs in three bays between permanent supports (z = 1.0 m). Interlinks: l1
# (c1-c2, bay 1), l2 (c2-c3, bay 2), and in the long bay 3 l3 (c1-c2, at s = 6.0) flanked
# by l4 and l5 (c2-c3, at s = 5.3 and 6.7). In bay 3, c2 and c3 each have two reference
# points, 1.1 m of arc either side of l3, clamped 1.1 m high and drawn towards c1.
# Episode 1: aligning c1r1 makes l1 taut -> single-step: c2r1 is clamped in the same sets.
# Episode 2: aligning c1r3 makes l3 taut; neither c2r3 nor c2r4 alone lifts c2 enough, and
# each stretches l4 or l5 to c3, so c2 is repositioned by m2 at c2g4 (on l3; the only grip
# between the slack links l4 and l5, Fig. 3b), Algorithm 4 lists {c2r3, c3r2, c2r4, c3r3},
# m1 aligns them (c3 first: it is the only order that needs no third manipulator), and
# then m2 is released.
format: dlotamp-problem/1
name: paper-3x2
clamps:
- {id: kc1r1, pose: {position: [0.8, 0.0, 0.85], tangent: [1, 0, 0]}}
- {id: kc1r2, pose: {position: [2.4, 0.0, 0.85], tangent: [1, 0, 0]}}
- {id: kc1r3, pose: {position: [4.8, 0.0, 0.85], tangent: [1, 0, 0]}}
- {id: kc2r1, pose: {position: [0.8, 0.3, 0.85], tangent: [1, 0, 0]}}
- {id: kc2r2, pose: {position: [2.4, 0.3, 0.85], tangent: [1, 0, 0]}}
- {id: kc2r3, pose: {position: [3.9, 0.15, 1.1], tangent: [1, 0, 0]}}
- {id: kc2r4, pose: {position: [5.7, 0.15, 1.1], tangent: [1, 0, 0]}}
- {id: kc3r1, pose: {position: [2.4, 0.6, 0.85], tangent: [1, 0, 0]}}
- {id: kc3r2, pose: {position: [3.9, 0.45, 1.1], tangent: [1, 0, 0]}}
- {id: kc3r3, pose: {position: [5.7, 0.45, 1.1], tangent: [1, 0, 0]}}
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
  - {id: c2g3, s: 4.9}
  - {id: c2g4, s: 6.0}
  - {id: c2g5, s: 7.1}
  reference_points:
  - {id: c2r1, s: 1.0, clamp: kc2r1}
  - {id: c2r2, s: 3.0, clamp: kc2r2}
  - {id: c2r3, s: 4.9, clamp: kc2r3}
  - {id: c2r4, s: 7.1, clamp: kc2r4}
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
  - {id: c3g2, s: 4.9}
  - {id: c3g3, s: 7.1}
  reference_points:
  - {id: c3r1, s: 3.0, clamp: kc3r1}
  - {id: c3r2, s: 4.9, clamp: kc3r2}
  - {id: c3r3, s: 7.1, clamp: kc3r3}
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
  length: 0.4
- id: l4
  between:
  - {cable: c2, s: 5.3}
  - {cable: c3, s: 5.3}
  length: 0.75
- id: l5
  between:
  - {cable: c2, s: 6.7}
  - {cable: c3, s: 6.7}
  length: 0.75

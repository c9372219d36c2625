# A ring of three interlinked cables: three 2 m cables in one bay, each tied to both others
# at its midpoint (l12, l23 and the longer l13 across the ring), three manipulators (the
# scene of infeasible.yaml with a third arm). Clamping any one midpoint, or any two, tears a
# link to the cable left hanging; only the three clamps in one action set keep every link
# slack. The heuristic planner resolves a conflict one corresponding cable at a time (its
# single-step check, Alg. 2, rejects each because it leaves the other link taut) and fails;
# `--planner tamp` grasps all three and clamps them in one set (ring3.plan.json, 2 sets).
format: dlotamp-problem/1
name: ring3
clamps:
- {id: kc1r1, pose: {position: [0.8, 0.0, 0.85], tangent: [1, 0, 0]}}
- {id: kc2r1, pose: {position: [0.8, 0.3, 0.85], tangent: [1, 0, 0]}}
- {id: kc3r1, pose: {position: [0.8, 0.6, 0.85], tangent: [1, 0, 0]}}
cables:
- id: c1
  length: 2.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - {id: c1g2, s: 0.6}
  - {id: c1g1, s: 1.0}
  - {id: c1g3, s: 1.4}
  reference_points:
  - {id: c1r1, s: 1.0, clamp: kc1r1}
  supports:
  - {s: 0.0, pose: {position: [0.0, 0.0, 1.0], tangent: [1, 0, 0]}}
  - {s: 2.0, pose: {position: [1.6, 0.0, 1.0], tangent: [1, 0, 0]}}
- id: c2
  length: 2.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - {id: c2g2, s: 0.6}
  - {id: c2g1, s: 1.0}
  - {id: c2g3, s: 1.4}
  reference_points:
  - {id: c2r1, s: 1.0, clamp: kc2r1}
  supports:
  - {s: 0.0, pose: {position: [0.0, 0.3, 1.0], tangent: [1, 0, 0]}}
  - {s: 2.0, pose: {position: [1.6, 0.3, 1.0], tangent: [1, 0, 0]}}
- id: c3
  length: 2.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - {id: c3g2, s: 0.6}
  - {id: c3g1, s: 1.0}
  - {id: c3g3, s: 1.4}
  reference_points:
  - {id: c3r1, s: 1.0, clamp: kc3r1}
  supports:
  - {s: 0.0, pose: {position: [0.0, 0.6, 1.0], tangent: [1, 0, 0]}}
  - {s: 2.0, pose: {position: [1.6, 0.6, 1.0], tangent: [1, 0, 0]}}
manipulators:
- {id: m1, pose: {position: [0.8, -0.6, 1.5], tangent: [1, 0, 0]}}
- {id: m2, pose: {position: [0.8, 1.2, 1.5], tangent: [1, 0, 0]}}
- {id: m3, pose: {position: [0.8, 0.3, 1.8], tangent: [1, 0, 0]}}
interlinks:
- id: l12
  between:
  - {cable: c1, s: 1.0}
  - {cable: c2, s: 1.0}
  length: 0.4
- id: l23
  between:
  - {cable: c2, s: 1.0}
  - {cable: c3, s: 1.0}
  length: 0.4
- id: l13
  between:
  - {cable: c1, s: 1.0}
  - {cable: c3, s: 1.0}
  length: 0.7

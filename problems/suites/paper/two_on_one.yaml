# Paper §VII's open case: two manipulators on one cable. c1 hangs in one long bay and its
# midpoint c1r1 is clamped 1.4 m high; c2 hangs beside it in two bays split by a support at
# its midpoint, and its quarter points (c2r1, c2r2) are clamped 0.9 m high. Interlinks l1
# and l2 tie c1's quarter points to c2's. Only m1 reaches the clamps; m2 and m3 are short
# arms that reach c2 near its end supports only (grips c2s1, c2s2). Clamping c1r1 lifts both
# of c1's quarter points and tears l1 and l2 unless c2 is lifted in BOTH bays at once, and
# the support between them means no single grasp of c2 can do that. The heuristic planner
# (one manipulator per corresponding cable, Alg. 2-5) fails; `--planner tamp` holds c2 with
# m2 and m3 at once while m1 clamps c1r1, then m1 clamps c2r1 and c2r2.
format: dlotamp-problem/1
name: two-on-one
clamps:
- {id: kc1r1, pose: {position: [1.7, 0.0, 1.4], tangent: [1, 0, 0]}}
- {id: kc2r1, pose: {position: [0.85, 0.3, 0.9], tangent: [1, 0, 0]}}
- {id: kc2r2, pose: {position: [2.55, 0.3, 0.9], tangent: [1, 0, 0]}}
cables:
- id: c1
  length: 3.9
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - {id: c1g1, s: 1.95}
  reference_points:
  - {id: c1r1, s: 1.95, clamp: kc1r1}
  supports:
  - {s: 0.0, pose: {position: [0.0, 0.0, 1.0], tangent: [1, 0, 0]}}
  - {s: 3.9, pose: {position: [3.4, 0.0, 1.0], tangent: [1, 0, 0]}}
- id: c2
  length: 4.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - {id: c2g1, s: 1.0}
  - {id: c2g2, s: 3.0}
  - {id: c2s1, s: 0.6}
  - {id: c2s2, s: 3.4}
  reference_points:
  - {id: c2r1, s: 1.0, clamp: kc2r1}
  - {id: c2r2, s: 3.0, clamp: kc2r2}
  supports:
  - {s: 0.0, pose: {position: [0.0, 0.3, 1.0], tangent: [1, 0, 0]}}
  - {s: 2.0, pose: {position: [1.7, 0.3, 1.0], tangent: [1, 0, 0]}}
  - {s: 4.0, pose: {position: [3.4, 0.3, 1.0], tangent: [1, 0, 0]}}
manipulators:
- {id: m1, pose: {position: [1.7, -0.6, 1.5], tangent: [1, 0, 0]}}
- {id: m2, pose: {position: [0.5, 0.5, 0.8], tangent: [1, 0, 0]}, reach: {center: [0.5, 0.4, 0.75], radius: 0.3}}
- {id: m3, pose: {position: [2.9, 0.5, 0.8], tangent: [1, 0, 0]}, reach: {center: [2.9, 0.4, 0.75], radius: 0.3}}
interlinks:
- id: l1
  between:
  - {cable: c1, s: 0.975}
  - {cable: c2, s: 1.0}
  length: 0.4
- id: l2
  between:
  - {cable: c1, s: 2.925}
  - {cable: c2, s: 3.0}
  length: 0.4

# Hold a cable part-way while another is clamped: three 2 m cables side by side in one bay
# (b, a, c, 0.3 m apart), a tied to b and to c at their midpoints, two manipulators. Every
# clamp lifts its midpoint 0.18 m, more than a link's vertical play (0.12 m) with a
# neighbour at rest: clamping b or c while a hangs tears lab or lac, clamping a while b or c
# hangs tears the other one, and with two arms no single set clamps all three. A must be held
# between rest and clamp (0.09 m up, slack to a neighbour at rest and to one clamped) while
# b is clamped and c is grasped, then a and c are clamped together. The heuristic planner
# repositions a by its control law to slack the link it tore and makes the other one taut
# (it fails); `--planner tamp` holds a part-way (hold_part_way.plan.json, 4 sets).
format: dlotamp-problem/1
name: hold-part-way
clamps:
- {id: ka, pose: {position: [0.8, 0.3, 0.65], tangent: [1, 0, 0]}}
- {id: kb, pose: {position: [0.8, 0.0, 0.65], tangent: [1, 0, 0]}}
- {id: kc, pose: {position: [0.8, 0.6, 0.65], tangent: [1, 0, 0]}}
cables:
- id: a
  length: 2.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - {id: ag, s: 1.0}
  reference_points:
  - {id: ar, s: 1.0, clamp: ka}
  supports:
  - {s: 0.0, pose: {position: [0.0, 0.3, 1.0], tangent: [1, 0, 0]}}
  - {s: 2.0, pose: {position: [1.6, 0.3, 1.0], tangent: [1, 0, 0]}}
- id: b
  length: 2.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - {id: bg, s: 1.0}
  reference_points:
  - {id: br, s: 1.0, clamp: kb}
  supports:
  - {s: 0.0, pose: {position: [0.0, 0.0, 1.0], tangent: [1, 0, 0]}}
  - {s: 2.0, pose: {position: [1.6, 0.0, 1.0], tangent: [1, 0, 0]}}
- id: c
  length: 2.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - {id: cg, s: 1.0}
  reference_points:
  - {id: cr, s: 1.0, clamp: kc}
  supports:
  - {s: 0.0, pose: {position: [0.0, 0.6, 1.0], tangent: [1, 0, 0]}}
  - {s: 2.0, pose: {position: [1.6, 0.6, 1.0], tangent: [1, 0, 0]}}
manipulators:
- {id: m1, pose: {position: [0.8, -0.5, 1.5], tangent: [1, 0, 0]}}
- {id: m2, pose: {position: [0.8, 1.1, 1.5], tangent: [1, 0, 0]}}
interlinks:
- {id: lab, between: [{cable: a, s: 1.0}, {cable: b, s: 1.0}], length: 0.323}
- {id: lac, between: [{cable: a, s: 1.0}, {cable: c, s: 1.0}], length: 0.323}

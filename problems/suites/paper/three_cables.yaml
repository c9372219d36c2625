# Three 4 m cables side by side, three reference points each, neighbours interlinked.
# Used by bench/validate.py (a 20-set replay) and the validator tests.
format: dlotamp-problem/1
name: three-cables
clamps:
  - {id: k11, pose: {position: [0.75, 0.0, 1.2], tangent: [1, 0, 0]}}
  - {id: k12, pose: {position: [1.5, 0.0, 1.2], tangent: [1, 0, 0]}}
  - {id: k13, pose: {position: [2.25, 0.0, 1.2], tangent: [1, 0, 0]}}
  - {id: k21, pose: {position: [0.75, 0.3, 1.2], tangent: [1, 0, 0]}}
  - {id: k22, pose: {position: [1.5, 0.3, 1.2], tangent: [1, 0, 0]}}
  - {id: k23, pose: {position: [2.25, 0.3, 1.2], tangent: [1, 0, 0]}}
  - {id: k31, pose: {position: [0.75, 0.6, 1.2], tangent: [1, 0, 0]}}
  - {id: k32, pose: {position: [1.5, 0.6, 1.2], tangent: [1, 0, 0]}}
  - {id: k33, pose: {position: [2.25, 0.6, 1.2], tangent: [1, 0, 0]}}
cables:
  - id: c1
    length: 4.0
    bending_stiffness: 0.2
    torsional_stiffness: 0.15
    weight: 1.0
    grip_points: [{id: c1g1, s: 1.0}, {id: c1g2, s: 2.0}, {id: c1g3, s: 3.0}]
    reference_points: [{id: c1r1, s: 1.0, clamp: k11}, {id: c1r2, s: 2.0, clamp: k12}, {id: c1r3, s: 3.0, clamp: k13}]
    supports:
      - {s: 0.0, pose: {position: [0.0, 0.0, 1.0], tangent: [1, 0, 0]}}
      - {s: 4.0, pose: {position: [3.0, 0.0, 1.0], tangent: [1, 0, 0]}}
  - id: c2
    length: 4.0
    bending_stiffness: 0.2
    torsional_stiffness: 0.15
    weight: 1.0
    grip_points: [{id: c2g1, s: 1.0}, {id: c2g2, s: 2.0}, {id: c2g3, s: 3.0}]
    reference_points: [{id: c2r1, s: 1.0, clamp: k21}, {id: c2r2, s: 2.0, clamp: k22}, {id: c2r3, s: 3.0, clamp: k23}]
    supports:
      - {s: 0.0, pose: {position: [0.0, 0.3, 1.0], tangent: [1, 0, 0]}}
      - {s: 4.0, pose: {position: [3.0, 0.3, 1.0], tangent: [1, 0, 0]}}
  - id: c3
    length: 4.0
    bending_stiffness: 0.2
    torsional_stiffness: 0.15
    weight: 1.0
    grip_points: [{id: c3g1, s: 1.0}, {id: c3g2, s: 2.0}, {id: c3g3, s: 3.0}]
    reference_points: [{id: c3r1, s: 1.0, clamp: k31}, {id: c3r2, s: 2.0, clamp: k32}, {id: c3r3, s: 3.0, clamp: k33}]
    supports:
      - {s: 0.0, pose: {position: [0.0, 0.6, 1.0], tangent: [1, 0, 0]}}
      - {s: 4.0, pose: {position: [3.0, 0.6, 1.0], tangent: [1, 0, 0]}}
manipulators:
  - {id: m1, pose: {position: [1.5, -0.6, 1.6], tangent: [1, 0, 0]}}
  - {id: m2, pose: {position: [1.5, 0.3, 1.6], tangent: [1, 0, 0]}}
  - {id: m3, pose: {position: [1.5, 1.2, 1.6], tangent: [1, 0, 0]}}
interlinks:
  - {id: l1, between: [{cable: c1, s: 1.0}, {cable: c2, s: 1.0}], length: 0.4}
  - {id: l2, between: [{cable: c2, s: 2.0}, {cable: c3, s: 2.0}], length: 0.4}
  - {id: l3, between: [{cable: c1, s: 3.0}, {cable: c2, s: 3.0}], length: 0.4}

# bench/limits.py twenty_cables(6): a bay of 6 parallel cables, 4 arms, 10 interlinks
format: dlotamp-problem/1
name: 6-cables
clamps:
- id: kc1r1
  pose:
    position:
    - 0.8
    - 0.0
    - 0.85
    tangent:
    - 1
    - 0
    - 0
- id: kc1r2
  pose:
    position:
    - 2.4
    - 0.0
    - 0.85
    tangent:
    - 1
    - 0
    - 0
- id: kc2r1
  pose:
    position:
    - 0.8
    - 0.3
    - 0.85
    tangent:
    - 1
    - 0
    - 0
- id: kc2r2
  pose:
    position:
    - 2.4
    - 0.3
    - 0.85
    tangent:
    - 1
    - 0
    - 0
- id: kc3r1
  pose:
    position:
    - 0.8
    - 0.6
    - 0.85
    tangent:
    - 1
    - 0
    - 0
- id: kc3r2
  pose:
    position:
    - 2.4
    - 0.6
    - 0.85
    tangent:
    - 1
    - 0
    - 0
- id: kc4r1
  pose:
    position:
    - 0.8
    - 0.9
    - 0.85
    tangent:
    - 1
    - 0
    - 0
- id: kc4r2
  pose:
    position:
    - 2.4
    - 0.9
    - 0.85
    tangent:
    - 1
    - 0
    - 0
- id: kc5r1
  pose:
    position:
    - 0.8
    - 1.2
    - 0.85
    tangent:
    - 1
    - 0
    - 0
- id: kc5r2
  pose:
    position:
    - 2.4
    - 1.2
    - 0.85
    tangent:
    - 1
    - 0
    - 0
- id: kc6r1
  pose:
    position:
    - 0.8
    - 1.5
    - 0.85
    tangent:
    - 1
    - 0
    - 0
- id: kc6r2
  pose:
    position:
    - 2.4
    - 1.5
    - 0.85
    tangent:
    - 1
    - 0
    - 0
cables:
- id: c1
  length: 4.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - id: c1g1
    s: 1.0
  - id: c1g2
    s: 3.0
  reference_points:
  - id: c1r1
    s: 1.0
    clamp: kc1r1
  - id: c1r2
    s: 3.0
    clamp: kc1r2
  supports:
  - s: 0.0
    pose:
      position:
      - 0.0
      - 0.0
      - 1.0
      tangent:
      - 1
      - 0
      - 0
  - s: 2.0
    pose:
      position:
      - 1.6
      - 0.0
      - 1.0
      tangent:
      - 1
      - 0
      - 0
  - s: 4.0
    pose:
      position:
      - 3.2
      - 0.0
      - 1.0
      tangent:
      - 1
      - 0
      - 0
- id: c2
  length: 4.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - id: c2g1
    s: 1.0
  - id: c2g2
    s: 3.0
  reference_points:
  - id: c2r1
    s: 1.0
    clamp: kc2r1
  - id: c2r2
    s: 3.0
    clamp: kc2r2
  supports:
  - s: 0.0
    pose:
      position:
      - 0.0
      - 0.3
      - 1.0
      tangent:
      - 1
      - 0
      - 0
  - s: 2.0
    pose:
      position:
      - 1.6
      - 0.3
      - 1.0
      tangent:
      - 1
      - 0
      - 0
  - s: 4.0
    pose:
      position:
      - 3.2
      - 0.3
      - 1.0
      tangent:
      - 1
      - 0
      - 0
- id: c3
  length: 4.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - id: c3g1
    s: 1.0
  - id: c3g2
    s: 3.0
  reference_points:
  - id: c3r1
    s: 1.0
    clamp: kc3r1
  - id: c3r2
    s: 3.0
    clamp: kc3r2
  supports:
  - s: 0.0
    pose:
      position:
      - 0.0
      - 0.6
      - 1.0
      tangent:
      - 1
      - 0
      - 0
  - s: 2.0
    pose:
      position:
      - 1.6
      - 0.6
      - 1.0
      tangent:
      - 1
      - 0
      - 0
  - s: 4.0
    pose:
      position:
      - 3.2
      - 0.6
      - 1.0
      tangent:
      - 1
      - 0
      - 0
- id: c4
  length: 4.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - id: c4g1
    s: 1.0
  - id: c4g2
    s: 3.0
  reference_points:
  - id: c4r1
    s: 1.0
    clamp: kc4r1
  - id: c4r2
    s: 3.0
    clamp: kc4r2
  supports:
  - s: 0.0
    pose:
      position:
      - 0.0
      - 0.9
      - 1.0
      tangent:
      - 1
      - 0
      - 0
  - s: 2.0
    pose:
      position:
      - 1.6
      - 0.9
      - 1.0
      tangent:
      - 1
      - 0
      - 0
  - s: 4.0
    pose:
      position:
      - 3.2
      - 0.9
      - 1.0
      tangent:
      - 1
      - 0
      - 0
- id: c5
  length: 4.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - id: c5g1
    s: 1.0
  - id: c5g2
    s: 3.0
  reference_points:
  - id: c5r1
    s: 1.0
    clamp: kc5r1
  - id: c5r2
    s: 3.0
    clamp: kc5r2
  supports:
  - s: 0.0
    pose:
      position:
      - 0.0
      - 1.2
      - 1.0
      tangent:
      - 1
      - 0
      - 0
  - s: 2.0
    pose:
      position:
      - 1.6
      - 1.2
      - 1.0
      tangent:
      - 1
      - 0
      - 0
  - s: 4.0
    pose:
      position:
      - 3.2
      - 1.2
      - 1.0
      tangent:
      - 1
      - 0
      - 0
- id: c6
  length: 4.0
  bending_stiffness: 1.0
  torsional_stiffness: 0.8
  weight: 1.0
  grip_points:
  - id: c6g1
    s: 1.0
  - id: c6g2
    s: 3.0
  reference_points:
  - id: c6r1
    s: 1.0
    clamp: kc6r1
  - id: c6r2
    s: 3.0
    clamp: kc6r2
  supports:
  - s: 0.0
    pose:
      position:
      - 0.0
      - 1.5
      - 1.0
      tangent:
      - 1
      - 0
      - 0
  - s: 2.0
    pose:
      position:
      - 1.6
      - 1.5
      - 1.0
      tangent:
      - 1
      - 0
      - 0
  - s: 4.0
    pose:
      position:
      - 3.2
      - 1.5
      - 1.0
      tangent:
      - 1
      - 0
      - 0
manipulators:
- id: m1
  pose:
    position:
    - 1.6
    - -0.6
    - 1.5
    tangent:
    - 1
    - 0
    - 0
- id: m2
  pose:
    position:
    - 1.6
    - 0.3
    - 1.5
    tangent:
    - 1
    - 0
    - 0
- id: m3
  pose:
    position:
    - 1.6
    - 1.2
    - 1.5
    tangent:
    - 1
    - 0
    - 0
- id: m4
  pose:
    position:
    - 1.6
    - 2.1
    - 1.5
    tangent:
    - 1
    - 0
    - 0
interlinks:
- id: l1_2_1
  between:
  - cable: c1
    s: 1.0
  - cable: c2
    s: 1.0
  length: 0.4
- id: l1_2_2
  between:
  - cable: c1
    s: 3.0
  - cable: c2
    s: 3.0
  length: 0.4
- id: l2_3_1
  between:
  - cable: c2
    s: 1.0
  - cable: c3
    s: 1.0
  length: 0.4
- id: l2_3_2
  between:
  - cable: c2
    s: 3.0
  - cable: c3
    s: 3.0
  length: 0.4
- id: l3_4_1
  between:
  - cable: c3
    s: 1.0
  - cable: c4
    s: 1.0
  length: 0.4
- id: l3_4_2
  between:
  - cable: c3
    s: 3.0
  - cable: c4
    s: 3.0
  length: 0.4
- id: l4_5_1
  between:
  - cable: c4
    s: 1.0
  - cable: c5
    s: 1.0
  length: 0.4
- id: l4_5_2
  between:
  - cable: c4
    s: 3.0
  - cable: c5
    s: 3.0
  length: 0.4
- id: l5_6_1
  between:
  - cable: c5
    s: 1.0
  - cable: c6
    s: 1.0
  length: 0.4
- id: l5_6_2
  between:
  - cable: c5
    s: 3.0
  - cable: c6
    s: 3.0
  length: 0.4

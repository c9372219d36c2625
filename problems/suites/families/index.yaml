format: dlotamp-suite/1
suite: families
commands:
  - dlotamp generate bay -n 5 --seed 100 -o problems/suites/families
  - dlotamp generate chain -n 4 --seed 100 -o problems/suites/families
  - dlotamp generate hanging -n 4 --seed 100 -o problems/suites/families
  - dlotamp generate crossing -n 4 --seed 100 -o problems/suites/families
  - dlotamp generate scale -n 3 --seed 100 -o problems/suites/families
  - dlotamp generate needs-two -n 4 --seed 100 -o problems/suites/families
  - dlotamp generate infeasible -n 6 --seed 100 -o problems/suites/families
  - dlotamp generate chain -n 1 --seed 0 --cables 5 --bays 1 --links-per-pair 2 --manipulators 4 -o problems/suites/families
  - dlotamp generate scale -n 1 --seed 0 --cables 10 --bays 3 --interlinks 40 --manipulators 4 -o problems/suites/families
  - dlotamp generate chain -n 1 --seed 0 --cables 4 --bays 2 --links-per-pair 4 --manipulators 3 -o problems/suites/families
problems:
  - {file: bay-100.yaml, name: bay-100, family: bay, seed: 100, expected: null, reason: null}
  - {file: bay-101.yaml, name: bay-101, family: bay, seed: 101, expected: null, reason: null}
  - {file: bay-102.yaml, name: bay-102, family: bay, seed: 102, expected: null, reason: null}
  - {file: bay-103.yaml, name: bay-103, family: bay, seed: 103, expected: null, reason: null}
  - {file: bay-104.yaml, name: bay-104, family: bay, seed: 104, expected: null, reason: null}
  - file: chain-0-k4-b2-l4-m3.yaml
    name: chain-0-k4-b2-l4-m3
    family: chain
    seed: 0
    expected: null
    reason: null
  - file: chain-0-k5-b1-l2-m4.yaml
    name: chain-0-k5-b1-l2-m4
    family: chain
    seed: 0
    expected: null
    reason: null
  - file: chain-100.yaml
    name: chain-100
    family: chain
    seed: 100
    expected: null
    reason: null
  - file: chain-101.yaml
    name: chain-101
    family: chain
    seed: 101
    expected: null
    reason: null
  - file: chain-102.yaml
    name: chain-102
    family: chain
    seed: 102
    expected: null
    reason: null
  - file: chain-103.yaml
    name: chain-103
    family: chain
    seed: 103
    expected: null
    reason: null
  - file: crossing-100.yaml
    name: crossing-100
    family: crossing
    seed: 100
    expected: null
    reason: null
  - file: crossing-101.yaml
    name: crossing-101
    family: crossing
    seed: 101
    expected: null
    reason: null
  - file: crossing-102.yaml
    name: crossing-102
    family: crossing
    seed: 102
    expected: null
    reason: null
  - file: crossing-103.yaml
    name: crossing-103
    family: crossing
    seed: 103
    expected: null
    reason: null
  - file: hanging-100.yaml
    name: hanging-100
    family: hanging
    seed: 100
    expected: null
    reason: null
  - file: hanging-101.yaml
    name: hanging-101
    family: hanging
    seed: 101
    expected: null
    reason: null
  - file: hanging-102.yaml
    name: hanging-102
    family: hanging
    seed: 102
    expected: null
    reason: null
  - file: hanging-103.yaml
    name: hanging-103
    family: hanging
    seed: 103
    expected: null
    reason: null
  - file: infeasible-100.yaml
    name: infeasible-100
    family: infeasible
    seed: 100
    expected: infeasible
    reason: 'a ring of 4 cables, every pair interlinked, with 2 manipulator(s): each clamped midpoint tears its link to any cable at rest, so the first clamp needs all 4 cables held in one set'
  - file: infeasible-101.yaml
    name: infeasible-101
    family: infeasible
    seed: 101
    expected: infeasible
    reason: 'a ring of 3 cables, every pair interlinked, with 2 manipulator(s): each clamped midpoint tears its link to any cable at rest, so the first clamp needs all 3 cables held in one set'
  - file: infeasible-102.yaml
    name: infeasible-102
    family: infeasible
    seed: 102
    expected: infeasible
    reason: 'a ring of 3 cables, every pair interlinked, with 1 manipulator(s): each clamped midpoint tears its link to any cable at rest, so the first clamp needs all 3 cables held in one set'
  - file: infeasible-103.yaml
    name: infeasible-103
    family: infeasible
    seed: 103
    expected: infeasible
    reason: 'clamp kc2r1 lies outside every manipulator''s reach ball: a clamp action leaves its manipulator at the clamp, out of reach, so c2r1 can never be clamped'
  - file: infeasible-104.yaml
    name: infeasible-104
    family: infeasible
    seed: 104
    expected: infeasible
    reason: 'interlink l1 ties c1r1 to c2r1, whose clamps are 0.426 m apart, more than its length 0.3397 m: the goal state itself tears it'
  - file: infeasible-105.yaml
    name: infeasible-105
    family: infeasible
    seed: 105
    expected: infeasible
    reason: 'interlink l1 ties c1r1 to c2r1, whose clamps are 0.370 m apart, more than its length 0.3116 m: the goal state itself tears it'
  - file: needs-two-100.yaml
    name: needs-two-100
    family: needs-two
    seed: 100
    expected: feasible
    reason: clamping any proper subset of the references tears an interlink, so one set must clamp all of them; the witness (grasp every reference, then clamp all in one set) validates
  - file: needs-two-101.yaml
    name: needs-two-101
    family: needs-two
    seed: 101
    expected: feasible
    reason: clamping any proper subset of the references tears an interlink, so one set must clamp all of them; the witness (grasp every reference, then clamp all in one set) validates
  - file: needs-two-102.yaml
    name: needs-two-102
    family: needs-two
    seed: 102
    expected: feasible
    reason: clamping any proper subset of the references tears an interlink, so one set must clamp all of them; the witness (grasp every reference, then clamp all in one set) validates
  - file: needs-two-103.yaml
    name: needs-two-103
    family: needs-two
    seed: 103
    expected: feasible
    reason: clamping any proper subset of the references tears an interlink, so one set must clamp all of them; the witness (grasp every reference, then clamp all in one set) validates
  - file: scale-0-k10-b3-i40-m4.yaml
    name: scale-0-k10-b3-i40-m4
    family: scale
    seed: 0
    expected: null
    reason: null
  - file: scale-100.yaml
    name: scale-100
    family: scale
    seed: 100
    expected: null
    reason: null
  - file: scale-101.yaml
    name: scale-101
    family: scale
    seed: 101
    expected: null
    reason: null
  - file: scale-102.yaml
    name: scale-102
    family: scale
    seed: 102
    expected: null
    reason: null

format: dlotamp-suite/1
suite: smoke
commands:
  - dlotamp generate bay -n 2 --seed 0 --cables 2 -o problems/suites/smoke
  - dlotamp generate hanging -n 1 --seed 0 -o problems/suites/smoke
  - dlotamp generate chain -n 1 --seed 0 -o problems/suites/smoke
  - dlotamp generate needs-two -n 1 --seed 0 -o problems/suites/smoke
  - dlotamp generate infeasible -n 2 --seed 0 -o problems/suites/smoke
problems:
  - {file: bay-0-k2.yaml, name: bay-0-k2, family: bay, seed: 0, expected: null, reason: null}
  - {file: bay-1-k2.yaml, name: bay-1-k2, family: bay, seed: 1, expected: null, reason: null}
  - {file: chain-0.yaml, name: chain-0, family: chain, seed: 0, expected: null, reason: null}
  - file: hanging-0.yaml
    name: hanging-0
    family: hanging
    seed: 0
    expected: null
    reason: null
  - file: infeasible-0.yaml
    name: infeasible-0
    family: infeasible
    seed: 0
    expected: infeasible
    reason: 'interlink l1 ties c1r1 to c2r1, whose clamps are 0.570 m apart, more than its length 0.4096 m: the goal state itself tears it'
  - file: infeasible-1.yaml
    name: infeasible-1
    family: infeasible
    seed: 1
    expected: infeasible
    reason: 'clamp kc2r1 lies outside every manipulator''s reach ball: a clamp action leaves its manipulator at the clamp, out of reach, so c2r1 can never be clamped'
  - file: needs-two-0.yaml
    name: needs-two-0
    family: needs-two
    seed: 0
    expected: feasible
    reason: clamping any proper subset of the references tears an interlink, so one set must clamp all of them; the witness (grasp every reference, then clamp all in one set) validates

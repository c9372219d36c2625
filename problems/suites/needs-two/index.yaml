format: dlotamp-suite/1
suite: needs-two
commands:
  - dlotamp generate needs-two -n 3 --seed 100 -o problems/suites/needs-two
  - dlotamp generate needs-two -n 3 --seed 1100 -o problems/suites/needs-two
  - dlotamp generate needs-two -n 3 --seed 2100 -o problems/suites/needs-two
problems:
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
  - file: needs-two-1100.yaml
    name: needs-two-1100
    family: needs-two
    seed: 1100
    expected: feasible
    reason: 'clamping c1 lifts both of its interlinked points, so c2, split by a middle support, must be lifted in both bays at once: two manipulators on c2 while c1 is clamped; the heuristic planner (one manipulator per cable) fails, the TAMP search''s plan validates'
  - file: needs-two-1101.yaml
    name: needs-two-1101
    family: needs-two
    seed: 1101
    expected: feasible
    reason: 'clamping c1 lifts both of its interlinked points, so c2, split by a middle support, must be lifted in both bays at once: two manipulators on c2 while c1 is clamped; the heuristic planner (one manipulator per cable) fails, the TAMP search''s plan validates'
  - file: needs-two-1102.yaml
    name: needs-two-1102
    family: needs-two
    seed: 1102
    expected: feasible
    reason: 'clamping c1 lifts both of its interlinked points, so c2, split by a middle support, must be lifted in both bays at once: two manipulators on c2 while c1 is clamped; the heuristic planner (one manipulator per cable) fails, the TAMP search''s plan validates'
  - file: needs-two-2100.yaml
    name: needs-two-2100
    family: needs-two
    seed: 2100
    expected: feasible
    reason: clamping any one cable with the others at rest tears an interlink and two manipulators cannot clamp all three at once, so c2 must be held part-way up while c1 is clamped; the heuristic planner fails, the TAMP search's plan validates
  - file: needs-two-2101.yaml
    name: needs-two-2101
    family: needs-two
    seed: 2101
    expected: feasible
    reason: clamping any one cable with the others at rest tears an interlink and two manipulators cannot clamp all three at once, so c2 must be held part-way up while c1 is clamped; the heuristic planner fails, the TAMP search's plan validates
  - file: needs-two-2102.yaml
    name: needs-two-2102
    family: needs-two
    seed: 2102
    expected: feasible
    reason: clamping any one cable with the others at rest tears an interlink and two manipulators cannot clamp all three at once, so c2 must be held part-way up while c1 is clamped; the heuristic planner fails, the TAMP search's plan validates

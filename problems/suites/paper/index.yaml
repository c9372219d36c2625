format: dlotamp-suite/1
suite: paper
commands: []
# Copies of the hand-made problems of problems/ (cp problems/*.yaml problems/suites/paper/).
# expected: feasible where a plan is known to validate (the heuristic planner's, or the
# shipped PLAN.json), infeasible where the file's comment proves it.
problems:
  - file: infeasible.yaml
    name: infeasible
    family: paper
    seed: null
    expected: infeasible
    reason: a ring of three cables, every pair interlinked, with two manipulators
  - {file: paper_3x2.yaml, name: paper-3x2, family: paper, seed: null, expected: feasible, reason: problems/paper_3x2.plan.json validates}
  - {file: ring3.yaml, name: ring3, family: paper, seed: null, expected: feasible, reason: problems/ring3.plan.json validates}
  - {file: single_step.yaml, name: single-step, family: paper, seed: null, expected: feasible, reason: the heuristic planner's plan validates}
  - {file: six_cables.yaml, name: six-cables, family: paper, seed: null, expected: feasible, reason: the heuristic planner's plan validates}
  - {file: three_cables.yaml, name: three-cables, family: paper, seed: null, expected: feasible, reason: the heuristic planner's plan validates}
  - {file: tutorial.yaml, name: tutorial, family: paper, seed: null, expected: feasible, reason: the heuristic planner's plan validates}
  - {file: two_cables.yaml, name: two-cables, family: paper, seed: null, expected: feasible, reason: problems/two_cables.plan.json validates}
  - {file: two_on_one.yaml, name: two-on-one, family: paper, seed: null, expected: feasible, reason: problems/two_on_one.plan.json validates}

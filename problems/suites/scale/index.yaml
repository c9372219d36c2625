format: dlotamp-suite/1
suite: scale
commands:
  - dlotamp generate scale -n 1 --seed 0 --cables 10 -o problems/suites/scale
  - dlotamp generate scale -n 1 --seed 0 --cables 20 -o problems/suites/scale
  - dlotamp generate scale -n 1 --seed 0 --cables 40 -o problems/suites/scale
  - dlotamp generate scale -n 1 --seed 3 --cables 40 -o problems/suites/scale
problems:
  - file: scale-0-k10.yaml
    name: scale-0-k10
    family: scale
    seed: 0
    expected: null
    reason: null
  - file: scale-0-k20.yaml
    name: scale-0-k20
    family: scale
    seed: 0
    expected: null
    reason: null
  - file: scale-0-k40.yaml
    name: scale-0-k40
    family: scale
    seed: 0
    expected: null
    reason: null
  - file: scale-3-k40.yaml
    name: scale-3-k40
    family: scale
    seed: 3
    expected: null
    reason: null

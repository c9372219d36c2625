"""How the time of a cold heavy solve depends on what ran before it (issue 21, item 5).

Run: ``.venv/bin/python bench/cache_state.py [--cases N] [--seed S]``. Times our cold
planar solve of ``bench/shape.py``'s heavy cases (w L³/EI 100–1000) in a row, and each
solve after a pause: a busy loop of pure Python for 0.5–50 ms (it touches almost no
memory) or a sleep, and after a ``solve_bvp`` of the same case. Prints one row per state:
median and p90 of the CPU time of the solving thread, and the median against the solves in
a row; then the medians of the 1st to 6th solve after a 20 ms pause (how many solves it
takes to recover). On this shared host the time after a pause measures the machine as much
as the solver: it is why ``bench/shape.py`` gives its heavy speed-ups in three states
(docs/shape-model.md, "Heavy cables").
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from shape import Case, bvp_solve, cold_solve, heavy_cases, make_cases, pause, warm_up  # noqa: E402


def _times(cases: list[Case], before: Callable[[Case], object]) -> list[float]:
    out = []
    for case in cases:
        before(case)
        out.append(cold_solve(case)[1])
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=40)
    parser.add_argument("--seed", type=int, default=2018)
    args = parser.parse_args()
    warm_up(make_cases(4, 2016))  # as bench/shape.py
    cases = heavy_cases(args.cases, args.seed)
    load = os.getloadavg()[0]
    states: list[tuple[str, Callable[[Case], object]]] = [("in a row", lambda c: None)]
    states += [(f"after {1e3 * d:g} ms busy", lambda c, d=d: pause(d))
               for d in (0.0005, 0.002, 0.005, 0.02, 0.05)]  # fmt: skip
    states += [("after 20 ms asleep", lambda c: time.sleep(0.02)),
               ("after solve_bvp", bvp_solve)]  # fmt: skip
    print(f"cold heavy solves ({len(cases)} cases, seed {args.seed}), CPU ms of the solving "
          f"thread; load average {load:.2f} on {os.cpu_count()} CPUs")  # fmt: skip
    print(f"{'state':<22}{'median':>9}{'p90':>9}{'vs row':>9}")
    base = 0.0
    for label, before in states:
        times = 1e3 * np.array(_times(cases, before))
        median = float(np.median(times))
        base = base or median
        print(f"{label:<22}{median:9.3f}{np.percentile(times, 90):9.3f}{median / base:8.2f}x")
    runs = []
    for r in range(len(cases) // 2):
        pause(0.02)
        group = [cases[(6 * r + k) % len(cases)] for k in range(6)]
        runs.append([cold_solve(c)[1] for c in group])
    after = 1e3 * np.median(np.array(runs), axis=0)
    print("the 1st to 6th solve after a 20 ms pause, median ms: "
          + " ".join(f"{m:.3f}" for m in after))  # fmt: skip


if __name__ == "__main__":
    main()

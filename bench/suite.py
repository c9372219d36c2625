"""The same suite on the ``dask`` executor and on ``serial``: rows identical, wall-time ratio.

Run: ``.venv/bin/python bench/suite.py [SUITE ...] [--planners A,B] [--jobs N]
[--time-limit S] [--repeats N]`` (default: ``problems/suites/families`` when it exists,
else ``problems/``; planners heuristic,tamp,fd; 2 jobs). Prints, per executor, the median
wall time of the whole run over ``--repeats`` runs (the dask one includes starting its
``LocalCluster``) and the median planning time per planner; then whether every row's facts
(status, validity, action sets, actions) agree between the two
executors, listing any row that differs.
"""

from __future__ import annotations

import argparse
import logging
import statistics
import sys
import time
from pathlib import Path

from tamp import PlannerConfig
from tamp.suite import (
    ExecutorOptions,
    Row,
    in_task_order,
    load_suites,
    make_tasks,
    run_tasks,
    suite_files,
)

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("suites", nargs="*", type=Path)
    parser.add_argument("--planners", default="heuristic,tamp,fd")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.ERROR)
    default = ROOT / "problems" / "suites" / "families"
    suites = args.suites or [default if default.is_dir() else ROOT / "problems"]
    files = suite_files(suites)
    planners = [p for p in args.planners.split(",") if p]
    tasks = make_tasks(files, load_suites(files), planners, PlannerConfig(args.time_limit))
    print(f"{len(files)} problems x {len(planners)} planners = {len(tasks)} tasks")
    walls: dict[str, list[float]] = {}
    rows: dict[str, list[Row]] = {}
    for executor in ("serial", "dask"):
        options = ExecutorOptions(jobs=1 if executor == "serial" else args.jobs)
        for _ in range(max(args.repeats, 1)):
            t0 = time.perf_counter()
            rows[executor] = in_task_order(run_tasks(tasks, executor, options), tasks)
            walls.setdefault(executor, []).append(time.perf_counter() - t0)
    header = f"{'executor':<10}{'jobs':>5}{'wall s':>9}" + "".join(
        f"{p + ' med s':>16}" for p in planners
    )
    print(header)
    print("-" * len(header))
    for executor in ("serial", "dask"):
        med = {
            p: statistics.median([r.time_s for r in rows[executor] if r.planner == p] or [0.0])
            for p in planners
        }
        jobs = 1 if executor == "serial" else args.jobs
        line = f"{executor:<10}{jobs:>5}{statistics.median(walls[executor]):>9.2f}"
        print(line + "".join(f"{med[p]:>16.3f}" for p in planners))
    ratio = statistics.median(walls["serial"]) / statistics.median(walls["dask"])
    print(f"wall-time ratio serial / dask: {ratio:.2f}")
    differ = [
        (a, b) for a, b in zip(rows["serial"], rows["dask"], strict=True) if a.facts() != b.facts()
    ]
    print(f"rows identical (facts): {'yes' if not differ else 'NO'} ({len(tasks)} rows)")
    for a, b in differ:
        print(f"  {a.problem} / {a.planner}: serial {a.facts()[4:]} dask {b.facts()[4:]}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())

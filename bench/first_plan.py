"""Time to tamp's first plan against the heuristic's time (issue 19: at most 3x).

Run: ``.venv/bin/python bench/first_plan.py [SUITE ...] [--repeats N]`` (default: every
suite under ``problems/suites``). For every problem whose heuristic plan is valid with
5 motion samples, it runs, interleaved ``--repeats`` times in this one process, the
heuristic (``plan(problem, "heuristic")``) and tamp (``plan(problem, "tamp")``), and
prints per problem the medians of the heuristic's wall time, tamp's time to its first
plan (``stats["first_plan_ms"]``: the heuristic's plan once it has replayed with motion
samples, or the search's first plan when that comes sooner) and their ratio; then the
median and worst ratio over the problems. Interleaving in one process puts both planners
under the same load and the same warm compiled functions; wall times are still those of
a shared machine.

tamp runs with ``SearchOptions(patience=0, patience_floor_s=0)``: its search after the
incumbent stops at once, which leaves the time to the first plan as it is and saves the
search's minutes. A problem of several interlink components is planned one component at
a time by both, and tamp's first plan comes once its last component has one.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from domain.model import Problem
from domain.validate import MOTION_SAMPLES, validate_plan
from tamp import Deadline, PlannerConfig, PlanResult, plan
from tamp.decompose import plan_by_components
from tamp.search import SearchOptions, plan_tamp
from tamp.suite.files import load_suites, suite_files

FAST = SearchOptions(patience=0.0, patience_floor_s=0.0)
"""tamp without its search after the incumbent (the first plan is unchanged)."""


def _fast_tamp(
    problem: Problem, config: PlannerConfig, *, deadline: Deadline | None = None
) -> PlanResult:
    return plan_tamp(problem, config, FAST, deadline=deadline)


def first_plan_s(problem: Problem, config: PlannerConfig) -> tuple[float, str]:
    result = plan_by_components(problem, _fast_tamp, config)
    ms = result.stats.get("first_plan_ms")
    return (float("nan") if ms is None else ms / 1000), result.stats.get("incumbent", "search")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    root = Path(__file__).parents[1] / "problems" / "suites"
    parser.add_argument("suites", nargs="*", type=Path, default=sorted(root.iterdir()))
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--time-limit", type=float, default=60.0)
    args = parser.parse_args()
    config = PlannerConfig(time_limit_s=args.time_limit)
    ratios: list[tuple[float, str]] = []
    print(f"{'problem':<34} {'heuristic s':>11} {'tamp first s':>12} {'ratio':>6}  first plan from")
    files = suite_files(args.suites)
    for path, problem in zip(files, load_suites(files), strict=True):
        label = f"{path.parent.name}/{path.name}"
        found = plan(problem, "heuristic", config)
        if found.plan is None:
            continue
        if not validate_plan(problem, found.plan, motion_samples=MOTION_SAMPLES).valid:
            continue
        heuristic, first, source = [], [], ""
        for _ in range(max(args.repeats, 1)):
            t0 = time.perf_counter()
            plan(problem, "heuristic", config)
            heuristic.append(time.perf_counter() - t0)
            took, source = first_plan_s(problem, config)
            first.append(took)
        h, f = statistics.median(heuristic), statistics.median(first)
        ratios.append((f / h, label))
        print(f"{label:<34} {h:>11.3f} {f:>12.3f} {f / h:>6.2f}  {source}", flush=True)
    if ratios:
        ratios.sort()
        over = [name for r, name in ratios if r > 3]
        print(
            f"\n{len(ratios)} problems: ratio median "
            f"{statistics.median(r for r, _ in ratios):.2f}, "
            f"worst {ratios[-1][0]:.2f} ({ratios[-1][1]}); above 3: {len(over)}"
            + (f" ({', '.join(over)})" if over else "")
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

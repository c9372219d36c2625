"""Symbolic planners (Fast Downward, pyperplan) with geometric refinement, per scenario,
side by side with the paper's heuristic planner.

Columns: planner, outcome (valid plan / no plan), median total time, median grounding +
planning time in the symbolic engine, refinement rounds, oracle calls (certificates evaluated
/ memo hits), shape solves, plan length (action sets / actions), all of the last run (the
planners are deterministic, so only the times vary between runs; an outcome marked ``*``
changed between runs). The last run's plan is checked again by the validator.

Run: ``.venv/bin/python bench/symbolic.py [PROBLEM.yaml ...] [--time-limit S] [--repeats N]``
(default: every ``problems/*.yaml``, one run each).
"""

from __future__ import annotations

import argparse
import logging
import statistics
import warnings
from pathlib import Path

from domain import load_problem, validate_plan
from tamp.planner import PLANNERS, PlannerConfig, PlanResult, plan

ROOT = Path(__file__).parents[1]
ENGINES = ("fd", "pyperplan", "heuristic")


def row(name: str, runs: list[PlanResult], valid: bool | None) -> str:
    """One table row: outcome, counts and plan of the last run, median times of ``runs``."""
    result = runs[-1]
    s = result.stats
    if result.plan is not None:
        outcome = "valid" if valid else "INVALID"
        length = f"{len(result.plan.action_sets)}/{result.plan.n_actions}"
    else:
        outcome, length = "no plan", "-"
    total = statistics.median(r.stats.get("time_s", 0.0) for r in runs)
    symbolic = (
        f"{statistics.median(r.stats['symbolic_s'] for r in runs):.2f}"
        if "symbolic_s" in s
        else "-"
    )
    if len({r.plan is not None for r in runs}) > 1:
        outcome += "*"  # the outcome changed between runs (a time limit was hit)
    rounds = str(s.get("rounds", "-"))
    oracle = f"{s['oracle_calls']}/{s['oracle_hits']}" if "oracle_calls" in s else "-"
    return (
        f"  {name:<10} {outcome:<8} {total:>8.2f} {symbolic:>8} {rounds:>6} "
        f"{oracle:>9} {s.get('shape_solves', 0):>7} {length:>7}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("problems", nargs="*", type=Path)
    parser.add_argument("--time-limit", type=float, default=60.0, help="per planner run [s]")
    parser.add_argument(
        "--repeats", type=int, default=1, help="runs per planner and scenario (median times)"
    )
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error(f"--repeats must be >= 1, got {args.repeats}")
    logging.basicConfig(level=logging.ERROR)
    warnings.simplefilter("ignore")
    paths = args.problems or sorted((ROOT / "problems").glob("*.yaml"))
    config = PlannerConfig(time_limit_s=args.time_limit)
    runs = "1 run" if args.repeats == 1 else f"median of {args.repeats} runs"
    print(f"times: {runs} per planner and scenario; the other columns: the last run")
    print(
        f"  {'planner':<10} {'outcome':<8} {'time s':>8} {'sym s':>8} {'rounds':>6} "
        f"{'oracle':>9} {'solves':>7} {'sets/act':>7}"
    )
    reasons = []
    for path in paths:
        problem = load_problem(path)
        print(
            f"{problem.name} ({path.name}): {len(problem.cables)} cables, "
            f"{sum(len(c.reference_points) for c in problem.cables)} refs, "
            f"{len(problem.interlinks)} interlinks, {len(problem.manipulators)} manipulators"
        )
        for name in ENGINES:
            if name not in PLANNERS:
                continue
            results = [plan(problem, name, config) for _ in range(args.repeats)]
            result = results[-1]
            valid = validate_plan(problem, result.plan).valid if result.plan else None
            print(row(name, results, valid), flush=True)
            if result.plan is None:
                reasons.append(f"{problem.name} / {name}: {result.reason}")
    if reasons:
        print("no plan:")
        for line in reasons:
            print(f"  {line}")


if __name__ == "__main__":
    main()

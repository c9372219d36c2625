"""Symbolic planners (Fast Downward, pyperplan) with geometric refinement, per scenario,
side by side with the paper's heuristic planner.

Columns: planner, outcome (valid plan / no plan), total time, grounding + planning time in
the symbolic engine, refinement rounds, oracle calls (certificates evaluated / memo hits),
shape solves, plan length (action sets / actions). Every plan is checked by the validator.

Run: ``.venv/bin/python bench/symbolic.py [PROBLEM.yaml ...] [--time-limit S]``
(default: every ``problems/*.yaml``).
"""

from __future__ import annotations

import argparse
import logging
import warnings
from pathlib import Path

from domain import load_problem, validate_plan
from tamp.planner import PLANNERS, PlannerConfig, PlanResult, plan

ROOT = Path(__file__).parents[1]
ENGINES = ("fd", "pyperplan", "heuristic")


def row(name: str, result: PlanResult, valid: bool | None) -> str:
    s = result.stats
    if result.plan is not None:
        outcome = "valid" if valid else "INVALID"
        length = f"{len(result.plan.action_sets)}/{result.plan.n_actions}"
    else:
        outcome, length = "no plan", "-"
    symbolic = f"{s['symbolic_s']:.2f}" if "symbolic_s" in s else "-"
    rounds = str(s.get("rounds", "-"))
    oracle = f"{s['oracle_calls']}/{s['oracle_hits']}" if "oracle_calls" in s else "-"
    return (
        f"  {name:<10} {outcome:<8} {s.get('time_s', 0.0):>8.2f} {symbolic:>8} {rounds:>6} "
        f"{oracle:>9} {s.get('shape_solves', 0):>7} {length:>7}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("problems", nargs="*", type=Path)
    parser.add_argument("--time-limit", type=float, default=60.0, help="per planner run [s]")
    args = parser.parse_args()
    logging.basicConfig(level=logging.ERROR)
    warnings.simplefilter("ignore")
    paths = args.problems or sorted((ROOT / "problems").glob("*.yaml"))
    config = PlannerConfig(time_limit_s=args.time_limit)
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
            result = plan(problem, name, config)
            valid = validate_plan(problem, result.plan).valid if result.plan else None
            print(row(name, result, valid))
            if result.plan is None:
                reasons.append(f"{problem.name} / {name}: {result.reason}")
    if reasons:
        print("no plan:")
        for line in reasons:
            print(f"  {line}")


if __name__ == "__main__":
    main()

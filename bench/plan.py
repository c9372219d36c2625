"""Heuristic-planner benchmark (issue 5): every shipped scenario, one row each.

Run: ``.venv/bin/python bench/plan.py [--planner NAME] [--time-limit S] [PROBLEM ...]``.
Prints success, planning time, action sets, primitive actions, shape solves, memo hits and
resolutions of each kind; every plan found is replayed by the validator (column 'valid').
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from domain import load_problem, validate_plan
from tamp import PlannerConfig, plan

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("problems", nargs="*", help="problem files (default: problems/*.yaml)")
    parser.add_argument("--planner", default="heuristic")
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    paths = [Path(p) for p in args.problems] or sorted((ROOT / "problems").glob("*.yaml"))
    config = PlannerConfig(time_limit_s=args.time_limit, seed=args.seed)
    header = (
        f"{'problem':<14} {'ok':<4} {'valid':<6} {'time s':>7} {'sets':>5} {'actions':>8} "
        f"{'solves':>7} {'memo':>6} {'single':>7} {'repos':>6}"
    )
    print(header)
    print("-" * len(header))
    for path in paths:
        problem = load_problem(path)
        result = plan(problem, args.planner, config)
        st = result.stats
        valid = "-"
        if result.plan is not None:
            valid = "yes" if validate_plan(problem, result.plan).valid else "NO"
        res = st.get("resolutions", {})
        print(
            f"{path.stem:<14} {'yes' if result.success else 'no':<4} {valid:<6} "
            f"{st.get('time_s', 0.0):>7.3f} {st.get('action_sets', 0):>5} "
            f"{st.get('actions', 0):>8} {st.get('shape_solves', 0):>7} "
            f"{st.get('cache_hits', 0):>6} {res.get('single_step', 0):>7} "
            f"{res.get('reposition', 0):>6}"
        )
        if not result.success:
            print(f"  reason: {result.reason[:200]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

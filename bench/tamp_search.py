"""TAMP-search benchmark (issue 10): heuristic vs tamp vs tamp --optimize on every scenario.

Run: ``.venv/bin/python bench/tamp_search.py [--repeats N] [--time-limit S] [--optimize-limit S]
[PROBLEM ...]``. For each problem (default ``problems/*.yaml``) and planner it prints the
status, the median wall time over ``--repeats`` runs, action sets and actions of the plan
(every plan is replayed by the validator, with ``--motion-samples 5`` too: column 'ok'),
and for tamp the oracle calls; then the ratio tamp / heuristic of the median times and the
difference in action sets (tamp --optimize − heuristic). ``tamp-opt`` runs the search with
``SearchOptions(optimize=True)`` until its first A* pass ends or ``--optimize-limit``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path
from typing import Any

from domain import load_problem, validate_plan
from domain.model import Problem
from tamp import PlannerConfig, PlanResult, plan
from tamp.search import SearchOptions, plan_tamp

ROOT = Path(__file__).resolve().parents[1]


def run(problem: Problem, planner: str, limit: float) -> tuple[float, PlanResult]:
    """One planning run: (wall time [s], result)."""
    config = PlannerConfig(time_limit_s=limit)
    t0 = time.perf_counter()
    if planner == "tamp-opt":
        result = plan_tamp(problem, config, SearchOptions(optimize=True))
    else:
        result = plan(problem, planner, config)
    return time.perf_counter() - t0, result


def row(problem: Problem, planner: str, repeats: int, limit: float) -> dict[str, Any]:
    """The benchmark row of ``planner`` on ``problem`` (medians over ``repeats`` runs)."""
    times, result = [], None
    for _ in range(max(repeats, 1)):
        dt, result = run(problem, planner, limit)
        times.append(dt)
    assert result is not None
    ok = "-"
    if result.plan is not None:
        valid = validate_plan(problem, result.plan).valid
        moving = validate_plan(problem, result.plan, motion_samples=5).valid
        ok = "yes" if valid and moving else ("ends" if valid else "NO")
    return {
        "status": result.status.value,
        "time": statistics.median(times),
        "sets": len(result.plan.action_sets) if result.plan else None,
        "actions": result.plan.n_actions if result.plan else None,
        "calls": result.stats.get("oracle_calls", ""),
        "ok": ok,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("problems", nargs="*", help="problem files (default: problems/*.yaml)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--optimize-limit", type=float, default=20.0)
    args = parser.parse_args(argv)
    paths = [Path(p) for p in args.problems] or sorted((ROOT / "problems").glob("*.yaml"))
    header = (
        f"{'problem':<16} {'planner':<10} {'status':<10} {'med s':>7} {'sets':>5} "
        f"{'actions':>8} {'calls':>6} {'ok':>4}"
    )
    print(header)
    print("-" * len(header))
    summary = []
    for path in paths:
        problem = load_problem(path)
        rows = {}
        for planner in ("heuristic", "tamp", "tamp-opt"):
            limit = args.optimize_limit if planner == "tamp-opt" else args.time_limit
            r = rows[planner] = row(problem, planner, args.repeats, limit)
            print(
                f"{path.stem:<16} {planner:<10} {r['status']:<10} {r['time']:>7.2f} "
                f"{r['sets'] if r['sets'] is not None else '-':>5} "
                f"{r['actions'] if r['actions'] is not None else '-':>8} "
                f"{r['calls']:>6} {r['ok']:>4}",
                flush=True,
            )
        h, t, o = rows["heuristic"], rows["tamp"], rows["tamp-opt"]
        ratio = t["time"] / h["time"] if h["time"] > 0 else float("nan")
        diff = (
            f"{o['sets'] - h['sets']:+d}"
            if o["sets"] is not None and h["sets"] is not None
            else "-"
        )
        summary.append((path.stem, ratio, diff))
    print()
    print(f"{'problem':<16} {'tamp/heuristic time':>20} {'opt sets - heuristic sets':>26}")
    for name, ratio, diff in summary:
        print(f"{name:<16} {ratio:>20.2f} {diff:>26}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

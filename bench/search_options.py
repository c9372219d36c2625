"""Compare values of one :class:`tamp.search.SearchOptions` field on many problems.

Run: ``.venv/bin/python bench/search_options.py FIELD VALUE[,VALUE…] [--time-limit S]
[PROBLEM …]`` (default: every problem of ``problems/`` and its suites but the paper copy).
Each problem is planned whole (``plan_tamp``, no decomposition) once per value; the table
gives status, action sets, expansions and wall time per value, and the totals. Example:
``bench/search_options.py guide 1,1.5,3`` is one of the runs the default ``guide`` was
chosen from; the parallel-cable bays of ``bench/limits.py`` (``bench/tamp_search.py
--scale``) were the other (docs/tamp-search.md).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

from domain import load_problem
from tamp import PlannerConfig
from tamp.search import SearchOptions, plan_tamp

ROOT = Path(__file__).resolve().parents[1]


def default_problems() -> list[Path]:
    found = sorted((ROOT / "problems").glob("*.yaml"))
    found += sorted((ROOT / "problems" / "suites").glob("*/*.yaml"))
    return [p for p in found if p.name != "index.yaml" and p.parent.name != "paper"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("field", choices=[f.name for f in dataclasses.fields(SearchOptions)])
    parser.add_argument("values", help="comma-separated values (numbers)")
    parser.add_argument("problems", nargs="*", type=Path)
    parser.add_argument("--time-limit", type=float, default=30.0)
    args = parser.parse_args(argv)
    values = [float(v) for v in args.values.split(",") if v]
    paths = args.problems or default_problems()
    head = f"{'problem':<18}" + "".join(
        f" | {args.field}={v:<6g} {'status':<8} {'sets':>4} {'exp':>5} {'s':>6}" for v in values
    )
    print(head)
    print("-" * len(head))
    totals = [0.0] * len(values)
    for path in paths:
        problem = load_problem(path)
        cells = []
        for i, v in enumerate(values):
            options = dataclasses.replace(SearchOptions(), **{args.field: v})
            t0 = time.perf_counter()
            result = plan_tamp(problem, PlannerConfig(time_limit_s=args.time_limit), options)
            dt = time.perf_counter() - t0
            totals[i] += dt
            sets = len(result.plan.action_sets) if result.plan is not None else "-"
            cells.append(
                f" | {'':<{len(args.field) + 7}} {result.status.name.lower():<8} {sets:>4} "
                f"{result.stats.get('expansions', 0):>5} {dt:6.2f}"
            )
        print(f"{path.stem:<18}" + "".join(cells), flush=True)
    print(
        "total s: "
        + ", ".join(f"{args.field}={v:g}: {t:.1f}" for v, t in zip(values, totals, strict=True))
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""TAMP-search benchmark (issue 10): heuristic vs tamp vs tamp --optimize on every scenario.

Run: ``.venv/bin/python bench/tamp_search.py [--repeats N] [--time-limit S] [--optimize-limit S]
[PROBLEM ...]``. For each problem (default ``problems/*.yaml``) and planner it prints the
status, the median wall time over ``--repeats`` runs, action sets and actions of the plan
(every plan is replayed by the validator, with ``--motion-samples 5`` too: column 'ok'),
and for tamp the oracle calls; then the ratio tamp / heuristic of the median times and the
difference in action sets (tamp --optimize − heuristic). ``tamp-opt`` runs the search with
``SearchOptions(optimize=True)`` until its first A* pass ends or ``--optimize-limit``.

``--scale`` runs heuristic and tamp on the parallel-cable bays of ``bench/limits.py``
(``twenty_cables(n)``: n cables, 2(n − 1) interlinks, 4 manipulators) for n in
``--sizes`` (6, 10, 20), then on ``problems/suites/scale/*.yaml`` when that suite exists,
and prints each planner's growth exponent: the least-squares slope of log t on log n.

``--suite DIR`` runs heuristic and tamp on every problem of a generated suite (e.g.
``problems/suites/families``) and summarises: problems each solves, where tamp alone
solves, where the heuristic alone solves, median times, action sets where both solve.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path
from typing import Any

from domain import load_problem, validate_plan
from domain.model import Problem
from domain.problem_io import problem_from_data
from domain.validate import MOTION_SAMPLES
from tamp import PlannerConfig, PlanResult, plan
from tamp.search import SearchOptions, plan_tamp

ROOT = Path(__file__).resolve().parents[1]
HEADER = (
    f"{'problem':<16} {'planner':<10} {'status':<10} {'med s':>7} {'sets':>5} "
    f"{'actions':>8} {'calls':>6} {'ok':>4}"
)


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
        report = validate_plan(problem, result.plan, motion_samples=MOTION_SAMPLES)
        valid, moving = report.valid_at_set_ends, report.valid
        ok = "yes" if valid and moving else ("ends" if valid else "NO")
    return {
        "status": result.status.value,
        "time": statistics.median(times),
        "sets": len(result.plan.action_sets) if result.plan else None,
        "actions": result.plan.n_actions if result.plan else None,
        "calls": result.stats.get("oracle_calls", ""),
        "ok": ok,
        "solved": ok in ("yes", "ends"),
    }


def show(name: str, planner: str, r: dict[str, Any]) -> None:
    print(
        f"{name:<16} {planner:<10} {r['status']:<10} {r['time']:>7.2f} "
        f"{r['sets'] if r['sets'] is not None else '-':>5} "
        f"{r['actions'] if r['actions'] is not None else '-':>8} "
        f"{r['calls']:>6} {r['ok']:>4}",
        flush=True,
    )


def compare(paths: list[Path], repeats: int, limit: float, optimize_limit: float) -> None:
    """The default table: heuristic, tamp and tamp-opt on each of ``paths``."""
    print(HEADER)
    print("-" * len(HEADER))
    summary = []
    for path in paths:
        problem = load_problem(path)
        rows = {}
        for planner in ("heuristic", "tamp", "tamp-opt"):
            lim = optimize_limit if planner == "tamp-opt" else limit
            rows[planner] = row(problem, planner, repeats, lim)
            show(path.stem, planner, rows[planner])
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


def growth_exponent(sizes: list[int], times: list[float]) -> float:
    """The least-squares slope of log t on log n: t ∝ n^slope. NaN with < 2 sizes."""
    if len(sizes) < 2:
        return float("nan")
    xs = [math.log(n) for n in sizes]
    ys = [math.log(max(t, 1e-6)) for t in times]
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True)) / sxx


def scale(sizes: list[int], repeats: int, limit: float) -> None:
    """Heuristic vs tamp on growing bays, with each planner's growth exponent."""
    from limits import twenty_cables  # bench/limits.py, beside this script

    print(HEADER)
    print("-" * len(HEADER))
    series: dict[str, list[tuple[int, float]]] = {"heuristic": [], "tamp": []}
    for n in sizes:
        problem = problem_from_data(twenty_cables(n), f"twenty_cables({n})")
        for planner in series:
            r = row(problem, planner, repeats, limit)
            show(f"{n}-cables", planner, r)
            if r["solved"]:
                series[planner].append((n, r["time"]))
    suite = sorted((ROOT / "problems" / "suites" / "scale").glob("scale-*.yaml"))
    for path in suite:
        problem = load_problem(path)
        for planner in series:
            show(path.stem, planner, row(problem, planner, repeats, limit))
    print()
    for planner, points in series.items():
        ns, ts = [n for n, _ in points], [t for _, t in points]
        print(
            f"{planner:<10} growth exponent (log t on log n, solved sizes {ns}): "
            f"{growth_exponent(ns, ts):.2f}"
        )


def suite(directory: Path, repeats: int, limit: float) -> None:
    """Heuristic vs tamp on every problem of ``directory``, then the summary."""
    paths = sorted(p for p in directory.glob("*.yaml") if p.name != "index.yaml")
    print(HEADER)
    print("-" * len(HEADER))
    rows: dict[str, dict[str, dict[str, Any]]] = {}
    for path in paths:
        problem = load_problem(path)
        rows[path.stem] = {}
        for planner in ("heuristic", "tamp"):
            rows[path.stem][planner] = r = row(problem, planner, repeats, limit)
            show(path.stem, planner, r)
    print()
    for planner in ("heuristic", "tamp"):
        solved = [n for n, rs in rows.items() if rs[planner]["solved"]]
        moving = [n for n in solved if rs_ok(rows[n][planner])]
        times = [rs[planner]["time"] for rs in rows.values()]
        print(
            f"{planner:<10} solves {len(solved)}/{len(rows)} ({len(moving)} valid along the "
            f"motion too); median time {statistics.median(times) if times else float('nan'):.2f} s"
        )
    both = [n for n, rs in rows.items() if rs["tamp"]["solved"] and rs["heuristic"]["solved"]]
    only_t = [n for n, rs in rows.items() if rs["tamp"]["solved"] and not rs["heuristic"]["solved"]]
    only_h = [n for n, rs in rows.items() if rs["heuristic"]["solved"] and not rs["tamp"]["solved"]]
    print(f"tamp only: {', '.join(only_t) or '-'}")
    print(f"heuristic only: {', '.join(only_h) or '-'}")
    if both:
        ratio = statistics.median(
            rows[n]["tamp"]["time"] / rows[n]["heuristic"]["time"] for n in both
        )
        fewer = sum(rows[n]["tamp"]["sets"] < rows[n]["heuristic"]["sets"] for n in both)
        more = [n for n in both if rows[n]["tamp"]["sets"] > rows[n]["heuristic"]["sets"]]
        print(
            f"both ({len(both)}): median tamp/heuristic time {ratio:.2f}; tamp fewer sets on "
            f"{fewer}, more on {', '.join(more) or 'none'}"
        )


def rs_ok(r: dict[str, Any]) -> bool:
    """The plan of row ``r`` is valid at the set ends and with ``--motion-samples 5``."""
    return bool(r["ok"] == "yes")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("problems", nargs="*", help="problem files (default: problems/*.yaml)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--optimize-limit", type=float, default=20.0)
    parser.add_argument("--scale", action="store_true", help="growing bays and growth exponent")
    parser.add_argument("--sizes", default="6,10,20", help="cable counts for --scale")
    parser.add_argument("--suite", type=Path, help="a directory of generated problems")
    args = parser.parse_args(argv)
    if args.scale:
        scale([int(n) for n in args.sizes.split(",") if n], args.repeats, args.time_limit)
    elif args.suite is not None:
        suite(args.suite, args.repeats, args.time_limit)
    else:
        paths = [Path(p) for p in args.problems] or sorted((ROOT / "problems").glob("*.yaml"))
        compare(paths, args.repeats, args.time_limit, args.optimize_limit)
    return 0


if __name__ == "__main__":
    sys.exit(main())

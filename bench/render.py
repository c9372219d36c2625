"""Rendering at scale: the pictures of a replayed plan, by format (docs/render.md).

Replays the plan once, then draws each format from the replayed states ``--repeats`` times
and prints a table of medians: seconds and bytes of the ``.png`` (the final state), the
``.gif`` (a frame per state) and the ``.html`` (the interactive view). The replay is
timed apart: ``dlotamp render`` does it once for all formats.

Run: ``.venv/bin/python bench/render.py [PROBLEM PLAN] [--repeats N]``; by default
``problems/suites/scale/scale-3-k40.yaml`` with the heuristic planner's plan, made first
(``dlotamp plan problems/suites/scale/scale-3-k40.yaml --planner heuristic -o
/tmp/k40.plan.json``, 52 sets) when ``/tmp/k40.plan.json`` does not exist.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from pathlib import Path

from domain import load_plan, load_problem, validate_plan
from domain.render import png_bytes
from domain.render.gif import gif_bytes, plan_titles
from domain.render.html import html_text

ROOT = Path(__file__).parents[1]
K40 = ROOT / "problems" / "suites" / "scale" / "scale-3-k40.yaml"
K40_PLAN = Path("/tmp/k40.plan.json")


def median_run(make: Callable[[], bytes], repeats: int) -> tuple[float, int]:
    """Median seconds of ``make`` over ``repeats`` runs, and the size of what it made."""
    times, size = [], 0
    for _ in range(repeats):
        t0 = time.perf_counter()
        size = len(make())
        times.append(time.perf_counter() - t0)
    return statistics.median(times), size


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("problem", nargs="?", type=Path, default=K40)
    parser.add_argument("plan", nargs="?", type=Path, default=K40_PLAN)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    problem = load_problem(args.problem)
    if not args.plan.exists() and args.problem == K40:
        from tamp import plan as make_plan
        from tamp.cli.output import write_plan

        result = make_plan(problem, "heuristic")
        assert result.plan is not None, result.status
        write_plan(result.plan, args.plan)
    plan = load_plan(args.plan)
    t0 = time.perf_counter()
    report = validate_plan(problem, plan)
    replay = time.perf_counter() - t0
    states = list(report.states)
    titles = plan_titles(problem, plan, report.violations)
    rows = [
        ("png", lambda: png_bytes(problem, states[-1], titles[-1])),
        ("gif", lambda: gif_bytes(problem, states, titles)),
        ("html", lambda: html_text(problem, states, titles).encode()),
    ]
    print(
        f"{problem.name}: {len(problem.cables)} cables, {len(plan.action_sets)} action sets, "
        f"{len(states)} states; replay {replay:.2f} s; medians of {args.repeats}"
    )
    print(f"{'format':8}{'time s':>10}{'MB':>10}")
    for name, make in rows:
        seconds, size = median_run(make, args.repeats)
        print(f"{name:8}{seconds:>10.2f}{size / 1e6:>10.2f}")


if __name__ == "__main__":
    main()

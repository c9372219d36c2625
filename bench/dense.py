"""Dense interlink networks (issue 19): heuristic vs tamp vs the search alone.

Run: ``.venv/bin/python bench/dense.py [--seeds 0 1 2] [--repeats N] [--time-limit S]
[--links 1 2 3 4] [--skip-shapes] [--skip-growth]``.

The shapes are made in memory with ``tamp.generate`` (the same problems as
``dlotamp generate FAMILY --seed S`` with the options of :data:`SHAPES`, e.g.
``dlotamp generate chain --seed 0 --cables 5 --bays 1 --links-per-pair 2 --manipulators 4
-o DIR``). For every shape, seed and planner it runs ``--repeats`` times and prints one row
per shape and planner: problems solved, the answer kinds (``tamp.planner.Answer``), and
medians over seeds (of each seed's median over the repeats) of action sets, lower bound
and gap (over the solved seeds), wall time and CPU time of the process (over all seeds),
the wall time to the first plan (``first s``: ``stats["first_plan_ms"]``, for tamp the
heuristic's plan once it is replayed with motion samples) and its ratio to the heuristic's
wall time on the seeds where the heuristic's plan is valid with motion samples
(``first/h``, the issue's target is <= 3).
Planners: ``heuristic`` (the paper's), ``tamp`` (the search with the heuristic's plan as
incumbent, the default) and ``alone`` (the search alone:
``SearchOptions(portfolio=False)``). Every plan is replayed by the validator with 5 motion
samples (column ``ok``: plans valid / plans).

Then the growth table: the median times of the three planners (over all seeds, timeouts
at the limit included), the seeds solved and the plans valid, against the interlinks per
neighbouring pair (``--links``) on 5-cable chains in one bay with 4 manipulators, and the
least-squares slope of log(median time of ``alone``) on log(links per pair).

Wall times on a shared machine include other processes' load; CPU times do not.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections import Counter
from dataclasses import dataclass
from typing import Any

from domain.model import Problem
from domain.problem_io import problem_from_data
from domain.validate import MOTION_SAMPLES, validate_plan
from tamp import PlannerConfig, PlanResult, plan
from tamp.generate import Options, generate_problem
from tamp.search import SearchOptions, plan_tamp

SHAPES: dict[str, tuple[str, Options]] = {
    "chain 5x2 4 arms": ("chain", Options(cables=5, bays=1, links_per_pair=2, manipulators=4)),
    "chain 5x2 2 bays 4 arms": (
        "chain",
        Options(cables=5, bays=2, links_per_pair=2, manipulators=4),
    ),
    "grid 10x3 ~40 4 arms": ("scale", Options(cables=10, bays=3, interlinks=40, manipulators=4)),
    "chain 4x2 bays x4 3 arms": (
        "chain",
        Options(cables=4, bays=2, links_per_pair=4, manipulators=3),
    ),
}
"""Shape label → (family, generator options) of the issue's dense networks."""

PLANNERS = ("heuristic", "tamp", "alone")


@dataclass(frozen=True, slots=True)
class Run:
    """One planning run: its result, wall and CPU time [s], and whether its plan replays."""

    result: PlanResult
    wall: float
    cpu: float
    valid: bool


def make(family: str, options: Options, seed: int) -> Problem:
    return problem_from_data(generate_problem(family, seed, options).data)


def run(problem: Problem, planner: str, limit: float) -> Run:
    config = PlannerConfig(time_limit_s=limit)
    t0, c0 = time.perf_counter(), time.process_time()
    if planner == "heuristic":
        result = plan(problem, "heuristic", config)
    else:
        result = plan_tamp(problem, config, SearchOptions(portfolio=planner == "tamp"))
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    valid = (
        result.plan is not None
        and validate_plan(problem, result.plan, motion_samples=MOTION_SAMPLES).valid
    )
    return Run(result, wall, cpu, valid)


def median(values: list[float]) -> float:
    return statistics.median(values) if values else math.nan


def seed_row(problem: Problem, planner: str, repeats: int, limit: float) -> dict[str, Any]:
    """One problem and planner: medians over ``repeats`` runs (the last run's result)."""
    runs = [run(problem, planner, limit) for _ in range(max(repeats, 1))]
    last = runs[-1].result
    solved = last.plan is not None
    return {
        "answer": last.answer.value,
        "solved": solved,
        "valid": runs[-1].valid,
        "sets": len(last.plan.action_sets) if last.plan is not None else None,
        "lower_bound": last.stats.get("lower_bound"),
        "gap": last.stats.get("gap"),
        "wall": median([r.wall for r in runs]),
        "cpu": median([r.cpu for r in runs]),
        "first": median(
            [
                r.result.stats["first_plan_ms"] / 1000
                for r in runs
                if "first_plan_ms" in r.result.stats
            ]
        ),
    }


def summary(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Medians over seeds of one shape and planner."""

    def med(key: str) -> float:  # over the solved rows: sets, bound and gap of one plan
        return median([float(r[key]) for r in rows if r["solved"] and r[key] is not None])

    answers = Counter(r["answer"] for r in rows)
    return {
        "solved": sum(r["solved"] for r in rows),
        "n": len(rows),
        "ok": f"{sum(r['valid'] for r in rows)}/{sum(r['solved'] for r in rows)}",
        "answers": ", ".join(f"{k} {v}" for k, v in sorted(answers.items())),
        "sets": med("sets"),
        "lower_bound": med("lower_bound"),
        "gap": med("gap"),
        "wall": median([r["wall"] for r in rows]),
        "cpu": median([r["cpu"] for r in rows]),
        "first": median([r["first"] for r in rows if not math.isnan(r["first"])]),
    }


def num(x: float, digits: int = 1) -> str:
    return "-" if math.isnan(x) else f"{x:.{digits}f}"


def shapes_table(seeds: list[int], repeats: int, limit: float) -> None:
    print(f"dense shapes, seeds {seeds}, {repeats} repeat(s), time limit {limit:g} s")
    print(
        f"{'shape':<25} {'planner':<9} {'solved':>6} {'ok':>5} {'sets':>5} {'lb':>5} "
        f"{'gap':>4} {'wall s':>7} {'cpu s':>6} {'first s':>7} {'first/h':>7}  answers"
    )
    for label, (family, options) in SHAPES.items():
        problems = [make(family, options, seed) for seed in seeds]
        heuristic: list[dict[str, Any]] = []
        for planner in PLANNERS:
            rows = [seed_row(p, planner, repeats, limit) for p in problems]
            heuristic = rows if planner == "heuristic" else heuristic
            s = summary(rows)
            ratio = first_ratio(rows, heuristic) if planner != "heuristic" else math.nan
            print(
                f"{label:<25} {planner:<9} {s['solved']:>3}/{s['n']:<2} {s['ok']:>5} "
                f"{num(s['sets']):>5} {num(s['lower_bound']):>5} {num(s['gap']):>4} "
                f"{num(s['wall'], 2):>7} {num(s['cpu'], 2):>6} {num(s['first'], 2):>7} "
                f"{num(ratio, 2):>7}  {s['answers']}",
                flush=True,
            )


def first_ratio(rows: list[dict[str, Any]], heuristic: list[dict[str, Any]]) -> float:
    """The median over seeds, where the heuristic's plan is valid with motion samples, of
    a planner's time to its first plan over the heuristic's wall time (issue 19: <= 3)."""
    ratios = [
        r["first"] / h["wall"]
        for r, h in zip(rows, heuristic, strict=True)
        if h["valid"] and not math.isnan(r["first"])
    ]
    return median(ratios)


def growth_table(links: list[int], seeds: list[int], repeats: int, limit: float) -> None:
    print(f"\ngrowth: 5-cable chains, 1 bay, 4 manipulators, seeds {seeds}")
    print(
        f"{'links/pair':>10} {'interlinks':>10} "
        + " ".join(f"{p + ' s':>12} {p + ' cpu':>10} {'solved':>6} {'ok':>4}" for p in PLANNERS)
    )
    alone: list[tuple[int, float]] = []
    for n in links:
        options = Options(cables=5, bays=1, links_per_pair=n, manipulators=4)
        problems = [make("chain", options, seed) for seed in seeds]
        cells = []
        for planner in PLANNERS:
            s = summary([seed_row(p, planner, repeats, limit) for p in problems])
            solved = f"{s['solved']}/{s['n']}"
            cells.append(f"{num(s['wall'], 2):>12} {num(s['cpu'], 2):>10} {solved:>6} {s['ok']:>4}")
            if planner == "alone" and not math.isnan(s["wall"]):
                alone.append((n, s["wall"]))
        count = median([float(len(p.interlinks)) for p in problems])
        print(f"{n:>10} {count:>10.0f} " + " ".join(cells), flush=True)
    if len(alone) >= 2:
        xs = [math.log(n) for n, _ in alone]
        ys = [math.log(t) for _, t in alone]
        mx, my = statistics.fmean(xs), statistics.fmean(ys)
        slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True)) / sum(
            (x - mx) ** 2 for x in xs
        )
        print(f"alone: time ~ (links per pair)^{slope:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--links", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--skip-shapes", action="store_true")
    parser.add_argument("--skip-growth", action="store_true")
    args = parser.parse_args()
    if not args.skip_shapes:
        shapes_table(args.seeds, args.repeats, args.time_limit)
    if not args.skip_growth:
        growth_table(args.links, args.seeds, args.repeats, args.time_limit)


if __name__ == "__main__":
    main()

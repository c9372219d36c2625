"""Planner benchmark: every shipped scenario, one row each; or the growth with size.

Run: ``.venv/bin/python bench/plan.py [--planner NAME] [--repeats N] [--plot PNG] [PROBLEM ...]``.
Prints success, the median and min planning time over ``--repeats`` runs (each in a fresh
planner state; the first run of the process also pays for building the solver functions),
action sets, primitive actions, shape solves, memo hits, the similarity cache's hit rate
('sim %') and resolutions of each kind; every plan found is replayed by the validator
(column 'valid'). ``--plot`` draws the medians.

``--growth [--planners heuristic,tamp]`` runs the ``scale`` suite (problems/suites/scale:
10, 20 and 40 cables, 5–8 manipulators, 59–86 interlinks) or the given files with each
planner, prints per problem its size, interlink components, status, median time, sets and
both validator verdicts (set ends; with motion samples), then each planner's growth
exponent: the least-squares slope of log(median time) on log(cables) over its valid plans.
``--no-decompose`` plans every problem whole.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

from tamp import PlannerConfig
from tamp.suite import RowStatus, load_suites, make_tasks, run_task

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("problems", nargs="*", help="problem files (default: problems/*.yaml)")
    parser.add_argument("--planner", default="heuristic")
    parser.add_argument("--time-limit", type=float, default=60.0)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--plot", type=Path, help="write a bar chart of the medians here")
    parser.add_argument("--growth", action="store_true", help="time against cable count")
    parser.add_argument("--planners", default="heuristic,tamp", help="with --growth")
    parser.add_argument("--no-decompose", dest="decompose", action="store_false")
    args = parser.parse_args(argv)
    if args.growth:
        files = [Path(p) for p in args.problems] or sorted(
            p for p in (ROOT / "problems/suites/scale").glob("*.yaml") if p.name != "index.yaml"
        )
        growth(files, args.planners.split(","), args.repeats, args.time_limit, args.decompose)
        return 0
    paths = [Path(p) for p in args.problems] or sorted((ROOT / "problems").glob("*.yaml"))
    config = PlannerConfig(time_limit_s=args.time_limit, seed=args.seed)
    header = (
        f"{'problem':<14} {'ok':<4} {'valid':<6} {'med s':>7} {'min s':>7} {'sets':>5} "
        f"{'actions':>8} {'solves':>7} {'memo':>6} {'sim %':>6} {'single':>7} {'repos':>6}"
    )
    print(header)
    print("-" * len(header))
    medians: dict[str, float] = {}
    tasks = make_tasks(paths, load_suites(paths), [args.planner], config)
    for path, task in zip(paths, tasks, strict=True):
        # each repeat is one run of the suite runner in this process (serial executor)
        rows = [run_task(task) for _ in range(max(args.repeats, 1))]
        times = [r.time_s for r in rows]
        medians[path.stem] = statistics.median(times)
        row = rows[-1]
        c = row.counters
        valid = "-" if not row.success else "yes" if row.valid else "NO"
        print(
            f"{path.stem:<14} {'yes' if row.success else 'no':<4} {valid:<6} "
            f"{medians[path.stem]:>7.3f} {min(times):>7.3f} {row.action_sets:>5} "
            f"{row.actions:>8} {row.shape_solves:>7} {c.get('shape_memo_hits', 0):>6} "
            f"{similarity_rate(c):>6} "
            f"{c.get('resolutions.single_step', 0):>7} {c.get('resolutions.reposition', 0):>6}"
        )
        if row.status is not RowStatus.SOLVED:
            print(f"  reason: {row.reason[:200]}")
    if args.plot is not None:
        plot_medians(medians, args.planner, args.plot)
        print(f"wrote {args.plot}")
    return 0


def similarity_rate(counters: dict[str, int]) -> str:
    """The similarity cache's hit rate [%] of a row's counters (paper §IV: solves answered
    by scaling a solved canonical shape), '-' when it was never asked."""
    hits, misses = counters.get("similarity_hits", 0), counters.get("similarity_misses", 0)
    return "-" if hits + misses == 0 else f"{100 * hits / (hits + misses):.0f}"


def growth(
    files: list[Path], planners: list[str], repeats: int, limit: float, decompose: bool
) -> None:
    """The growth table: each file × planner, medians over ``repeats`` runs, then the fitted
    exponent of each planner."""
    from domain.graph import components
    from tamp.suite.figures import fit_exponent

    config = PlannerConfig(time_limit_s=limit, decompose=decompose)
    header = (
        f"{'problem':<14} {'cables':>6} {'arms':>5} {'links':>6} {'comps':>6} {'planner':<10} "
        f"{'status':<10} {'med s':>7} {'sets':>5} {'valid':>6} {'motion':>7}"
    )
    print(header)
    print("-" * len(header))
    solved: dict[str, list[tuple[int, float]]] = {p: [] for p in planners}
    problems = load_suites(files)
    for planner in planners:
        for path, task in zip(files, make_tasks(files, problems, [planner], config), strict=True):
            rows = [run_task(task) for _ in range(max(repeats, 1))]
            med = statistics.median(r.time_s for r in rows)
            row = rows[-1]
            n_comp = len(components(task.problem))
            valid = "-" if not row.success else "yes" if row.valid else "NO"
            motion = "-" if not row.valid else "yes" if row.motion_valid else "NO"
            print(
                f"{path.stem:<14} {row.cables:>6} {row.manipulators:>5} {row.interlinks:>6} "
                f"{n_comp:>6} {planner:<10} {row.status.value:<10} {med:>7.2f} "
                f"{row.action_sets:>5} {valid:>6} {motion:>7}",
                flush=True,
            )
            if row.status is RowStatus.SOLVED and row.valid:
                solved[planner].append((row.cables, med))
    print()
    for planner, points in solved.items():
        fit = fit_exponent([n for n, _ in points], [t for _, t in points])
        text = "-" if fit is None else f"n^{fit.exponent:.2f} ({fit.points} valid plans)"
        print(f"{planner:<10} growth exponent of time against cables: {text}")


def plot_medians(medians: dict[str, float], planner: str, path: Path) -> None:
    """A horizontal bar chart of median planning times [s] per scenario."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 0.45 * len(medians) + 1.2))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    names = list(medians)
    ax.barh(names, [medians[n] for n in names], color="#1f77b4")
    ax.invert_yaxis()
    ax.set_xlabel("median planning time [s]")
    ax.set_title(f"{planner} planner on the shipped scenarios")
    ax.axvline(2.0, color="#d62728", linestyle="--", linewidth=1)
    ax.text(
        2.0,
        len(names) - 0.6,
        "2 s target (paper_3x2) ",
        color="#d62728",
        fontsize=8,
        ha="right",
        va="bottom",
    )
    fig.tight_layout()
    fig.savefig(path, dpi=100)


if __name__ == "__main__":
    sys.exit(main())

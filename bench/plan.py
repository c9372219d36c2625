"""Heuristic-planner benchmark (issue 5): every shipped scenario, one row each.

Run: ``.venv/bin/python bench/plan.py [--planner NAME] [--repeats N] [--plot PNG] [PROBLEM ...]``.
Prints success, the median and min planning time over ``--repeats`` runs (each in a fresh
planner state; the first run of the process also pays for building the solver functions),
action sets, primitive actions, shape solves, memo hits and resolutions of each kind; every
plan found is replayed by the validator (column 'valid'). ``--plot`` draws the medians.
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
    args = parser.parse_args(argv)
    paths = [Path(p) for p in args.problems] or sorted((ROOT / "problems").glob("*.yaml"))
    config = PlannerConfig(time_limit_s=args.time_limit, seed=args.seed)
    header = (
        f"{'problem':<14} {'ok':<4} {'valid':<6} {'med s':>7} {'min s':>7} {'sets':>5} "
        f"{'actions':>8} {'solves':>7} {'memo':>6} {'single':>7} {'repos':>6}"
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
            f"{row.actions:>8} {row.shape_solves:>7} {c.get('cache_hits', 0):>6} "
            f"{c.get('resolutions.single_step', 0):>7} {c.get('resolutions.reposition', 0):>6}"
        )
        if row.status is not RowStatus.SOLVED:
            print(f"  reason: {row.reason[:200]}")
    if args.plot is not None:
        plot_medians(medians, args.planner, args.plot)
        print(f"wrote {args.plot}")
    return 0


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

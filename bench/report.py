"""Time of ``dlotamp report`` against the number of rows (issue 20: it was quadratic).

Run: ``.venv/bin/python bench/report.py [--sizes 5000,20000,40000] [--runs 3]``. For each
size, writes a synthetic results file of that many rows (two planners, half as many
problems, sizes 1-40 cables, five families, mixed statuses; a fixed seed) and times the
whole command ``python -m tamp report FILE -o DIR`` in a fresh process, ``runs`` times.
Prints a table of the median wall time, the median CPU time of the process (user + system:
on a shared machine the wall time also counts waiting for a core) and the CPU time per
1,000 rows above that of a 10-row report (imports and drawing the empty axes): linear code
keeps that column flat.
"""

from __future__ import annotations

import argparse
import random
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tamp.suite import ResultsWriter, Row, RowStatus

ROOT = Path(__file__).resolve().parent.parent
STATUSES = (RowStatus.SOLVED,) * 6 + (RowStatus.NO_PLAN, RowStatus.TIMEOUT, RowStatus.ERROR)


def write_rows(path: Path, n: int, seed: int = 0) -> None:
    """A results file of ``n`` rows: ``n // 2`` problems × (heuristic, tamp)."""
    rng = random.Random(seed)
    with ResultsWriter(path, {"suites": ["synthetic"], "time_limit_s": 60.0}) as out:
        for i in range(n):
            problem, planner = i // 2, ("heuristic", "tamp")[i % 2]
            cables = 1 + problem % 40
            status = rng.choice(STATUSES)
            solved = status is RowStatus.SOLVED
            out.write(
                Row(
                    file=f"suite/p{problem}.yaml",
                    problem=f"p{problem}",
                    planner=planner,
                    seed=0,
                    status=status,
                    success=solved,
                    valid=solved,
                    motion_valid=solved,
                    time_s=round(0.01 * cables**1.5 * rng.uniform(0.5, 2.0), 3),
                    action_sets=2 * cables if solved else 0,
                    actions=3 * cables if solved else 0,
                    shape_solves=rng.randrange(10, 1000),
                    oracle_calls=rng.randrange(0, 100),
                    cables=cables,
                    interlinks=2 * cables,
                    family=f"family-{problem % 5}",
                    expected="feasible",
                )
            )


def time_report(path: Path, out: Path) -> tuple[float, float]:
    """(wall, CPU) time [s] of one ``python -m tamp report`` in a fresh process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    cmd = [sys.executable, "-m", "tamp", "report", str(path), "-o", str(out), "-q"]
    subprocess.run(cmd, check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
    return wall, cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="5000,20000,40000")
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    print(f"{'rows':>8}{'wall s':>8}{'CPU s':>8}{'CPU s per 1k rows':>19}{'runs':>6}")
    with tempfile.TemporaryDirectory() as tmp:
        base = 0.0
        for n in (10, *(int(s) for s in args.sizes.split(","))):
            path = Path(tmp) / f"r{n}.jsonl"
            write_rows(path, n)
            runs = [time_report(path, Path(tmp) / f"out{n}") for _ in range(args.runs)]
            wall = statistics.median(w for w, _ in runs)
            cpu = statistics.median(c for _, c in runs)
            base = cpu if n == 10 else base
            per = "-" if n == 10 else f"{1000 * (cpu - base) / n:.3f}"
            print(f"{n:>8}{wall:>8.2f}{cpu:>8.2f}{per:>19}{len(runs):>6}", flush=True)


if __name__ == "__main__":
    main()

"""Warm-up tax (issue 12): the first plan of a fresh process against the same plan warm.

Run: ``.venv/bin/python bench/warmup.py [PROBLEM] [--runs N] [--repeats K]``. Starts ``N``
fresh processes; each times its first ``tamp.plan(problem, 'heuristic')`` and then ``K``
more in the same process (warm: the CasADi functions are built or loaded, every plan gets
its own shape caches, so nothing of the first plan's geometry is reused). Also times the
whole command ``python -m tamp plan PROBLEM`` in a fresh process, and, in ``N`` more fresh
processes, the lazy import of the planner's module alone and the first plan after it (the
part of the warm-up tax that is imports, not geometry). Prints a table of medians; times
are the thread's CPU time inside a process (the machine may be shared) and wall time for
the command.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

_CHILD = """
import json, sys, time
from domain import load_problem
import tamp
from tamp.planner import get_planner
problem = load_problem(sys.argv[1])
times = []
if sys.argv[3] == "preimport":
    t0, w0 = time.thread_time(), time.perf_counter()
    get_planner("heuristic")
    times.append((time.thread_time() - t0, time.perf_counter() - w0, True))
for _ in range(int(sys.argv[2]) + 1):
    t0, w0 = time.thread_time(), time.perf_counter()
    result = tamp.plan(problem, "heuristic")
    times.append((time.thread_time() - t0, time.perf_counter() - w0, result.success))
print(json.dumps(times))
"""


def _child(
    problem: str, repeats: int, env: dict[str, str], preimport: bool = False
) -> list[tuple[float, float, bool]]:
    """``[(CPU s, wall s, solved)]`` of the plans of one fresh process (first the lazy
    import of the planner's module alone when ``preimport``)."""
    mode = "preimport" if preimport else "plain"
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, problem, str(repeats), mode],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
        env=env,
    )
    return [tuple(row) for row in json.loads(out.stdout.strip().splitlines()[-1])]  # type: ignore[misc]


def _command(problem: str, env: dict[str, str]) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "tamp", "plan", problem, "-o", str(Path(tmp) / "plan.json")],
            capture_output=True,
            check=True,
            cwd=ROOT,
            env=env,
        )
        return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("problem", nargs="?", default="problems/paper_3x2.yaml")
    parser.add_argument("--runs", type=int, default=5, help="fresh processes")
    parser.add_argument("--repeats", type=int, default=4, help="warm plans per process")
    args = parser.parse_args()
    env = dict(os.environ)
    firsts, warms, firsts_wall, warms_wall, ok = [], [], [], [], True
    for _ in range(args.runs):
        rows = _child(args.problem, args.repeats, env)
        firsts.append(rows[0][0])
        firsts_wall.append(rows[0][1])
        warms += [r[0] for r in rows[1:]]
        warms_wall += [r[1] for r in rows[1:]]
        ok = ok and all(r[2] for r in rows)
    imports, firsts_after = [], []
    for _ in range(args.runs):
        rows = _child(args.problem, 0, env, preimport=True)
        imports.append(rows[0][0])
        firsts_after.append(rows[1][0])
        ok = ok and rows[1][2]
    commands = [_command(args.problem, env) for _ in range(args.runs)]
    first, warm = statistics.median(firsts), statistics.median(warms)
    print(f"warm-up benchmark: {args.problem}, {args.runs} fresh processes x "
          f"({args.repeats} warm plans); all plans solved: {ok}")  # fmt: skip
    print(f"{'measure':<46}{'median s':>10}")
    print(f"{'first plan in a fresh process (CPU)':<46}{first:>10.3f}")
    print(f"{'same plan repeated in-process, warm (CPU)':<46}{warm:>10.3f}")
    print(f"{'first plan in a fresh process (wall)':<46}{statistics.median(firsts_wall):>10.3f}")
    print(
        f"{'same plan repeated in-process, warm (wall)':<46}{statistics.median(warms_wall):>10.3f}"
    )
    print(f"{'python -m tamp plan, whole command (wall)':<46}{statistics.median(commands):>10.3f}")
    print(f"first / warm (CPU): {first / warm:.2f}x (target <= 1.2x)")
    after = statistics.median(firsts_after)
    print(f"of the first plan: importing the planner's module (lazy, tamp.planner) "
          f"{statistics.median(imports):.3f} s CPU; a first plan after that import alone "
          f"is {after / warm:.2f}x warm ({after:.3f} s)")  # fmt: skip


if __name__ == "__main__":
    main()

"""Time-limit benchmark (issue 9): how far past ``--time-limit`` each planner's run ends.

Run: ``.venv/bin/python bench/limits.py [--repeats N] [--planners A,B] [--cases NAME,...]``.
Every run is a subprocess ``python -m tamp plan PROBLEM --planner P --time-limit S``, so the
interpreter's start-up and imports are included; the start-up alone is measured as the time
of ``python -m tamp --help``. The cases are ``problems/paper_3x2.yaml`` with a 2 s limit and
a generated 20-cable scenario (20 parallel cables as in ``problems/six_cables.yaml``, every
neighbour pair interlinked in both bays: 38 interlinks, 4 manipulators; a shipped
``problems/*20*cable*.yaml`` or ``problems/twenty*cable*.yaml`` is used instead if there is
one) with a 5 s limit.
The table gives, per case and planner, the median wall time, the median overshoot
``wall − limit`` and the largest one, the median overshoot less the case's ``load`` (the
median time of ``python -m tamp check PROBLEM``: start-up, loading and the initial-state
check that a planning run pays before its clock starts), and the exit codes seen. A run
still going at ``limit + --cap`` seconds is killed (its process group) and counted at the
cap, marked '>'.
``--root DIR`` runs another checkout of the packages (e.g. a copy taken before a change).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[1]


def twenty_cables(n: int = 20, manipulators: int = 4) -> dict[str, Any]:
    """The problem data of ``n`` parallel cables 0.3 m apart, each held by supports at
    s = 0, 2, 4 m and with references (and grips) at s = 1, 3 m, every neighbour pair
    interlinked at s = 1 and s = 3 (0.4 m links), ``manipulators`` of unlimited reach."""
    cables, clamps, links = [], [], []
    for i in range(1, n + 1):
        y = round(0.3 * (i - 1), 6)
        refs = []
        for j, (s, x) in enumerate(((1.0, 0.8), (3.0, 2.4)), start=1):
            clamps.append({"id": f"kc{i}r{j}", "pose": _pose([x, y, 0.85])})
            refs.append({"id": f"c{i}r{j}", "s": s, "clamp": f"kc{i}r{j}"})
        cables.append(
            {
                "id": f"c{i}",
                "length": 4.0,
                "bending_stiffness": 1.0,
                "torsional_stiffness": 0.8,
                "weight": 1.0,
                "grip_points": [{"id": f"c{i}g1", "s": 1.0}, {"id": f"c{i}g2", "s": 3.0}],
                "reference_points": refs,
                "supports": [
                    {"s": s, "pose": _pose([x, y, 1.0])}
                    for s, x in ((0.0, 0.0), (2.0, 1.6), (4.0, 3.2))
                ],
            }
        )
        if i < n:
            for j, s in enumerate((1.0, 3.0), start=1):
                between = [{"cable": f"c{i}", "s": s}, {"cable": f"c{i + 1}", "s": s}]
                links.append({"id": f"l{i}_{i + 1}_{j}", "between": between, "length": 0.4})
    span = 0.3 * (n - 1)
    mans = [
        {
            "id": f"m{k + 1}",
            "pose": _pose([1.6, round(-0.6 + (span + 1.2) * k / max(1, manipulators - 1), 6), 1.5]),
        }
        for k in range(manipulators)
    ]
    return {
        "format": "dlotamp-problem/1",
        "name": f"{n}-cables",
        "clamps": clamps,
        "cables": cables,
        "manipulators": mans,
        "interlinks": links,
    }


def _pose(position: list[float]) -> dict[str, Any]:
    return {"position": position, "tangent": [1, 0, 0]}


def timed(cmd: list[str], cwd: Path, cap: float, out: Path) -> tuple[float, int | None]:
    """Wall time [s] of ``cmd`` and its exit code; None when it was killed at ``cap`` s."""
    env = {**os.environ, "PYTHONPATH": str(cwd)}
    t0 = time.perf_counter()
    with open(out, "wb") as sink:
        child = subprocess.Popen(
            cmd, cwd=cwd, env=env, stdout=sink, stderr=sink, start_new_session=True
        )
        try:
            code: int | None = child.wait(timeout=cap)
        except subprocess.TimeoutExpired:
            code = None
        finally:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(child.pid, signal.SIGKILL)
            child.wait()
    return time.perf_counter() - t0, code


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--planners", default="heuristic,fd,pyperplan")
    parser.add_argument("--cases", default="paper_3x2,20_cables")
    parser.add_argument("--cap", type=float, default=120.0, help="seconds past the limit")
    parser.add_argument("--root", type=Path, default=ROOT, help="checkout to run")
    args = parser.parse_args(argv)
    root = args.root.resolve()
    planners = [p for p in args.planners.split(",") if p]
    with tempfile.TemporaryDirectory(prefix="dlotamp-limits-") as tmp:
        work = Path(tmp)
        shipped = sorted(ROOT.glob("problems/*20*cable*.yaml")) + sorted(
            ROOT.glob("problems/twenty*cable*.yaml")
        )
        generated = shipped[0] if shipped else work / "twenty_cables.yaml"
        if not shipped:
            generated.write_text(yaml.safe_dump(twenty_cables(), sort_keys=False))
        cases = {
            "paper_3x2": (ROOT / "problems" / "paper_3x2.yaml", 2.0),
            "20_cables": (generated, 5.0),
        }
        chosen = [c for c in args.cases.split(",") if c]
        python = [sys.executable, "-m", "tamp"]
        log = work / "run.log"
        startup = [timed([*python, "--help"], root, 60, log)[0] for _ in range(args.repeats)]
        print(f"start-up (python -m tamp --help): median {statistics.median(startup):.2f} s")
        header = (
            f"{'case':<10} {'planner':<10} {'limit':>6} {'load':>6} {'med wall':>9} "
            f"{'med over':>9} {'max over':>9} {'over-load':>10}  exit codes"
        )
        print(header)
        print("-" * len(header))
        for case in chosen:
            path, limit = cases[case]
            # what a run costs before planning starts: start-up, loading and checking
            loads = [
                timed([*python, "check", str(path)], root, 120, log)[0] for _ in range(args.repeats)
            ]
            load = statistics.median(loads)
            for planner in planners:
                walls, codes = [], []
                for _ in range(args.repeats):
                    cmd = [*python, "plan", str(path), "--planner", planner]
                    cmd += ["--time-limit", f"{limit:g}", "-o", str(work / "plan.json")]
                    wall, code = timed(cmd, root, limit + args.cap, log)
                    walls.append(wall)
                    codes.append("killed" if code is None else str(code))
                over = [w - limit for w in walls]
                mark = ">" if "killed" in codes else " "
                print(
                    f"{case:<10} {planner:<10} {limit:>6g} {load:>6.2f} "
                    f"{statistics.median(walls):>9.2f} {statistics.median(over):>9.2f} "
                    f"{mark}{max(over):>8.2f} {statistics.median(over) - load:>10.2f}  "
                    f"{','.join(codes)}",
                    flush=True,
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())

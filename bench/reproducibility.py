"""Do plans hinge on the last bits? Plans every problem of the paper, smoke and needs-two
suites with the heuristic planner and the TAMP search, as shipped and with every physical
parameter and pose moved by a relative ``--rel`` (``domain.perturb.perturbed``: a stand-in
for another machine's CPU, libm or compiler), and prints per problem and planner: status,
action sets, valid with motion samples, time, and whether the perturbed plan is the same
plan. ``--json FILE`` writes the rows, ``--compare FILE`` says which plans differ from an
earlier run's (e.g. one under ``NPY_DISABLE_CPU_FEATURES``, which turns off numpy's SIMD
paths; numpy 2.4 names its dispatch targets, so set it to
``"X86_V3 X86_V4 AVX512_ICL AVX512_SPR"``; ``numpy._core._multiarray_umath.__cpu_features__``
shows what is left on).

    python bench/reproducibility.py [--rel 1e-12] [--time-limit 60] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

from domain import load_problem, validate_plan
from domain.perturb import perturbed
from domain.plan import plan_to_data
from domain.validate import MOTION_SAMPLES
from tamp import plan
from tamp.planning import PlannerConfig

ROOT = Path(__file__).resolve().parent.parent
SUITES = ("paper", "smoke", "needs-two")
PLANNERS = ("heuristic", "tamp")


PLAN_DIGITS = 6
"""Decimals of the poses in a plan when two plans are compared: a pose the planner computes
from the perturbed geometry moves by ~1e-12 with it, which is not another plan."""


def _rounded(data: object) -> object:
    if isinstance(data, float):
        return round(data, PLAN_DIGITS) + 0.0
    if isinstance(data, list):
        return [_rounded(x) for x in data]
    if isinstance(data, dict):
        return {k: _rounded(v) for k, v in data.items()}
    return data


def run(problem_path: Path, planner: str, rel: float, limit: float) -> dict[str, object]:
    """One plan of ``problem_path`` by ``planner``, perturbed by ``rel`` (0: as shipped)."""
    problem = load_problem(problem_path)
    if rel:
        problem = perturbed(problem, rel)
    t0 = time.perf_counter()
    result = plan(problem, planner, PlannerConfig(time_limit_s=limit))
    elapsed = time.perf_counter() - t0
    valid = None
    sets = None
    text = None
    if result.plan is not None:
        valid = validate_plan(problem, result.plan, motion_samples=MOTION_SAMPLES).valid
        sets = len(result.plan.action_sets)
        text = json.dumps(_rounded(plan_to_data(result.plan)["action_sets"]), sort_keys=True)
    return {
        "problem": problem_path.stem,
        "planner": planner,
        "status": result.status.name,
        "sets": sets,
        "valid": valid,
        "time_s": round(elapsed, 3),
        "plan": text,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rel", type=float, default=1e-12)
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--json", type=Path, help="write the rows here")
    ap.add_argument("--compare", type=Path, help="rows of an earlier run to compare with")
    args = ap.parse_args(argv)
    files = sorted(
        {p.resolve() for s in SUITES for p in (ROOT / "problems" / "suites" / s).glob("*.yaml")}
        - {p.resolve() for s in SUITES for p in (ROOT / "problems" / "suites" / s).glob("index*")}
    )
    rows = []
    print(
        f"{'problem':<18} {'planner':<9} {'status':<9} {'sets':>4} {'valid':>5} "
        f"{'p.status':<9} {'p.sets':>6} {'p.valid':>7} {'same':>5} {'time':>7}"
    )
    for path in files:
        for planner in PLANNERS:
            nominal = run(path, planner, 0.0, args.time_limit)
            moved = run(path, planner, args.rel, args.time_limit)
            same = nominal["plan"] == moved["plan"]
            rows.append({"nominal": nominal, "perturbed": moved, "same": same})
            print(
                f"{path.stem:<18} {planner:<9} {nominal['status']:<9} {nominal['sets']!s:>4} "
                f"{nominal['valid']!s:>5} {moved['status']:<9} {moved['sets']!s:>6} "
                f"{moved['valid']!s:>7} {same!s:>5} {nominal['time_s']:>7.2f}"
            )
    changed = [r for r in rows if not r["same"]]
    times = [r["nominal"]["time_s"] for r in rows]
    print(
        f"\n{len(rows)} plans, {len(changed)} changed by a relative {args.rel:g}; "
        f"median plan time {statistics.median(times):.2f} s"
    )
    if args.compare is not None:
        before = {
            (r["nominal"]["problem"], r["nominal"]["planner"]): r["nominal"]["plan"]
            for r in json.loads(args.compare.read_text())
        }
        differ = [
            (r["nominal"]["problem"], r["nominal"]["planner"])
            for r in rows
            if before.get((r["nominal"]["problem"], r["nominal"]["planner"]))
            != r["nominal"]["plan"]
        ]
        print(f"against {args.compare}: {len(differ)} plans differ: {differ}")
    if args.json is not None:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Every shape of a fixed set of solves, bit for bit, as data to compare (issue 21: a
speed change must leave the shapes unchanged, or say by how much they moved).

Run: ``.venv/bin/python bench/shape_bits.py -o OUT.json`` (a record), then after the
change ``.venv/bin/python bench/shape_bits.py -o NEW.json --compare OUT.json``: it prints
how many solves changed success, stability, path or iterations, how many are bit-identical
and the largest position difference of the others, and exits 1 when any verdict or
iteration count changed. To record another commit, run it from a worktree of that commit
with ``PYTHONPATH=<worktree>``.

The solves (1360): ``heavy_cases(200, 7)``, ``make_cases(200, 11)`` and
``heavy_cases(40, 2018)`` of ``bench/shape.py``, each cold, cold in its plane only, and
warm from the cold shape with the end moved by at most 2 % of L; and 40 hanging ends of
random clamp poses. A record is, per solve: success, stability, planar path, iterations,
message, energy and the positions at 50 arc lengths, floats as ``float.hex`` (exact).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from geometry import Pose, RodParams, Shape, solve_hanging, solve_segment
from geometry.compiled import wait_for_compiles

sys.path.insert(0, str(Path(__file__).resolve().parent))

from shape import IN_PLANE, heavy_cases, make_cases, moved, warm_up  # noqa: E402

SETS = (("heavy_cases(200, 7)", heavy_cases, 200, 7), ("make_cases(200, 11)", make_cases, 200, 11),
        ("heavy_cases(40, 2018)", heavy_cases, 40, 2018))  # fmt: skip
HANGING_SEED = 2021
MAX_RECORD_BYTES = 50_000_000


def _hex(v: float | None) -> str | None:
    return None if v is None else float(v).hex()


def record(shape: Shape | None) -> dict[str, Any] | None:
    """The comparable facts of ``shape`` (None for a solve not made)."""
    if shape is None:
        return None
    s = np.linspace(0.0, shape.rod.length, 50)
    points = shape.points(s) if shape.success else np.zeros((0, 3))
    return {
        "verdict": [shape.success, shape.stable, shape.planar, shape.iterations],
        "message": shape.message,
        "energy": _hex(shape.energy),
        "end_force": [_hex(v) for v in shape.end_force],
        "points": [_hex(v) for v in points.ravel()],
    }


def hanging_poses(n: int, seed: int) -> list[tuple[Pose, RodParams]]:
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        t = rng.normal(size=3)
        ei = 10 ** rng.uniform(math.log10(0.05), math.log10(2.0))
        rod = RodParams(rng.uniform(1.0, 8.0), ei, 0.75 * ei, rng.uniform(0.2, 3.0))
        out.append((Pose(rng.uniform(-2, 2, 3), t / np.linalg.norm(t), rng.uniform(-3, 3)), rod))
    return out


def solve_all() -> dict[str, list[dict[str, Any] | None]]:
    """Every solve's record, by kind."""
    warm_up(heavy_cases(4, 1))
    out: dict[str, list[dict[str, Any] | None]] = {}
    for name, make, n, seed in SETS:
        rng = np.random.default_rng(seed)
        rows: list[dict[str, Any] | None] = []
        for case in make(n, seed):
            cold = solve_segment(case.start, case.end, case.rod)
            plane = solve_segment(case.start, case.end, case.rod, options=IN_PLANE)
            end = moved(case, rng)
            warm = solve_segment(case.start, end, case.rod, guess=cold) if cold.success else None
            rows += [record(cold), record(plane), record(warm)]
        out[name] = rows
    out["hanging"] = [record(solve_hanging(p, rod)) for p, rod in hanging_poses(40, HANGING_SEED)]
    wait_for_compiles()
    return out


def _floats(items: list[str | None]) -> np.ndarray:
    return np.array([math.nan if v is None else float.fromhex(v) for v in items])


def compare(new: dict[str, Any], old: dict[str, Any]) -> tuple[int, int, int, float]:
    """(solves, verdicts or iterations changed, bit-identical, largest position change [m])."""
    total = changed = same = 0
    worst = 0.0
    for kind, rows in old.items():
        for a, b in zip(new.get(kind, []), rows, strict=True):
            total += 1
            if a == b:
                same += 1
                continue
            if a is None or b is None or a["verdict"] != b["verdict"]:
                changed += 1
                print(f"{kind}: {None if b is None else b['verdict']} -> "
                      f"{None if a is None else a['verdict']}")  # fmt: skip
                continue
            pa, pb = _floats(a["points"]), _floats(b["points"])
            if pa.size == pb.size and pa.size:
                worst = max(worst, float(np.max(np.abs(pa - pb))))
    return total, changed, same, worst


def _load(path: Path) -> dict[str, Any]:
    """A record written by this script; exits 2 naming the file when it is not one."""
    try:
        if path.stat().st_size > MAX_RECORD_BYTES:
            raise ValueError(f"larger than {MAX_RECORD_BYTES} bytes")
        data = json.loads(path.read_text())
        if not isinstance(data, dict) or not all(isinstance(v, list) for v in data.values()):
            raise ValueError("not a record of bench/shape_bits.py")
    except (OSError, ValueError) as err:
        print(f"error: {path}: {err}", file=sys.stderr)
        raise SystemExit(2) from err
    return data


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", type=Path, required=True)
    parser.add_argument("--compare", type=Path, help="a former record to compare with")
    args = parser.parse_args()
    old = _load(args.compare) if args.compare else None
    new = solve_all()
    args.output.write_text(json.dumps(new))
    if old is None:
        print(f"{sum(len(v) for v in new.values())} solves recorded in {args.output}")
        return
    total, changed, same, worst = compare(new, old)
    print(f"{total} solves: {changed} changed verdict or iterations, {same} bit-identical, "
          f"the others within {worst:.2g} m")  # fmt: skip
    raise SystemExit(1 if changed else 0)


if __name__ == "__main__":
    main()

"""The planar solve's fused paths on and off, in one process (issue 21, item 5).

Run: ``.venv/bin/python bench/fused_paths.py [--repeats R]``. For the heavy cases of
``bench/shape.py``'s row (``heavy_cases(40, 2018)``) and the planar cases of its mixed
table (``make_cases(60, 2016)``), each case is solved cold with the fused paths off (the
Python Newton loop), with the plain iterations in one call only
(:mod:`geometry.planar_newton`), and with the cold heavy solve in one call too
(:mod:`geometry.heavy_cold`), the three interleaved case by case so that the machine's
changes of speed fall on all three alike. Timed (CPU time of the solving thread): warm,
the fastest of ``R`` solves back to back; and right after a ``solve_bvp`` of the same
case, the state ``bench/shape.py``'s heavy row reads its target in. Prints the medians in
ms and the median per-case ratio to "off". The answers of the three are the same bit for
bit (``bench/shape_bits.py``, the tests).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

import geometry.canonical_solve as canonical_solve
import geometry.planar as planar

sys.path.insert(0, str(Path(__file__).resolve().parent))

from shape import Case, bvp_solve, cold_solve, heavy_cases, make_cases, warm_up  # noqa: E402

MODES = ("off", "plain iterations", "plain + heavy one call")
_ON = (planar.plain_iterations, canonical_solve.cold_heavy)


def _none(*args: object) -> None:
    return None


def use(mode: int) -> None:
    """Switch the fused paths: 0 off, 1 the plain iterations, 2 both."""
    planar.plain_iterations = _ON[0] if mode >= 1 else _none  # type: ignore[assignment]
    canonical_solve.cold_heavy = _ON[1] if mode >= 2 else _none  # type: ignore[assignment]


def times(cases: list[Case], before: Callable[[Case], object], repeats: int) -> np.ndarray:
    """``(case, mode)`` CPU times [s]: the fastest of ``repeats`` solves, each after
    ``before(case)``."""
    out = np.zeros((len(cases), len(MODES)))
    for i, case in enumerate(cases):
        for mode in range(len(MODES)):
            use(mode)
            runs = []
            for _ in range(repeats):
                before(case)
                runs.append(cold_solve(case)[1])
            out[i, mode] = min(runs)
    use(len(MODES) - 1)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="warm solves per case and mode")
    args = parser.parse_args()
    mixed = [c for c in make_cases(60, 2016) if c.planar]
    heavy = heavy_cases(40, 2018)
    sets = (("heavy_cases(40, 2018)", heavy), ("make_cases(60, 2016) planar", mixed))
    warm_up(sets[0][1])
    print(f"{'cases':<30}{'timed':<22}" + "".join(f"{m:>24}" for m in MODES))
    for name, cases in sets:
        for label, before, repeats in (("warm (fastest of R)", lambda c: None, args.repeats),
                                       ("after solve_bvp", bvp_solve, 1)):  # fmt: skip
            t = times(cases, before, repeats)
            cells = [f"{1e3 * np.median(t[:, m]):8.3f} ms" + (
                "" if m == 0 else f" ({np.median(t[:, m] / t[:, 0]):.2f}x)")
                for m in range(len(MODES))]  # fmt: skip
            print(f"{name:<30}{label:<22}" + "".join(f"{c:>24}" for c in cells))


if __name__ == "__main__":
    main()

"""Shape-solver benchmark (issue 3): cold, warm and cached solves, and solve_bvp.

Run: ``.venv/bin/python bench/shape.py [--cases N] [--seed S] [--resolution] [--heavy-only]``
(the heavy row alone, after the same warm-up solves). Prints one
table over a fixed seeded set of random feasible, non-taut boundary conditions (half
planar, half 3D) for rods of the project's typical ranges, the speed-ups over scipy's
``solve_bvp`` on the planar cases (issue 12 targets), the success counts and the accuracy
on the paper's Fig. 2 case, and the shape memo's and similarity cache's hit rates when the
shipped plans are replayed (``memo``: pieces reused / pieces needed); rows of heavy cables
(w L³/EI 100–1000, cold planar against solve_bvp, issue 21) timed in three states of the
CPU caches, and with ``--resolution`` the 3D path's error and cost against N. Times are the
CPU time of the solving thread (the machine may be shared); the speed-ups are also given
with each solver timed over its cases in a row (see ``in_a_row``).
"""

from __future__ import annotations

import argparse
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from geometry import Pose, RodParams, Shape, ShapeCache, SolverOptions, solve_segment
from geometry.compiled import wait_for_compiles
from geometry.guess import guess_tangents
from geometry.mesh import make_mesh
from geometry.pontryagin import PontryaginResult, solve_eq12


@dataclass(frozen=True)
class Case:
    start: Pose
    end: Pose
    rod: RodParams
    planar: bool
    heading: float


def _unit(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def _rod(rng: np.random.Generator) -> RodParams:
    ei = 10 ** rng.uniform(math.log10(0.05), math.log10(2.0))
    return RodParams(rng.uniform(1.0, 8.0), ei, 0.75 * ei, rng.uniform(0.2, 3.0))


def _planar_pose(pos: np.ndarray, theta: float, heading: float) -> Pose:
    e = np.array([math.cos(heading), math.sin(heading), 0.0])
    t = math.cos(theta) * e + np.array([0.0, 0.0, math.sin(theta)])
    # roll 0 or π keeps the director in the plane on the same side: zero twist
    return Pose(pos, t, 0.0 if math.cos(theta) > 0 else math.pi)


def make_cases(n: int, seed: int) -> list[Case]:
    """``n`` cases, alternately planar and 3D, chord/length in [0.1, 0.95]."""
    rng = np.random.default_rng(seed)
    cases = []
    for k in range(n):
        rod = _rod(rng)
        ratio = rng.uniform(0.1, 0.95)
        p0 = rng.uniform(-2.0, 2.0, 3)
        if k % 2 == 0:
            heading = rng.uniform(-math.pi, math.pi)
            phi = rng.uniform(-math.pi / 2, math.pi / 2)
            e = np.array([math.cos(heading), math.sin(heading), 0.0])
            chord = ratio * rod.length * (math.cos(phi) * e + np.array([0, 0, math.sin(phi)]))
            th0, th1 = rng.uniform(-math.pi, math.pi, 2)
            start = _planar_pose(p0, th0, heading)
            end = _planar_pose(p0 + chord, th1, heading)
            cases.append(Case(start, end, rod, True, heading))
        else:
            start = Pose(p0, _unit(rng), rng.uniform(-math.pi, math.pi))
            end = Pose(p0 + ratio * rod.length * _unit(rng), _unit(rng), rng.uniform(-3, 3))
            cases.append(Case(start, end, rod, False, 0.0))
    return cases


def moved(case: Case, rng: np.random.Generator) -> Pose:
    """The end BC moved by at most 2% of L (in the plane for planar cases)."""
    end, rod = case.end, case.rod
    for _ in range(100):
        if case.planar:
            e = np.array([math.cos(case.heading), math.sin(case.heading), 0.0])
            d = rng.normal(size=2)
            step = d[0] * e + d[1] * np.array([0.0, 0.0, 1.0])
            theta = math.atan2(end.tangent[2], end.tangent @ e) + rng.uniform(-0.02, 0.02)
            pos = end.position + rng.uniform(0, 0.02) * rod.length * step / np.linalg.norm(step)
            new = _planar_pose(pos, theta, case.heading)
        else:
            pos = end.position + rng.uniform(0, 0.02) * rod.length * _unit(rng)
            new = Pose(pos, end.tangent + 0.02 * _unit(rng), end.roll + rng.uniform(-0.02, 0.02))
        if np.linalg.norm(new.position - case.start.position) < 0.97 * rod.length:
            return new
    return end


def timed(fun: Callable[[], Shape]) -> tuple[Shape, float]:
    """``fun()`` and the CPU time [s] of this thread it took (robust on a shared machine)."""
    t0 = time.thread_time()
    out = fun()
    return out, time.thread_time() - t0


IN_PLANE = SolverOptions(out_of_plane=False)


def cold_solve(case: Case) -> tuple[Shape, float]:
    """Our cold solve of ``case`` (no guess, no cache) and its CPU time [s]."""
    return timed(lambda: solve_segment(case.start, case.end, case.rod))


def warm_up(cases: list[Case]) -> None:
    """Solve the first 4 of ``cases`` (which builds or loads the CasADi functions and warms
    numpy's and scipy's caches) and wait for the background compiles."""
    for c in cases[:4]:
        solve_segment(c.start, c.end, c.rod)
    wait_for_compiles()


def _plane(case: Case) -> Callable[[np.ndarray], np.ndarray]:
    e = np.array([math.cos(case.heading), math.sin(case.heading), 0.0])
    return lambda v: np.array([v @ e, v[2]])


def bvp_cold(case: Case) -> tuple[bool, float, float]:
    """solve_bvp on eq. (12) from the same cold guess as ours; (success, time, deviation)."""
    res, elapsed = bvp_solve(case)
    return res.success, elapsed, bvp_deviation(case, res)


def bvp_solve(case: Case) -> tuple[PontryaginResult, float]:
    """solve_bvp's result on eq. (12) from the same cold guess as ours, and its CPU time."""
    rod = case.rod
    plane = _plane(case)
    t0v, t1v = plane(case.start.tangent), plane(case.end.tangent)
    th0, th1 = math.atan2(t0v[1], t0v[0]), math.atan2(t1v[1], t1v[0])
    chord = plane(case.end.position - case.start.position)
    t_start = time.thread_time()
    mesh = make_mesh(100, 0.0)
    tang = guess_tangents(
        np.array([t0v[0], 0, t0v[1]]),
        np.array([t1v[0], 0, t1v[1]]),
        np.array([chord[0], 0, chord[1]]) / rod.length,
        mesh,
    )
    theta = np.unwrap(np.arctan2(tang[:, 2], tang[:, 0]))
    th1 = th0 + (theta[-1] - th0) + math.remainder(th1 - theta[-1], 2 * math.pi)
    theta = theta - theta[0] + th0
    pos = rod.length * (mesh.cumulative @ np.stack([np.cos(theta), np.sin(theta)], 1))
    grid = np.linspace(0, 1, 101)
    guess = np.vstack([np.interp(grid, mesh.s, pos[:, 0]), np.interp(grid, mesh.s, pos[:, 1]),
                       np.interp(grid, mesh.s, theta)])  # fmt: skip
    k1 = rod.bending_stiffness * rod.length / 2
    res = solve_eq12(
        np.zeros(2), th0, chord, th1, rod.length, k1, rod.weight, guess, 101, max_nodes=5000
    )
    return res, time.thread_time() - t_start


def bvp_deviation(case: Case, res: PontryaginResult) -> float:
    """The largest distance [m] of solve_bvp's ``res`` from our planar equilibrium (inf when
    solve_bvp failed)."""
    if not res.success:
        return math.inf
    rod, plane = case.rod, _plane(case)
    # eq. (12) is the planar problem: compared with our planar equilibrium, also where it
    # is unstable out of its plane and the default solve leaves the plane
    mine = solve_segment(case.start, case.end, rod, options=IN_PLANE)
    s = np.linspace(0, 1, 200)
    ours = np.array([plane(p - case.start.position) for p in mine.points(rod.length * s)])
    return float(np.max(np.linalg.norm(res.points(s) - ours, axis=1)))


def fig2_accuracy() -> tuple[float, float, float]:
    """Max position error [m] of the planar and 3D paths on the paper's Fig. 2 case against
    eq. (12) solved to 1e-9, and the lowest point [m] of the reference."""
    rod = RodParams(5.0, 0.2, 0.15, 1.0)
    a, b = Pose([0.2, 0, 0.3], [1, 0, 0]), Pose([2.7, 0, 1.3], [1, 0, 0])
    planar = solve_segment(a, b, rod)
    full = solve_segment(a, b, rod, options=SolverOptions(planar=False))
    grid = np.linspace(0, 1, 201)
    pts, tan = planar.points(5 * grid), planar.tangents(5 * grid)
    guess = np.vstack([pts[:, 0], pts[:, 2], np.unwrap(np.arctan2(tan[:, 2], tan[:, 0]))])
    ref = solve_eq12(np.array([0.2, 0.3]), 0, np.array([2.7, 1.3]), 0, 5, 0.5, 1, guess, 201, 1e-9)
    s = np.linspace(0, 1, 2001)
    r = ref.points(s)
    err_p = np.max(np.linalg.norm(planar.points(5 * s)[:, [0, 2]] - r, axis=1))
    err_3 = np.max(np.linalg.norm(full.points(5 * s)[:, [0, 2]] - r, axis=1))
    return float(err_p), float(err_3), float(r[:, 1].min())


def heavy_cases(n: int, seed: int) -> list[Case]:
    """``n`` planar cases of heavy cables, w·L³/EI log-uniform in [100, 1000] (issue 21)."""
    rng = np.random.default_rng(seed)
    cases = []
    for _ in range(n):
        length, ei = rng.uniform(2.0, 6.0), 10 ** rng.uniform(math.log10(0.05), math.log10(0.5))
        pi_g = 10 ** rng.uniform(2.0, 3.0)
        rod = RodParams(length, ei, 0.75 * ei, pi_g * ei / length**3)
        heading, phi = rng.uniform(-math.pi, math.pi), rng.uniform(-0.6, 0.6)
        e = np.array([math.cos(heading), math.sin(heading), 0.0])
        chord = (
            rng.uniform(0.3, 0.8) * length * (math.cos(phi) * e + np.array([0, 0, math.sin(phi)]))
        )
        th0, th1 = rng.uniform(-0.8, 0.8, 2)
        p0 = rng.uniform(-2.0, 2.0, 3)
        start, end = _planar_pose(p0, th0, heading), _planar_pose(p0 + chord, th1, heading)
        cases.append(Case(start, end, rod, True, heading))
    return cases


PAUSE_S = 0.02
"""The pause [s] before each solve of the "after a pause" timings: a busy loop of Python
that touches almost no memory, while the host's other work evicts the CPU caches."""


def pause(seconds: float = PAUSE_S) -> None:
    """Busy-wait ``seconds`` (the solving thread stays on its CPU)."""
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        pass


def heavy_rows(n: int, seed: int) -> list[str]:
    """Cold solves of heavy cables with planar BCs against solve_bvp on the same BCs, timed
    in three states of the CPU caches (docs/shape-model.md, "Heavy cables"): each solve
    right after the other solver's (as the issue measured it; issue 21 target >= 40x; ours
    also after the in-plane solve of the previous case's deviation, as the row always was),
    each solver over all cases in a row (each solve after one of its own), and each solve
    after a pause of :data:`PAUSE_S`. Also the largest deviation of our planar equilibrium where
    both converged, and how many planar equilibria are unstable out of their plane (the
    default solve then returns a 3D one)."""
    cases = heavy_cases(n, seed)
    ours: dict[str, list[float]] = {"row": [], "after": [], "pause": []}
    bvp: dict[str, list[float]] = {"row": [], "after": [], "pause": []}
    devs: list[float] = []
    iterations: list[int] = []
    ok = left = 0
    for case in cases:  # right after the other solver's solve
        shape, t = cold_solve(case)
        ours["after"].append(t)
        ok += shape.success
        left += shape.success and not shape.planar
        iterations.append(shape.iterations)
        res, t_bvp = bvp_solve(case)
        bvp["after"].append(t_bvp)
        if res.success:
            devs.append(bvp_deviation(case, res) / case.rod.length)
    ours["row"] = [cold_solve(c)[1] for c in cases]
    bvp["row"] = [bvp_solve(c)[1] for c in cases]
    for case in cases:
        pause()
        ours["pause"].append(cold_solve(case)[1])
        pause()
        bvp["pause"].append(bvp_solve(case)[1])
    worst = f"{100 * max(devs):.3f}% L" if devs else "-"
    rows = [f"heavy cables, cold planar BCs (w L3/EI 100-1000): solved {ok}/{n}, solve_bvp "
            f"converged {len(devs)}/{n}, max deviation {worst}; {left}/{n} unstable out of "
            f"the plane, solved in 3D; median Newton iterations {np.median(iterations):g}",
            f"{'  timed':<32}{'ours med':>9} {'p90 ms':>9}  {'bvp med':>9} {'p90 ms':>9}"
            "  speed-up"]  # fmt: skip
    labels = (("after", "right after the other solver", " (target >= 40x)"),
              ("row", "in a row (each after its own)", ""),
              ("pause", f"after a {1e3 * PAUSE_S:g} ms pause", ""))  # fmt: skip
    for key, label, target in labels:
        ratio = float(np.median(bvp[key])) / float(np.median(ours[key]))
        rows.append(f"  {label:<30}{_stats(ours[key])}  {_stats(bvp[key])}  {ratio:6.1f}x"
                    f"{target}")  # fmt: skip
    return rows


def resolution_rows(segments: tuple[int, ...] = (32, 48, 64, 96), repeats: int = 5) -> list[str]:
    """Max position error of the 3D path against N on the Fig. 2 geometry at three weights
    (w L³/EI 25, 625, 2500) against eq. (12) at 1e-9, and the median CPU time of a cold 3D
    solve over ``repeats`` (issue 21 item 4; docs/shape-model.md states the target)."""
    a, b = Pose([0.2, 0, 0.3], [1, 0, 0]), Pose([2.7, 0, 1.3], [1, 0, 0])
    s = np.linspace(0, 1, 2001)
    rows = []
    for w in (0.04, 1.0, 4.0):
        rod = RodParams(5.0, 0.2, 0.15, w)
        planar = solve_segment(a, b, rod)
        grid = np.linspace(0, 1, 401)
        pts, tan = planar.points(5 * grid), planar.tangents(5 * grid)
        guess = np.vstack([pts[:, 0], pts[:, 2], np.unwrap(np.arctan2(tan[:, 2], tan[:, 0]))])
        ref = solve_eq12(np.array([0.2, 0.3]), 0, np.array([2.7, 1.3]), 0, 5, 0.5, w, guess, 401,
                         1e-9)  # fmt: skip
        r = ref.points(s)
        for n in segments:
            opts = SolverOptions(planar=False, segments=n)
            solve_segment(a, b, rod, options=opts)
            wait_for_compiles()
            runs = [timed(lambda o=opts, rd=rod: solve_segment(a, b, rd, options=o))
                    for _ in range(repeats)]  # fmt: skip
            shape, t = runs[0][0], float(np.median([r[1] for r in runs]))
            err = float(np.max(np.linalg.norm(shape.points(5 * s)[:, [0, 2]] - r, axis=1)))
            rows.append(f"{w * 125 / 0.2:>10.0f}{n:>6}{1e3 * err:>10.3f}{100 * err / 5:>10.4f}"
                        f"{1e3 * t:>10.2f}")  # fmt: skip
    return rows


def compiled_status() -> str:
    """Which CasADi functions run compiled (``name(discretisation)=True``)."""
    return ", ".join(f"{k}={v}" for k, v in sorted(wait_for_compiles(0.0).items()))


def scenario_caches() -> list[str]:
    """Rows of the memo and similarity-cache counters of replaying every shipped plan
    (``problems/*.plan.json``) with motion checks, one :class:`Mechanics` per plan."""
    from domain import load_plan, load_problem, validate_plan
    from domain.shapes import Mechanics

    root = Path(__file__).resolve().parent.parent / "problems"
    rows = []
    for plan_path in sorted(root.glob("*.plan.json")):
        problem_path = root / plan_path.name.replace(".plan.json", ".yaml")
        if not problem_path.is_file():
            continue
        problem = load_problem(problem_path)
        mech = Mechanics(problem)
        validate_plan(problem, load_plan(plan_path), motion_samples=5, mechanics=mech)
        st = mech.stats()
        memo_rate = st["shape_memo_hits"] / max(1, st["shape_memo_hits"] + st["shape_solves"])
        sim = st["similarity_hits"] / max(1, st["similarity_hits"] + st["similarity_misses"])
        rows.append(f"{plan_path.name:<28}{st['shape_solves']:>7}{memo_rate:>8.0%}"
                    f"{st['shape_memo_size']:>7}{st['shape_memo_evictions']:>7}"
                    f"{st['similarity_hits']:>6}/{st['similarity_misses']:<6}"
                    f"{sim:>6.0%}")  # fmt: skip
    return rows


def in_a_row(cases: list[Case], moves: list[tuple[Pose, Shape]]) -> dict[str, list[float]]:
    """CPU times [s] of each kind of solve over all its cases in a row, each solve after one
    of the same kind: cold without a cache, warm to the moved end of ``moves`` from the cold
    shape, and solve_bvp on the planar cases. The table's loop (whose medians the targets
    are set on) interleaves the kinds per case, so each solve there follows the others';
    the state of the CPU caches moves both (docs/shape-model.md, "Heavy cables")."""
    out: dict[str, list[float]] = {"planar cold": [], "3D cold": [], "3D warm": [], "bvp": []}
    for case in cases:
        label = "planar" if case.planar else "3D"
        out[f"{label} cold"].append(cold_solve(case)[1])
    for case, (end, cold) in zip(cases, moves, strict=True):
        if not case.planar:
            warm = timed(lambda c=case, e=end, g=cold: solve_segment(c.start, e, c.rod, g))
            out["3D warm"].append(warm[1])
    out["bvp"] = [bvp_solve(case)[1] for case in cases if case.planar]
    return out


def _stats(times: list[float]) -> str:
    if not times:
        return f"{'-':>9} {'-':>9}"
    arr = 1e3 * np.array(times)
    return f"{np.median(arr):9.3f} {np.percentile(arr, 90):9.3f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=60)
    parser.add_argument("--seed", type=int, default=2016)
    parser.add_argument("--resolution", action="store_true", help="3D error and cost against N")
    parser.add_argument("--heavy-only", action="store_true", help="only the heavy row")
    args = parser.parse_args()
    cases = make_cases(args.cases, args.seed)
    rng = np.random.default_rng(args.seed + 1)
    load_start = os.getloadavg()[0]
    warm_up(cases)
    if args.heavy_only:
        rows = heavy_rows(max(12, 2 * args.cases // 3), args.seed + 2)
        load = f"load average {load_start:.2f} -> {os.getloadavg()[0]:.2f}"
        print(f"shape solver benchmark, heavy row only: seed {args.seed}; {load}")
        print("\n".join(rows))
        return
    rows: dict[str, dict[str, list[float]]] = {}
    counts: dict[str, list[int]] = {}
    cache = ShapeCache()
    for label in ("planar", "3D"):
        rows[label] = {"cold": [], "warm": [], "hit": [], "bvp": []}
        counts[label] = [0, 0, 0, 0, 0, 0, 0]  # n, ok, stable, warm ok, hits, bvp ok, planar
    warm_dev: list[float] = []
    moves: list[tuple[Pose, Shape]] = []
    bvp_dev: list[float] = []
    for case in cases:
        label = "planar" if case.planar else "3D"
        cnt = counts[label]
        cnt[0] += 1
        cold, t_cold = timed(lambda c=case: solve_segment(c.start, c.end, c.rod, cache=cache))
        cnt[6] += cold.planar
        rows[label]["cold"].append(t_cold)
        cnt[1] += cold.success
        cnt[2] += bool(cold.stable)
        new_end = moved(case, rng)
        moves.append((new_end, cold))
        warm, t_warm = timed(lambda c=case, e=new_end, g=cold: solve_segment(c.start, e, c.rod, g))
        rows[label]["warm"].append(t_warm)
        ref = solve_segment(case.start, new_end, case.rod)
        s = np.linspace(0, case.rod.length, 50)
        ok = warm.success and ref.success
        if ok:
            warm_dev.append(float(np.max(np.abs(warm.points(s) - ref.points(s)))))
        cnt[3] += warm.success
        k = rng.uniform(0.3, 3.0)
        ang = rng.uniform(-math.pi, math.pi)
        rz = np.array([[math.cos(ang), -math.sin(ang), 0], [math.sin(ang), math.cos(ang), 0],
                       [0, 0, 1]])  # fmt: skip
        shift = rng.uniform(-5, 5, 3)
        rod = case.rod
        scaled = RodParams(k * rod.length, k**3 * rod.bending_stiffness,
                           k**3 * rod.torsional_stiffness, rod.weight)  # fmt: skip

        def mv(p: Pose, k: float = k, rz: np.ndarray = rz, shift: np.ndarray = shift) -> Pose:
            return Pose(k * rz @ p.position + shift, rz @ p.tangent, p.roll)

        hits_before = cache.hits
        _, t_hit = timed(lambda c=case, r=scaled: solve_segment(mv(c.start), mv(c.end), r,
                                                                  cache=cache))  # fmt: skip
        cnt[4] += cache.hits - hits_before
        rows[label]["hit"].append(t_hit)
        if case.planar:
            ok_bvp, t_bvp, dev = bvp_cold(case)
            rows[label]["bvp"].append(t_bvp)
            cnt[5] += ok_bvp and dev < 0.01 * case.rod.length
            if ok_bvp:
                bvp_dev.append(dev)
    load = f"load average {load_start:.2f} -> {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs"
    print(f"shape solver benchmark: {len(cases)} cases, seed {args.seed}; {load}")
    print(f"{'set':<8}{'solver':<24}{'success':>10} {'med ms':>9} {'p90 ms':>9}")
    for label in ("planar", "3D"):
        n, ok, stable, warm_ok, hits, bvp_ok, n_planar = counts[label]
        r = rows[label]
        print(f"{label:<8}{'cold':<24}{f'{ok}/{n}':>10} {_stats(r['cold'])}  stable {stable}/{n}"
              f", planar path {n_planar}/{n}")  # fmt: skip
        print(f"{label:<8}{'warm (BC moved <=2% L)':<24}{f'{warm_ok}/{n}':>10} {_stats(r['warm'])}")
        print(f"{label:<8}{'cache (moved+scaled)':<24}{f'{hits}/{n}':>10} {_stats(r['hit'])}  hits")
        if r["bvp"]:
            print(f"{label:<8}{'solve_bvp eq.(12) cold':<24}{f'{bvp_ok}/{n}':>10} "
                  f"{_stats(r['bvp'])}")  # fmt: skip
    row = in_a_row(cases, moves)
    print(f"in a row (each solver over its cases, one solve after another of its own), "
          f"median and p90 ms: planar cold {_stats(row['planar cold'])}, 3D cold "
          f"{_stats(row['3D cold'])}, 3D warm {_stats(row['3D warm'])}, solve_bvp "
          f"{_stats(row['bvp'])}")  # fmt: skip
    bvp, bvp_row = float(np.median(rows["planar"]["bvp"])), float(np.median(row["bvp"]))
    targets = (("planar", "cold", 40.0), ("3D", "cold", 8.0), ("3D", "warm", 30.0))
    for label, kind, target in targets:
        ratio = bvp / float(np.median(rows[label][kind]))
        alone = bvp_row / float(np.median(row[f"{label} {kind}"]))
        print(f"{label} {kind} speed-up over solve_bvp (median/median): {ratio:.1f}x "
              f"(target >= {target:g}x); in a row {alone:.1f}x")  # fmt: skip
    cold_ok = sum(counts[k][1] for k in counts)
    warm_ok = sum(counts[k][3] for k in counts)
    n_all = sum(counts[k][0] for k in counts)
    print(
        f"success: cold {cold_ok}/{n_all}, warm {warm_ok}/{n_all}; solve_bvp "
        f"{counts['planar'][5]}/{counts['planar'][0]} (converged and within 1% L of ours)"
    )
    print("\n".join(heavy_rows(max(12, 2 * args.cases // 3), args.seed + 2)))
    print(f"native (compiled) functions: {compiled_status()}")
    dev = np.array(warm_dev)
    print(f"warm re-solve vs cold solve of the moved BC: median max difference {np.median(dev):.1e}"
          f" m; {int(np.sum(dev > 1e-3))}/{dev.size} on another branch (> 1 mm apart)")  # fmt: skip
    if bvp_dev:
        print(f"solve_bvp vs ours where both converged, median max deviation: "
              f"{np.median(bvp_dev):.2e} m")  # fmt: skip
    print(f"cache counters: {cache.stats()}")
    print(f"{'shipped plan (replayed)':<28}{'solves':>7}{'memo':>8}{'size':>7}{'evict':>7}"
          f"{'similarity hit/miss':>20}")  # fmt: skip
    for row in scenario_caches():
        print(row)
    if args.resolution:
        print(f"{'wL3/EI':>10}{'N':>6}{'err mm':>10}{'err %L':>10}{'med ms':>10}  (3D path)")
        for row in resolution_rows():
            print(row)
    err_p, err_3, zmin = fig2_accuracy()
    print(f"paper Fig. 2 case (L = 5 m) vs eq. (12) at 1e-9: planar path {1e3 * err_p:.2f} mm, "
          f"3D path {1e3 * err_3:.2f} mm; lowest point z = {zmin:.4f} m")  # fmt: skip


if __name__ == "__main__":
    main()

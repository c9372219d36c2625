"""MuJoCo against the project's model (docs/simulation.md): the evidence of ``dlotamp simulate``.

- ``static``: 40 seeded clamped–clamped segments (20 planar, 20 3D with a roll mismatch
  between the ends, w·L³/EI log-uniform in 1..1000), each a one-cable problem whose shape
  the project solves (``solve_segment``, through the validator's initial state) and MuJoCo
  settles from it: the largest centreline difference / L at N = 20, 40, 80 elements
  (median, 90th percentile, max), and the wall time per settle.
- ``plans``: every shipped plan (``problems/*.plan.json``) simulated at ``--speed`` V and
  V/2: the sim's verdict against the validator's (the set and interlink of each
  disagreement), the largest change of any reported distance between the two speeds (the
  quasi-static check: < 1 mm), and the wall time per set and per plan.

- ``planned``: the heuristic's and tamp's plans of ``--folders`` simulated at the default
  speed, the sim's verdict against the validator's.

Run: ``.venv/bin/python bench/simulate.py [static|plans|planned|all] [--cases 40]
[--elements 20,40,80] [--only PLAN,...] [--folders DIR,...] [--planners heuristic,tamp]``.
Prints markdown tables with medians; the machine's load makes the times indicative only.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from domain import Plan, load_plan, load_problem
from domain.errors import InputError
from tamp.sim import DEFAULT_SPEED
from tamp.sim.report import EventKind, SimEvent, SimReport
from tamp.sim.run import SimOptions, simulate_plan

ROOT = Path(__file__).parents[1]


def _p90(xs: list[float]) -> float:
    return float(np.percentile(xs, 90)) if xs else math.nan


def segment_yaml(i: int, planar: bool, rng: np.random.Generator) -> str:
    """A one-cable problem: a segment between two supports, planar (in the x–z plane,
    untwisted) or 3D (tangents off the plane, end roll in ±1 rad)."""
    length = float(rng.uniform(1.0, 3.0))
    weight = float(rng.uniform(0.5, 2.0))
    pi_number = 10 ** float(rng.uniform(0.0, 3.0))
    ei = weight * length**3 / pi_number
    gj = ei * float(rng.uniform(0.5, 1.5))
    chord = float(rng.uniform(0.4, 0.85)) * length
    if planar:
        phi = float(rng.uniform(-0.5, 0.5))
        direction = np.array([math.cos(phi), 0.0, math.sin(phi)])
        a0, a1 = (float(rng.uniform(-0.6, 0.6)) for _ in range(2))
        t0 = np.array([math.cos(phi + a0), 0.0, math.sin(phi + a0)])
        t1 = np.array([math.cos(phi + a1), 0.0, math.sin(phi + a1)])
        r0 = r1 = 0.0
    else:
        phi, psi = float(rng.uniform(-0.5, 0.5)), float(rng.uniform(-0.8, 0.8))
        direction = np.array(
            [math.cos(phi) * math.cos(psi), math.cos(phi) * math.sin(psi), math.sin(phi)]
        )
        t0 = direction + rng.normal(0.0, 0.4, 3)
        t1 = direction + rng.normal(0.0, 0.4, 3)
        r0, r1 = 0.0, float(rng.uniform(-1.0, 1.0))
    end = np.array([0.0, 0.0, 2.0]) + chord * direction

    def v(x: np.ndarray) -> str:
        return "[" + ", ".join(f"{float(c):.6f}" for c in x) + "]"

    return f"""format: dlotamp-problem/1
name: seg{i}
cables:
  - id: c
    length: {length:.6f}
    bending_stiffness: {ei:.6g}
    torsional_stiffness: {gj:.6g}
    weight: {weight:.6f}
    supports:
      - {{s: 0.0, pose: {{position: [0, 0, 2], tangent: {v(t0)}, roll: {r0:.6f}}}}}
      - {{s: {length:.6f}, pose: {{position: {v(end)}, tangent: {v(t1)}, roll: {r1:.6f}}}}}
goal: []
"""


def static(cases: int, elements: list[int], seed: int) -> None:
    rng = np.random.default_rng(seed)
    problems = []
    with tempfile.TemporaryDirectory() as tmp:
        while len(problems) < cases:
            text = segment_yaml(len(problems), len(problems) < cases // 2, rng)
            path = Path(tmp) / f"seg{len(problems)}.yaml"
            path.write_text(text)
            try:
                problems.append(load_problem(path))
            except InputError:
                continue  # a drawn segment the project itself refuses (taut, unstable)
    print(f"## Static agreement: {cases} segments, seed {seed}\n")
    print("| N | median diff/L | p90 | max | unsettled | median wall [s] |")
    print("|---|---|---|---|---|---|")
    worst: dict[int, list[tuple[float, str, float]]] = {}
    for n in elements:
        diffs, walls, unsettled = [], [], 0
        for p in problems:
            t0 = time.perf_counter()
            rep = simulate_plan(p, Plan(p.name, ()), SimOptions(elements=n))
            walls.append(time.perf_counter() - t0)
            row = rep.sets[0]
            unsettled += not row.settled
            c = p.cables[0]
            diffs.append(row.cables[0].centreline_diff / c.length)
            worst.setdefault(n, []).append(
                (diffs[-1], p.name, c.weight * c.length**3 / c.bending_stiffness)
            )
        print(
            f"| {n} | {100 * statistics.median(diffs):.3f} % | {100 * _p90(diffs):.3f} % | "
            f"{100 * max(diffs):.3f} % | {unsettled} | {statistics.median(walls):.2f} |"
        )
        sys.stdout.flush()
    for n, rows in worst.items():
        top = sorted(rows, reverse=True)[:3]
        text = ", ".join(f"{name} {100 * d:.2f} % (wL³/EI {pi:.0f})" for d, name, pi in top)
        print(f"\nN = {n}, largest: {text}")


def _problem_of(plan_path: Path) -> Path:
    stem = plan_path.name.split(".")[0]
    return plan_path.with_name(f"{stem}.yaml")


def _first_link_event(rep: SimReport) -> str:
    e = next((e for e in rep.events if e.kind.value in ("interlink", "taut")), None)
    return "-" if e is None else f"set {e.step} {e.ids[0]}"


def plans(speed: float, elements: int, only: list[str]) -> None:
    files = [
        f for f in sorted((ROOT / "problems").glob("*.plan.json")) if f.name in only or not only
    ]
    print(f"## Shipped plans at {speed:g} and {speed / 2:g} m/s, N = {elements}\n")
    print(
        "| plan | sets | validator | sim | agree | first sim violation | validator's first "
        "| max Δ V vs V/2 [mm] | CPU/set median [s] | CPU/plan [s] | wall/plan [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    per_set: list[float] = []
    for f in files:
        problem = load_problem(_problem_of(f))
        plan = load_plan(f)
        reps = []
        for v in (speed, speed / 2):
            reps.append(simulate_plan(problem, plan, SimOptions(elements=elements, speed=v)))
        fast, slow = reps
        delta = 0.0
        for a, b in zip(fast.sets, slow.sets, strict=True):
            for la, lb in zip(a.links, b.links, strict=True):
                delta = max(
                    delta,
                    abs(la.max_distance - lb.max_distance),
                    abs(la.end_distance - lb.end_distance),
                )
            for ca, cb in zip(a.cables, b.cables, strict=True):
                delta = max(delta, abs(ca.centreline_diff - cb.centreline_diff))
        cpus = [s.cpu_s for s in fast.sets if s.index >= 0]
        per_set += cpus
        from domain import validate_plan

        vrep = validate_plan(problem, plan)
        vfirst = next(
            (
                f"set {v.step} {v.ids[0]}"
                for v in vrep.violations
                if v.kind in ("interlink", "taut")
            ),
            "-",
        )
        print(
            f"| {f.name} | {len(plan.action_sets)} | "
            f"{'valid' if fast.validator_valid else 'invalid'} | "
            f"{fast.status.value} (V/2: {slow.status.value}) | "
            f"{'yes' if fast.agrees else 'NO'} | {_first_link_event(fast)} | {vfirst} | "
            f"{1000 * delta:.2f} | {statistics.median(cpus) if cpus else 0:.1f} | "
            f"{sum(s.cpu_s for s in fast.sets):.1f} | {fast.wall_s:.1f} |"
        )
        for e in fast.events:
            print(f"|  | | | | | {e.kind.value}: set {e.step}: {e.message} | | | | | |")
        sys.stdout.flush()
    if per_set:
        med = statistics.median(per_set)
        print(f"\nCPU per set: median {med:.1f} s over {len(per_set)} sets")


def planned(folders: list[str], planners: list[str], elements: int, time_limit: float) -> None:
    """The planners' own plans on the problems of ``folders``, simulated at the default
    speed: the sim's verdict against the validator's."""
    from tamp.planner import plan as make_plan
    from tamp.planning import PlannerConfig

    print(f"## Planned by {', '.join(planners)}, N = {elements}\n")
    print("| problem | planner | sets | validator | sim | agree | first sim violation | CPU [s] |")
    print("|---|---|---|---|---|---|---|---|")
    for folder in folders:
        for f in sorted((ROOT / folder).glob("*.yaml")):
            if f.name == "index.yaml":
                continue
            try:
                problem = load_problem(f)
            except InputError:
                continue
            for name in planners:
                result = make_plan(problem, name, PlannerConfig(time_limit_s=time_limit))
                if result.plan is None:
                    print(f"| {f.stem} | {name} | no plan | | | | | |")
                    continue
                rep = simulate_plan(problem, result.plan, SimOptions(elements=elements))
                cpu = sum(s.cpu_s for s in rep.sets)
                print(
                    f"| {f.stem} | {name} | {len(result.plan.action_sets)} | "
                    f"{'valid' if rep.validator_valid else 'invalid'} | {rep.status.value} | "
                    f"{'yes' if rep.agrees else 'NO'} | {_first_link_event(rep)} | {cpu:.1f} |"
                )
                for e in rep.events:
                    print(f"|  | | | | | | {e.kind.value}: set {e.step}: {_beside(rep, e)} | |")
                sys.stdout.flush()


def _beside(rep: SimReport, e: SimEvent) -> str:
    """An event's message with the validator's number of the same set beside the sim's."""
    row = next((r for r in rep.sets if r.index == e.step), None)
    if row is None or not e.ids:
        return e.message
    if e.kind is EventKind.INTERLINK:
        link = next(x for x in row.links if x.id == e.ids[0])
        return (
            f"{e.message}; sim max {link.max_distance:.3f} m, validator at the set's end "
            f"{link.validator_distance:.3f} m (limit {link.limit:.3f} m)"
        )
    if e.kind is EventKind.TAUT:
        cable = next(x for x in row.cables if x.id == e.ids[0])
        return (
            f"{e.message}; sim max {cable.max_chord_ratio:.4f}, validator "
            f"{cable.validator_chord_ratio:.4f}"
        )
    return e.message


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("what", nargs="?", default="all", choices=("static", "plans", "planned", "all"))
    ap.add_argument("--cases", type=int, default=40)
    ap.add_argument("--elements", default="20,40,80")
    ap.add_argument("--plan-elements", type=int, default=40)
    ap.add_argument("--speed", type=float, default=DEFAULT_SPEED)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--folders", default="problems,problems/suites/smoke")
    ap.add_argument("--planners", default="heuristic,tamp")
    ap.add_argument("--only", default="", help="comma-separated plan file names (plans)")
    args = ap.parse_args()
    if args.what in ("static", "all"):
        static(args.cases, [int(x) for x in args.elements.split(",")], args.seed)
    if args.what in ("plans", "all"):
        plans(args.speed, args.plan_elements, args.only.split(",") if args.only else [])
    if args.what in ("planned", "all"):
        planned(args.folders.split(","), args.planners.split(","), args.plan_elements, 60.0)


if __name__ == "__main__":
    main()

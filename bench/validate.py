"""Replay speed of the validator: a 20-set plan on the 3-cable problem.

Prints a table of medians over repeated replays:
- cold: a fresh process-level solver state is not reproducible in-process, so the first
  replay of the run (solver objects built, nothing memoised) is reported alone;
- fresh mechanics: a new ``Mechanics`` (no memo, no similarity cache) per replay;
- warm: the same ``Mechanics`` reused, so unchanged segments come from the memo.

Run: ``.venv/bin/python bench/validate.py [--repeats N]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from domain import (
    ClampCable,
    GraspCable,
    Plan,
    ReleaseManipulator,
    RepositionManipulator,
    load_problem,
    validate_plan,
)
from domain.actions import apply_set, interpolate_pose
from domain.model import Problem
from domain.plan import ActionSet
from domain.shapes import Mechanics
from domain.state import initial_state

ROOT = Path(__file__).parents[1]


def twenty_set_plan(problem: Problem) -> Plan:
    """Grasp/release warm-up (2 sets), then for each reference column: grasp all three
    cables, four intermediate repositions towards the clamps, clamp all three (6 sets)."""
    mech = Mechanics(problem)
    state = initial_state(problem, mech)
    sets: list[ActionSet] = [(GraspCable("m1", "c1", "c1g2"),), (ReleaseManipulator("m1"),)]
    for actions in sets:
        out = apply_set(problem, mech, state, actions)
        assert out.state is not None
        state = out.state
    mans = ["m1", "m2", "m3"]
    for j in (1, 2, 3):
        grasp = tuple(GraspCable(m, f"c{i + 1}", f"c{i + 1}g{j}") for i, m in enumerate(mans))
        out = apply_set(problem, mech, state, grasp)
        assert out.state is not None
        state, column = out.state, [grasp]
        starts = [state.manipulators[m].pose for m in mans]
        goals = [problem.clamp(f"k{i + 1}{j}").pose for i in range(3)]
        for frac in (0.2, 0.4, 0.6, 0.8):
            column.append(
                tuple(
                    RepositionManipulator(m, interpolate_pose(a, b, frac))
                    for m, a, b in zip(mans, starts, goals, strict=True)
                )
            )
        column.append(tuple(ClampCable(m, f"c{i + 1}", f"k{i + 1}{j}") for i, m in enumerate(mans)))
        for actions in column[1:]:
            out = apply_set(problem, mech, state, actions)
            assert out.state is not None
            state = out.state
        sets += column
    return Plan(problem.name, tuple(sets))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    problem = load_problem(ROOT / "problems" / "three_cables.yaml")
    plan = twenty_set_plan(problem)

    t0 = time.perf_counter()
    first = validate_plan(problem, plan)
    cold = time.perf_counter() - t0
    assert first.valid, [str(v) for v in first.violations]

    fresh, warm = [], []
    shared = Mechanics(problem)
    validate_plan(problem, plan, mechanics=shared)
    solves = {}
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        report = validate_plan(problem, plan)
        fresh.append(time.perf_counter() - t0)
        solves["fresh"] = report.stats["shape_solves"]
        t0 = time.perf_counter()
        report = validate_plan(problem, plan, mechanics=shared)
        warm.append(time.perf_counter() - t0)
        solves["warm"] = report.stats["shape_solves"]

    print(
        f"validator replay: {problem.name}, {len(plan.action_sets)} action sets, "
        f"{plan.n_actions} actions, {first.stats['substeps']} tracked sub-steps, valid"
    )
    print(f"{'replay':<36}{'median s':>10}{'min s':>9}{'solves':>8}")
    print(
        f"{'first in process (cold)':<36}{cold:>10.3f}{cold:>9.3f}{first.stats['shape_solves']:>8}"
    )
    print(
        f"{'fresh Mechanics (no memo)':<36}{statistics.median(fresh):>10.3f}"
        f"{min(fresh):>9.3f}{solves['fresh']:>8}"
    )
    print(
        f"{'warm (memo from a previous replay)':<36}{statistics.median(warm):>10.3f}"
        f"{min(warm):>9.3f}{solves['warm']:>8}"
    )


if __name__ == "__main__":
    main()

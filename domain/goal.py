"""The goal state: every goal reference in its clamp, every manipulator free, nothing held.

Within the strategy set every plan ends there, and its boundary conditions (the supports
and the goal clamps, at their poses) are fixed by the problem alone, so it can be solved
once, before any planning, from scratch (the lowest-energy stable branch of a cold solve;
docs/shape-model.md), not along a plan's history."""

from __future__ import annotations

from collections.abc import Collection

from domain.checks import Violation, state_violations
from domain.model import Problem
from domain.shapes import BC, BCKind, Mechanics
from domain.state import ManipulatorState, State, with_shapes


def goal_state(
    problem: Problem, mech: Mechanics | None = None, references: Collection[str] | None = None
) -> State:
    """The state with every goal reference (or every one of ``references``) in its clamp,
    every manipulator free at its initial pose and nothing held: the end state of any plan
    (solved from scratch, not along a plan's history)."""
    mech = mech if mech is not None else Mechanics(problem)
    goal = set(references) if references is not None else {i.reference for i in problem.goal}
    bcs: dict[str, tuple[BC, ...]] = {}
    clamped: dict[str, str] = {}
    for c in problem.cables:
        found = [BC(sp.s, sp.pose, BCKind.SUPPORT, str(j)) for j, sp in enumerate(c.supports)]
        for ref in c.reference_points:
            if ref.id in goal:
                found.append(BC(ref.s, problem.clamp(ref.clamp).pose, BCKind.CLAMP, ref.clamp))
                clamped[ref.id] = ref.clamp
        bcs[c.id] = tuple(sorted(found, key=lambda bc: bc.s))
    manipulators = {m.id: ManipulatorState(m.id, m.pose) for m in problem.manipulators}
    return with_shapes(problem, mech, bcs, manipulators, clamped, None)


def goal_violations(problem: Problem, mech: Mechanics | None = None) -> list[Violation]:
    """The violations of :func:`goal_state` (unstable, taut or unsolved pieces, taut
    interlinks, manipulators out of reach), in :func:`~domain.checks.state_violations`
    order; [] when the goal state is sound."""
    return state_violations(problem, goal_state(problem, mech), None)

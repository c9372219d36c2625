"""The rules of the symbolic planners' oracle: the heuristic planner's control law and list.

The symbolic domain's ``safe_lifting(r, g)`` certifies "aligning r while a neighbour's grip g
is repositioned in the same set is valid"; the continuous target of that reposition is what
the paper's Algorithm 5 (:func:`tamp.heuristic.geometric.compute_geometric_resolution`)
computes for the same step, so the symbolic planners reuse it through
:func:`control_law_rule` instead of re-deriving a target. Likewise the references to align
while the grip is held there are Algorithm 4's list
(:func:`tamp.heuristic.ref_points.determine_ref_points_to_align`), given by
:func:`ref_list_rule`; the oracle orders them into the chain of ``safe_next`` facts.
"""

from __future__ import annotations

from domain.model import Problem
from domain.plan import ActionSet, ClampCable, GraspCable
from domain.shapes import Mechanics
from domain.state import State
from geometry import Pose
from tamp.heuristic.corresponding import CorrespondingCable, corresponding_cables
from tamp.heuristic.geometric import compute_geometric_resolution
from tamp.heuristic.memory import Context, Memory, Step, simulate
from tamp.heuristic.ref_points import determine_ref_points_to_align
from tamp.planning import Deadline, PlannerConfig
from tamp.symbolic.oracle import GeometricOracle, ListRule, RepositionRule


def control_law_rule(
    problem: Problem, config: PlannerConfig, deadline: Deadline | None = None
) -> RepositionRule:
    """A :data:`tamp.symbolic.oracle.RepositionRule` that runs paper Algorithm 5.

    For a step (grasps, moves) in which ``manipulator`` holds a grip of a neighbouring cable,
    the rule moves that manipulator by the control law until the interlinks the moves make
    taut are slack, and returns its final pose; None when the control law fails or
    ``deadline`` (default: none) passes. Each call runs at most ``config.max_iterations``
    iterations.
    """

    def rule(
        mech: Mechanics, state: State, step: tuple[ActionSet, ActionSet], manipulator: str
    ) -> Pose | None:
        grasps, moves = step
        held = next((a for a in grasps if a.manipulator == manipulator), None)
        clamping = {a.cable for a in moves if isinstance(a, ClampCable)}
        if not isinstance(held, GraspCable):
            return None
        lifted = held.cable
        ctx = _context(problem, mech, config, deadline)
        memory = Memory(state)
        after = simulate(ctx, memory, (grasps, moves))
        if after.memory is None:
            return None
        taut = after.taut_links()
        found = [
            cc
            for cable in sorted(clamping)
            for cc in corresponding_cables(problem, after.memory.state, taut, cable)
            if cc.cable == lifted
        ]
        mover = found[0] if found else CorrespondingCable(lifted, (), (), ())
        attempt = compute_geometric_resolution(
            ctx, memory, Step(grasps, moves), (mover.assigned(manipulator, False),)
        )
        if attempt.memory is None:
            return None
        return attempt.memory.state.manipulators[manipulator].pose

    return rule


def ref_list_rule(
    problem: Problem, config: PlannerConfig, deadline: Deadline | None = None
) -> ListRule:
    """A :data:`tamp.symbolic.oracle.ListRule` that runs paper Algorithm 4.

    For a step (grasps, moves) in which ``manipulator`` grasps a grip of a neighbouring cable
    to lift it, the rule simulates the step without that grasp (as the heuristic planner
    does before it repositions) and returns the reference ids Algorithm 4 lists for the
    lifted cable's taut interlinks: () when the step leaves none of them taut, None when
    Algorithm 4 finds no list or ``deadline`` (default: none) passes.
    """

    def rule(
        mech: Mechanics, state: State, step: tuple[ActionSet, ActionSet], manipulator: str
    ) -> tuple[str, ...] | None:
        grasps, moves = step
        held = next((a for a in grasps if a.manipulator == manipulator), None)
        if not isinstance(held, GraspCable):
            return None
        ctx = _context(problem, mech, config, deadline)
        others = tuple(a for a in grasps if a.manipulator != manipulator)
        after = simulate(ctx, Memory(state), (others, moves))
        if after.memory is None:
            return None
        taut = after.taut_links()
        clamping = sorted({a.cable for a in moves if isinstance(a, ClampCable)})
        found = [
            cc
            for cable in clamping
            for cc in corresponding_cables(problem, after.memory.state, taut, cable)
            if cc.cable == held.cable
        ]
        if not found:
            return ()
        listed = determine_ref_points_to_align(ctx, after.memory, found[:1], ())
        return None if listed.refs is None else tuple(r for _, r in listed.refs)

    return rule


def _context(
    problem: Problem, mech: Mechanics, config: PlannerConfig, deadline: Deadline | None
) -> Context:
    return Context.create(problem, config, deadline or Deadline.never(), mech)


def heuristic_oracle(
    problem: Problem, config: PlannerConfig, deadline: Deadline | None = None
) -> GeometricOracle:
    """The oracle of ``--planner fd|pyperplan`` and ``dlotamp pddl``: reposition targets from
    Algorithm 5 (:func:`control_law_rule`) and reference chains from Algorithm 4
    (:func:`ref_list_rule`).

    With a ``deadline`` (default: none) the rules give up once it passes and the oracle's
    chain generation stops (``GeometricOracle.stop``); the caller must then end its run, as
    the answers are incomplete.
    """
    return GeometricOracle(
        problem,
        control_law_rule(problem, config, deadline),
        ref_list_rule(problem, config, deadline),
        stop=deadline.expired if deadline is not None else None,
    )

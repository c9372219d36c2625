"""The reposition rule of the symbolic planners: the heuristic planner's control law.

The symbolic domain's ``safe_lifting(r, g)`` certifies "aligning r while a neighbour's grip g
is repositioned in the same set is valid"; the continuous target of that reposition is what
the paper's Algorithm 5 (:func:`tamp.heuristic.geometric.compute_geometric_resolution`)
computes for the same step, so the symbolic planners reuse it through
:func:`control_law_rule` instead of re-deriving a target.
"""

from __future__ import annotations

import random
import time

from domain.model import Problem
from domain.plan import ActionSet, ClampCable, GraspCable
from domain.shapes import Mechanics
from domain.state import State
from domain.symbolic_facts import RepositionRule
from geometry import Pose
from tamp.heuristic.corresponding import CorrespondingCable, corresponding_cables
from tamp.heuristic.geometric import compute_geometric_resolution
from tamp.heuristic.memory import Context, Memory, Step, simulate
from tamp.planner import PlannerConfig


def control_law_rule(problem: Problem, config: PlannerConfig) -> RepositionRule:
    """A :data:`domain.symbolic_facts.RepositionRule` that runs paper Algorithm 5.

    For a step (grasps, moves) in which ``manipulator`` holds a grip of a neighbouring cable,
    the rule moves that manipulator by the control law until the interlinks the moves make
    taut are slack, and returns its final pose; None when the control law fails. Each call
    gets ``config.time_limit_s`` and ``config.max_iterations``.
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
        ctx = Context(
            problem,
            mech,
            config,
            random.Random(config.seed),
            time.perf_counter() + config.time_limit_s,
        )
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

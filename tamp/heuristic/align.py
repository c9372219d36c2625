"""The planner macro ``AlignReferencePoint(M, i, r)`` (paper §III-C.5, §III-D).

The grip point of cable i closest to reference r (within ``tolerances.grip_to_reference``)
is grasped in set k−1 and clamped to r's clamp in set k. A grip already held by another
manipulator is clamped by that manipulator directly (no grasp).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from domain.plan import ClampCable, GraspCable
from tamp.heuristic.memory import Context, Memory, Step


@dataclass(frozen=True, slots=True)
class Alignment:
    """A planned ``AlignReferencePoint``: its step, or None with the reason it is impossible.

    ``manipulator`` is the one that clamps; ``grip`` the grip point it uses.
    """

    step: Step | None
    cable: str
    ref: str
    manipulator: str = ""
    grip: str = ""
    reason: str = ""


def align_reference_point(
    ctx: Context, memory: Memory, manipulators: Iterable[str], cable_id: str, ref_id: str
) -> Alignment:
    """``AlignReferencePoint`` of ``ref_id`` on ``cable_id`` by the first of ``manipulators``
    (free ones) that can reach the grip and the clamp.

    Returns an :class:`Alignment` whose step is None, with a reason, when no grip point lies
    within the tolerance, every such grip is fixed, or no manipulator can reach.
    """
    problem = ctx.problem
    cable = problem.cable(cable_id)
    ref = cable.reference(ref_id)
    if ref_id in memory.state.clamped:
        return Alignment(None, cable_id, ref_id, reason=f"{ref_id} is already clamped")
    tol = problem.tolerances.grip_to_reference
    grips = sorted(
        (g for g in cable.grip_points if abs(g.s - ref.s) <= tol + 1e-12),
        key=lambda g: (abs(g.s - ref.s), g.s),
    )
    if not grips:
        return Alignment(
            None, cable_id, ref_id, reason=f"no grip point of {cable_id} within {tol:g} m"
        )
    held = {hold: m for m, hold in memory.holders().items()}
    clamp_pos = problem.clamp(ref.clamp).pose.position
    shape = memory.state.shapes[cable_id]
    free = list(manipulators)
    reason = f"no free manipulator to align {ref_id}"
    for g in grips:
        holder = held.get((cable_id, g.id))
        if holder is not None:
            if problem.manipulator(holder).can_reach(clamp_pos):
                step = Step(moves=(ClampCable(holder, cable_id, ref.clamp),))
                return Alignment(step, cable_id, ref_id, holder, g.id)
            reason = f"{holder} holds {g.id} but cannot reach clamp {ref.clamp}"
            continue
        bc = memory.state.bc_at(cable_id, g.s)
        if bc is not None:
            reason = f"{g.id} is fixed by a {bc.kind}"
            continue
        pos = shape.point(g.s)
        for m_id in free:
            man = problem.manipulator(m_id)
            if man.can_reach(pos) and man.can_reach(clamp_pos):
                step = Step(
                    grasps=(GraspCable(m_id, cable_id, g.id),),
                    moves=(ClampCable(m_id, cable_id, ref.clamp),),
                )
                return Alignment(step, cable_id, ref_id, m_id, g.id)
        if free:
            reason = f"no free manipulator reaches {g.id} and clamp {ref.clamp}"
    return Alignment(None, cable_id, ref_id, reason=reason)

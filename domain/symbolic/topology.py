"""Which grips, references and cables of a problem the symbolic domain relates.

Pure functions of the problem data (no shapes): the grips that may clamp a reference, the
grips that may be grasped, the references flanking a grip and the interlinked neighbours
of a cable. They fix the static facts ``near``, ``open`` and ``flanks`` of
:mod:`domain.symbolic.model` and which certificates are candidates.
"""

from __future__ import annotations

from domain.model import Cable, Problem, ReferencePoint


def near_grips(problem: Problem, cable: Cable, ref: ReferencePoint) -> tuple[str, ...]:
    """Ids of the grips of ``cable`` that may clamp ``ref`` (|s_g − s_r| ≤ grip_to_reference).

    A grip that coincides with the reference is the only one kept: once the reference is
    clamped such a grip is fixed by the clamp, and making it the only clamping grip lets the
    symbolic domain forbid grasping it again without conditional effects.
    """
    tol = problem.tolerances.grip_to_reference + 1e-12
    near = [g for g in cable.grip_points if abs(g.s - ref.s) <= tol]
    at = [g for g in near if abs(g.s - ref.s) < 1e-9]
    return tuple(g.id for g in (at[:1] if at else near))


def graspable_grips(cable: Cable) -> tuple[str, ...]:
    """Ids of the grips of ``cable`` that no support fixes (the others can never be grasped)."""
    return tuple(
        g.id for g in cable.grip_points if all(abs(sp.s - g.s) >= 1e-9 for sp in cable.supports)
    )


def flank_refs(problem: Problem, cable: Cable, grip_id: str) -> tuple[str, str] | None:
    """The goal references of ``cable`` nearest to grip ``grip_id`` on its left and right
    without a support in between (once both are clamped, releasing the grip moves only the
    cable between them): (left, right), one of them twice when the other side has none, or
    None when neither side has one."""
    s_g = cable.grip(grip_id).s
    goal = {g.reference for g in problem.goal if g.cable == cable.id}
    fixed = [sp.s for sp in cable.supports]
    lo = max((s for s in fixed if s < s_g), default=-1.0)
    hi = min((s for s in fixed if s > s_g), default=cable.length + 1.0)
    refs = [r for r in cable.reference_points if r.id in goal and lo < r.s < hi]
    left = max((r for r in refs if r.s < s_g), key=lambda r: r.s, default=None)
    right = min((r for r in refs if r.s > s_g), key=lambda r: r.s, default=None)
    if left is None and right is None:
        return None
    a = left if left is not None else right
    b = right if right is not None else left
    assert a is not None and b is not None
    return a.id, b.id


def neighbours(problem: Problem, cable_id: str) -> tuple[str, ...]:
    """Ids of the other cables that share an interlink with ``cable_id``, in problem order."""
    linked = {e.cable for link in problem.interlinks_of(cable_id) for e in link.ends}
    return tuple(c.id for c in problem.cables if c.id in linked and c.id != cable_id)

"""Samplers of continuous choices: reposition poses for a held grip.

Static samplers look only at the state being expanded (PDDLStream's streams on certified
inputs); repair samplers run when the oracle rejects a candidate set and look at the state
that set would have reached: they move a held cable so its taut interlinks go slack. Every
sampler is a pure function of its inputs; the search memoises their results with the
candidate they belong to.

- ``line``: poses on the straight line from the grip's pose to its clamp (hold part-way).
- ``lift``: the grip raised by fractions of the vertical play of its interlinks.
- ``partner``: the grip moved so that a taut interlink's end comes within reach of its
  partner (the neighbour held near the interlink end).
- ``control-law``: paper Algorithm 5,
  :func:`tamp.heuristic.geometric.compute_geometric_resolution`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from domain.actions import interpolate_pose
from domain.model import Problem
from domain.plan import ActionSet, RepositionManipulator
from domain.shapes import BCKind, Mechanics
from domain.state import State, interlink_status
from geometry import Pose
from tamp.heuristic.corresponding import CorrespondingCable
from tamp.heuristic.geometric import BUFFER, compute_geometric_resolution, lift_target
from tamp.heuristic.memory import Context, Memory, Step
from tamp.planning import Deadline, PlannerConfig

NEAR_TAUT = 0.5
"""An interlink at distance ≥ NEAR_TAUT · limit is one a lift should make room for."""


def free_span(state: State, cable_id: str, s: float) -> tuple[float, float]:
    """The arc-length interval around ``s`` bounded by the nearest fixed boundary conditions
    (supports and clamps) on either side, excluding one at ``s`` itself."""
    fixed = [
        bc.s for bc in state.bcs[cable_id] if bc.kind is not BCKind.GRASP and abs(bc.s - s) > 1e-9
    ]
    lo = max((x for x in fixed if x < s), default=-math.inf)
    hi = min((x for x in fixed if x > s), default=math.inf)
    return lo, hi


def influenced_links(problem: Problem, state: State, cable_id: str, s: float) -> list[str]:
    """Interlinks with an end on ``cable_id`` in the free span of a grip at ``s``: the ones
    moving that grip can move."""
    lo, hi = free_span(state, cable_id, s)
    out = []
    for link in problem.interlinks_of(cable_id):
        for end in link.ends:
            if end.cable == cable_id and lo < end.s < hi:
                out.append(link.id)
                break
    return out


def line_poses(start: Pose, clamp: Pose, fractions: Iterable[float]) -> list[Pose]:
    """Poses a fraction f of the way from ``start`` to ``clamp`` for each f (hold part-way)."""
    return [interpolate_pose(start, clamp, f) for f in fractions]


def lift_poses(
    problem: Problem,
    state: State,
    cable_id: str,
    s_grip: float,
    pose: Pose,
    fractions: Iterable[float],
) -> list[Pose]:
    """``pose`` raised by f · play for each f and each near-taut interlink the grip moves,
    where play [m] is how far the interlink's end on this cable can rise before the link is
    taut with its partner where it is now. Empty when there is no such interlink."""
    fractions = tuple(fractions)
    margin = problem.tolerances.interlink_margin
    out = []
    for link_id in influenced_links(problem, state, cable_id, s_grip):
        link = problem.interlink(link_id)
        a, b = link.ends  # the distance of domain.state.interlink_status, for this link only
        d = float(
            np.linalg.norm(state.shapes[a.cable].point(a.s) - state.shapes[b.cable].point(b.s))
        )
        limit = link.length - margin
        if d < NEAR_TAUT * limit:
            continue
        here, there = link.end_on(cable_id), link.other(cable_id)
        p = state.shapes[cable_id].point(here.s)
        t = state.shapes[there.cable].point(there.s)
        horizontal = float(np.hypot(*(t - p)[:2]))
        usable = (1 - BUFFER) * limit
        if horizontal >= usable:
            continue
        play = math.sqrt(usable**2 - horizontal**2) + float(t[2] - p[2])
        if play <= 1e-3:
            continue
        for f in fractions:
            out.append(
                Pose(pose.position + np.array([0.0, 0.0, f * play]), pose.tangent, pose.roll)
            )
    return out


def partner_pose(
    problem: Problem, reached: State, manipulator: str, links: Iterable[str]
) -> Pose | None:
    """The pose of ``manipulator``'s grip moved by the mean displacement that brings each
    taut interlink of ``links`` (ends on its cable, in state ``reached``) to (1 − BUFFER) of
    its usable length from its partner (paper §V-C's lift target); None if none moves."""
    ms = reached.manipulators[manipulator]
    assert ms.holding is not None
    cable_id = ms.holding[0]
    status = {st.id: st for st in interlink_status(problem, reached.shapes)}
    moves = []
    for link_id in links:
        link = problem.interlink(link_id)
        here, there = link.end_on(cable_id), link.other(cable_id)
        p = reached.shapes[cable_id].point(here.s)
        t = reached.shapes[there.cable].point(there.s)
        moves.append(lift_target(p, t, (1 - BUFFER) * status[link_id].limit) - p)
    if not moves:
        return None
    delta = np.mean(moves, axis=0)
    if float(np.linalg.norm(delta)) < 1e-4:
        return None
    pose = ms.pose
    return Pose(pose.position + delta, pose.tangent, pose.roll)


def control_law_set(
    problem: Problem,
    config: PlannerConfig,
    ctx_mech: Mechanics,
    deadline: Deadline,
    state: State,
    others: ActionSet,
    movers: dict[str, tuple[str, ...]],
) -> tuple[ActionSet | None, str]:
    """Paper Algorithm 5 as a sampler: ``others`` applied to ``state`` while the holding
    manipulators ``movers`` (manipulator → the taut interlinks on its cable) follow the
    control law of eq. (22). Returns the set ``others`` + the found repositions, or None
    with the control law's reason."""
    ctx = Context.create(problem, config, deadline, ctx_mech)
    ccs = []
    for m_id, links in movers.items():
        held = state.manipulators[m_id].holding
        assert held is not None
        ccs.append(CorrespondingCable(held[0], tuple(links), (), (held[1],), m_id, True))
    attempt = compute_geometric_resolution(ctx, Memory(state), Step(moves=tuple(others)), ccs)
    if attempt.memory is None:
        return None, attempt.reason
    last = attempt.memory.sets[-1]
    moves = tuple(
        a for a in last if isinstance(a, RepositionManipulator) and a.manipulator in movers
    )
    return tuple(others) + moves, ""

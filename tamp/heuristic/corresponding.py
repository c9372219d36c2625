"""Corresponding cables of a conflict (paper §V-B, Fig. 3) and the priority of eq. (14).

A corresponding cable is a cable, other than the one being clamped, attached to at least one
taut interlink. For each the planner keeps the tuple (i, k, {r}, {g}) of Algorithm 2 — the
cable, its taut interlinks, the reference points that can resolve them and the grip points
that can reposition it — and, once assigned, the manipulator M (CorrespondingCablesManip).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace

from domain.graph import adjacency
from domain.model import Problem
from domain.state import State


@dataclass(frozen=True, slots=True)
class CorrespondingCable:
    """The tuple (i, k, {r}, {g}, M) of paper Algorithms 2–5.

    ``links`` (k): ids of the taut interlinks on the cable. ``refs`` ({r}): unclamped goal
    references from the first reference left of the taut attachments to the first one right
    of them (Fig. 3a), by priority (eq. 14). ``grips`` ({g}): free grip points between the
    first slack interlinks left and right of the taut attachments (Fig. 3b), never across a
    support or clamp. ``manipulator`` (M) is '' until assigned; ``occupied`` says that M
    already held the cable.
    """

    cable: str
    links: tuple[str, ...]
    refs: tuple[str, ...]
    grips: tuple[str, ...]
    manipulator: str = ""
    occupied: bool = False

    def assigned(self, manipulator: str, occupied: bool) -> CorrespondingCable:
        return replace(self, manipulator=manipulator, occupied=occupied)


def attachment(problem: Problem, link_id: str, cable_id: str) -> float:
    """Arc length [m] at which interlink ``link_id`` is attached to ``cable_id``."""
    return problem.interlink(link_id).end_on(cable_id).s


def priority(problem: Problem, cable_id: str, links: Iterable[str], s_ref: float) -> float:
    """Paper eq. (14): f(r) = Σ over the taut interlinks k of |s_link − r| [m]; lower first."""
    return sum(abs(attachment(problem, link, cable_id) - s_ref) for link in links)


def corresponding_cables(
    problem: Problem, state: State, taut: Iterable[str], clamped_cable: str
) -> tuple[CorrespondingCable, ...]:
    """The corresponding cables of the taut interlinks ``taut`` in ``state`` (Alg. 2 line 2),
    in problem order, without manipulators assigned.

    Every cable other than ``clamped_cable`` that a taut interlink ties to another cable is
    one: a neighbour in the graph of the taut interlinks (a taut interlink with both ends on
    one cable, a self-loop, makes none). ValueError if ``taut`` names an unknown interlink.
    """
    taut = tuple(taut)
    taut_graph = adjacency(problem, taut)
    rank = {link.id: i for i, link in enumerate(problem.interlinks)}
    goal = {g.reference for g in problem.goal}
    out = []
    for cable in problem.cables:
        if cable.id == clamped_cable:
            continue
        tied = [
            link for other, ids in taut_graph[cable.id].items() if other != cable.id for link in ids
        ]
        if not tied:
            continue
        links = tuple(sorted(tied, key=rank.__getitem__))
        s_taut = [attachment(problem, link, cable.id) for link in links]
        lo, hi = min(s_taut), max(s_taut)
        ref_lo = max((r.s for r in cable.reference_points if r.s <= lo), default=0.0)
        ref_hi = min((r.s for r in cable.reference_points if r.s >= hi), default=cable.length)
        refs = sorted(
            (
                r
                for r in cable.reference_points
                if ref_lo <= r.s <= ref_hi and r.id in goal and r.id not in state.clamped
            ),
            key=lambda r: (priority(problem, cable.id, links, r.s), r.s),
        )
        slack = [
            link.end_on(cable.id).s
            for link in problem.interlinks_of(cable.id)
            if link.id not in taut
        ]
        fixed = [bc.s for bc in state.bcs[cable.id] if bc.kind != "grasp"]
        g_lo = max([s for s in slack + fixed if s < lo], default=0.0)
        g_hi = min([s for s in slack + fixed if s > hi], default=cable.length)
        held = {m.holding[1] for m in state.manipulators.values() if m.holding}
        grips = tuple(
            g.id
            for g in cable.grip_points
            if g_lo < g.s < g_hi and g.id not in held and state.bc_at(cable.id, g.s) is None
        )
        out.append(CorrespondingCable(cable.id, links, tuple(r.id for r in refs), grips))
    return tuple(out)

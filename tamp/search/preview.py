"""A cheap preview of an action set's effect on the interlinks, to order candidates.

Each cable is treated as a string between its boundary conditions: a point between two
consecutive conditions moves by the linear interpolation (in arc length) of their
displacements, a point on a hanging end moves with the condition it hangs from. Fixed and
newly grasped conditions do not move; a clamp moves the reference point from where it is to
its clamp; a reposition moves the held grip. The preview never prunes: it only decides
which candidate the oracle judges first.
"""

from __future__ import annotations

import math
from bisect import bisect_left
from collections.abc import Callable, Iterable

import numpy as np

from domain.effects import effects
from domain.model import Problem
from domain.plan import Action
from domain.shapes import BCKind
from domain.state import State

PointOf = Callable[[str, float], np.ndarray]
"""(cable id, arc length) → position (3,) [m] in the state being expanded (memoised)."""

Vec = tuple[float, float, float]
Track = tuple[list[float], list[Vec]]
"""Arc lengths of a cable's boundary conditions after a set, sorted, and their displacements."""

_ZERO: Vec = (0.0, 0.0, 0.0)


def _vec(x: np.ndarray) -> Vec:
    a, b, c = x.tolist()
    return (a, b, c)


def displacements(
    problem: Problem, state: State, actions: Iterable[Action], point: PointOf
) -> dict[str, Track]:
    """Cable id → its boundary conditions after ``actions`` with their displacements [m],
    for the cables the set moves (others are left out: nothing on them moves)."""
    moved: dict[str, dict[float, Vec]] = {}
    removed: dict[str, set[float]] = {}
    added: dict[str, set[float]] = {}
    # a clamp may be previewed after a grasp of this set (its manipulator holds nothing yet)
    for e in effects(problem, state, actions, previewed=True):
        mv = e.moves
        if e.adds is not None:
            added.setdefault(e.cable, set()).add(e.adds)
        if e.drops is not None and (mv is None or mv.kind is BCKind.CLAMP):  # released, clamped
            removed.setdefault(e.cable, set()).add(e.drops.s)
        if mv is not None:
            # a clamp moves the reference from where it is; a grip moves with its manipulator
            if mv.kind is BCKind.CLAMP:
                here = point(e.cable, mv.s)
            else:
                here = state.manipulators[e.action.manipulator].pose.position
            moved.setdefault(e.cable, {})[mv.s] = _vec(mv.end.position - here)
    out: dict[str, Track] = {}
    for cable_id, moves in moved.items():
        at: dict[float, Vec] = {}
        for bc in state.bcs[cable_id]:
            if bc.s not in removed.get(cable_id, set()):
                at[bc.s] = _ZERO
        for s in added.get(cable_id, ()):
            at[s] = _ZERO
        at.update(moves)
        ss = sorted(at)
        out[cable_id] = (ss, [at[s] for s in ss])
    return out


def predicted_shift(track: Track, s: float) -> Vec:
    """The displacement (x, y, z) [m] of the point at ``s`` of a cable with ``track``."""
    ss, ds = track
    i = bisect_left(ss, s)
    if i < len(ss) and abs(ss[i] - s) < 1e-12:
        return ds[i]
    if i == 0:
        return ds[0]
    if i == len(ss):
        return ds[-1]
    t = (s - ss[i - 1]) / (ss[i] - ss[i - 1])
    (a0, a1, a2), (b0, b1, b2) = ds[i - 1], ds[i]
    return (a0 + t * (b0 - a0), a1 + t * (b1 - a1), a2 + t * (b2 - a2))


def risk(
    problem: Problem,
    state: State,
    actions: Iterable[Action],
    point: PointOf,
) -> tuple[int, float]:
    """(interlinks predicted taut, largest predicted distance / limit) after ``actions``."""
    tracks = displacements(problem, state, actions, point)
    if not tracks:
        return 0, 0.0
    margin = problem.tolerances.interlink_margin
    taut, worst = 0, 0.0
    near = {link.id: link for c in tracks for link in problem.interlinks_of(c)}
    for link in near.values():
        a, b = link.ends
        pa, pb = _vec(point(a.cable, a.s)), _vec(point(b.cable, b.s))
        if a.cable in tracks:
            pa = _add(pa, predicted_shift(tracks[a.cable], a.s))
        if b.cable in tracks:
            pb = _add(pb, predicted_shift(tracks[b.cable], b.s))
        ratio = math.dist(pa, pb) / (link.length - margin)
        taut += ratio >= 1.0
        worst = max(worst, ratio)
    return taut, worst


def _add(p: Vec, d: Vec) -> Vec:
    return (p[0] + d[0], p[1] + d[1], p[2] + d[2])

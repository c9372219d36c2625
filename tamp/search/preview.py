"""A cheap preview of an action set's effect on the interlinks, to order candidates.

Each cable is treated as a string between its boundary conditions: a point between two
consecutive conditions moves by the linear interpolation (in arc length) of their
displacements, a point on a hanging end moves with the condition it hangs from. Fixed and
newly grasped conditions do not move; a clamp moves the reference point from where it is to
its clamp; a reposition moves the held grip. The preview never prunes: it only decides
which candidate the oracle judges first.
"""

from __future__ import annotations

from bisect import bisect_left
from collections.abc import Callable, Iterable

import numpy as np

from domain.model import Problem
from domain.plan import Action, ClampCable, GraspCable, ReleaseManipulator, RepositionManipulator
from domain.state import State

PointOf = Callable[[str, float], np.ndarray]
"""(cable id, arc length) → position (3,) [m] in the state being expanded (memoised)."""

Track = tuple[list[float], list[np.ndarray]]
"""Arc lengths of a cable's boundary conditions after a set, sorted, and their displacements."""

_ZERO = np.zeros(3)


def displacements(
    problem: Problem, state: State, actions: Iterable[Action], point: PointOf
) -> dict[str, Track]:
    """Cable id → its boundary conditions after ``actions`` with their displacements [m],
    for the cables the set moves (others are left out: nothing on them moves)."""
    moved: dict[str, dict[float, np.ndarray]] = {}
    removed: dict[str, set[float]] = {}
    added: dict[str, set[float]] = {}
    for a in actions:
        ms = state.manipulators[a.manipulator]
        if isinstance(a, GraspCable):
            added.setdefault(a.cable, set()).add(problem.cable(a.cable).grip(a.grip).s)
        elif isinstance(a, ClampCable):
            _, ref = problem.clamp_owner(a.clamp)
            if ms.holding is not None:  # else a clamp previewed after a grasp of this set
                removed.setdefault(a.cable, set()).add(problem.cable(a.cable).grip(ms.holding[1]).s)
            d = problem.clamp(a.clamp).pose.position - point(a.cable, ref.s)
            moved.setdefault(a.cable, {})[ref.s] = d
        elif isinstance(a, RepositionManipulator) and ms.holding is not None:
            s = problem.cable(ms.holding[0]).grip(ms.holding[1]).s
            moved.setdefault(ms.holding[0], {})[s] = a.pose.position - ms.pose.position
        elif isinstance(a, ReleaseManipulator) and ms.holding is not None:
            s = problem.cable(ms.holding[0]).grip(ms.holding[1]).s
            removed.setdefault(ms.holding[0], set()).add(s)
    out: dict[str, Track] = {}
    for cable_id, moves in moved.items():
        at: dict[float, np.ndarray] = {}
        for bc in state.bcs[cable_id]:
            if bc.s not in removed.get(cable_id, set()):
                at[bc.s] = _ZERO
        for s in added.get(cable_id, ()):
            at[s] = _ZERO
        at.update(moves)
        ss = sorted(at)
        out[cable_id] = (ss, [at[s] for s in ss])
    return out


def predicted_shift(track: Track, s: float) -> np.ndarray:
    """The displacement (3,) [m] of the point at ``s`` of a cable with ``track``."""
    ss, ds = track
    i = bisect_left(ss, s)
    if i < len(ss) and abs(ss[i] - s) < 1e-12:
        return ds[i]
    if i == 0:
        return ds[0]
    if i == len(ss):
        return ds[-1]
    t = (s - ss[i - 1]) / (ss[i] - ss[i - 1])
    return (1 - t) * ds[i - 1] + t * ds[i]


def risk(
    problem: Problem, state: State, actions: Iterable[Action], point: PointOf
) -> tuple[int, float]:
    """(interlinks predicted taut, largest predicted distance / limit) after ``actions``."""
    tracks = displacements(problem, state, actions, point)
    if not tracks:
        return 0, 0.0
    margin = problem.tolerances.interlink_margin
    taut, worst = 0, 0.0
    for link in problem.interlinks:
        a, b = link.ends
        if a.cable not in tracks and b.cable not in tracks:
            continue
        pa, pb = point(a.cable, a.s), point(b.cable, b.s)
        if a.cable in tracks:
            pa = pa + predicted_shift(tracks[a.cable], a.s)
        if b.cable in tracks:
            pb = pb + predicted_shift(tracks[b.cable], b.s)
        ratio = float(np.linalg.norm(pa - pb)) / (link.length - margin)
        taut += ratio >= 1.0
        worst = max(worst, ratio)
    return taut, worst

"""Layouts shared by several families: parallel cables hung in bays between supports (paper
Fig. 1), clamps placed a little above where a cable sags, interlinks sized from solved
shapes, and manipulators around the work area."""

from __future__ import annotations

import random
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from domain.goal import goal_state
from domain.state import State
from tamp.generate.builder import (
    RANGES,
    SUPPORT_Z,
    ProblemData,
    Reject,
    covering_reach,
    distance,
    link_length,
    load,
    r,
    require_goal_state,
    uniform,
)

Candidate = tuple[str, float, str, float]
"""A possible interlink: (cable a, s on a [m], cable b, s on b [m])."""


@dataclass(frozen=True, slots=True)
class Parallel:
    """Parallel cables along +x, ``spacing`` m apart in y, each hung in ``bays`` bays of
    ``arc`` m of cable over ``span`` m between supports at height :data:`SUPPORT_Z`."""

    ids: tuple[str, ...]
    ys: tuple[float, ...]
    bays: int
    arc: float
    span: float


def jittered(rng: random.Random, base: float, name: str, jitter: float) -> float:
    """``base`` times a factor in [1 - jitter, 1 + jitter], kept inside range ``name``."""
    lo, hi = RANGES[name]
    return r(min(hi, max(lo, base * rng.uniform(1.0 - jitter, 1.0 + jitter))))


def parallel_cables(
    rng: random.Random,
    data: ProblemData,
    count: int,
    bays: int,
    length: float,
    spacing: float,
    ratio: float,
    jitter: float,
) -> tuple[Parallel, dict[str, float]]:
    """Add ``count`` parallel cables of ``length`` m, ``bays`` bays each, span = ``ratio`` x
    arc; EI and w drawn once and varied by ``jitter`` per cable. Returns the layout and the
    drawn base parameters."""
    ei = uniform(rng, "bending_stiffness")
    w = uniform(rng, "weight")
    arc = length / bays
    span = r(ratio * arc)
    ids, ys = [], []
    for i in range(count):
        y = r(i * spacing)
        supports = [(b * arc, (b * span, y, SUPPORT_Z), (1, 0, 0)) for b in range(bays + 1)]
        ids.append(
            data.cable(
                length,
                jittered(rng, ei, "bending_stiffness", jitter),
                jittered(rng, w, "weight", jitter),
                supports,
            )
        )
        ys.append(y)
    layout = Parallel(tuple(ids), tuple(ys), bays, r(arc), span)
    return layout, {"bending_stiffness": ei, "weight": w}


def slots(layout: Parallel, per_bay: Sequence[int]) -> list[float]:
    """Arc lengths [m] of ``per_bay[b]`` reference slots evenly inside each bay ``b``."""
    out = []
    for b, n in enumerate(per_bay):
        out += [r(layout.arc * (b + (j + 1) / (n + 1))) for j in range(n)]
    return out


def clamp_above(
    data: ProblemData,
    layout: Parallel,
    initial: State,
    arcs: Sequence[float],
    lift: float,
    flank: float | None,
) -> None:
    """A reference on every cable at each of ``arcs``, clamped ``lift`` m above the lowest
    sag of the cables there (all clamps of one slot at one height, tangent +x), with a grip
    on it and, with ``flank``, grips ``flank`` m either side."""
    for s in arcs:
        points = np.array([initial.shapes[c].point(s) for c in layout.ids])
        x, z = float(points[:, 0].mean()), float(points[:, 2].max()) + lift
        for cid, y in zip(layout.ids, layout.ys, strict=True):
            data.reference(cid, s, (x, y, z), (1, 0, 0))
            if flank is not None:
                data.grip(cid, s - flank)
                data.grip(cid, s + flank)


def size_links(
    rng: random.Random,
    data: ProblemData,
    candidates: Sequence[Candidate],
    limit: int | None = None,
) -> int:
    """Add interlinks for ``candidates`` in order, each long enough to be slack (by
    :data:`~tamp.generate.builder.MIN_SLACK`) in the initial and in the goal state, skipping
    those that would need more than the longest interlink; at most ``limit``.

    Returns how many were added. Raises :class:`Reject` when the data do not load or the
    goal state (without interlinks) has a taut or unsolved piece.
    """
    problem, initial = load(data)
    require_goal_state(problem)
    goal = goal_state(problem)
    added = 0
    for a, sa, b, sb in candidates:
        if limit is not None and added >= limit:
            break
        length = link_length(rng, *distance((initial, goal), a, sa, b, sb))
        if length is not None:
            data.interlink(a, sa, b, sb, length)
            added += 1
    return added


def neighbour_candidates(
    rng: random.Random, layout: Parallel, arcs: Sequence[float], share: float, shift: float
) -> list[Candidate]:
    """Interlinks between neighbouring cables at ``arcs``, each kept with probability
    ``share`` (at least one), the second end ``shift`` m further along (0: equal arcs)."""
    found: list[Candidate] = []
    for a, b in zip(layout.ids, layout.ids[1:], strict=False):
        for s in arcs:
            if rng.random() < share:
                found.append((a, s, b, r(s + shift)))
    if not found and len(layout.ids) > 1:
        found.append((layout.ids[0], arcs[0], layout.ids[1], r(arcs[0] + shift)))
    return found


def manipulators_around(data: ProblemData, count: int, with_reach: bool) -> None:
    """``count`` manipulators spread along the work area, alternately on its -y and +y side
    and 0.5 m above it; with ``with_reach`` each gets a reach ball that holds every clamp
    and support with 0.5 m to spare (it limits wandering, never a needed motion)."""
    points = [np.array(k["pose"]["position"]) for k in data.clamps]
    points += [np.array(sp["pose"]["position"]) for c in data.cables for sp in c["supports"]]
    if not points:
        raise Reject("no clamp or support to place manipulators around")
    lo, hi = np.min(points, axis=0), np.max(points, axis=0)
    for i in range(count):
        x = lo[0] + (hi[0] - lo[0]) * (i + 0.5) / count
        y = lo[1] - 0.6 if i % 2 == 0 else hi[1] + 0.6
        position = (x, y, hi[2] + 0.5)
        reach = covering_reach(position, points, 0.5) if with_reach else None
        data.manipulator(position, reach)

"""The system state of paper eq. (8): boundary conditions, manipulators, shapes, interlinks F.

A :class:`State` is immutable; transitions (:mod:`domain.actions`) build new ones. Shapes
are part of the state because quasi-static motion depends on the path: the next state's
shapes are warm-started from these.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from domain.model import Problem
from domain.shapes import BC, BCKind, CableShape, Mechanics
from geometry import Pose


@dataclass(frozen=True, slots=True)
class ManipulatorState:
    """Where manipulator ``id`` is and what it holds: (cable id, grip id), or None if free."""

    id: str
    pose: Pose
    holding: tuple[str, str] | None = None


@dataclass(frozen=True, slots=True)
class State:
    """The system state S of paper eq. (8).

    ``bcs``: cable id → boundary conditions sorted by arc length (supports, clamps, grasps).
    ``manipulators``: manipulator id → :class:`ManipulatorState`.
    ``clamped``: reference id → clamp id, for every clamp in use.
    ``shapes``: cable id → :class:`CableShape`.
    """

    bcs: dict[str, tuple[BC, ...]]
    manipulators: dict[str, ManipulatorState]
    clamped: dict[str, str]
    shapes: dict[str, CableShape]

    def holder_of(self, cable_id: str, grip_id: str) -> str | None:
        """The manipulator holding grip ``grip_id`` of ``cable_id``, or None."""
        for m in self.manipulators.values():
            if m.holding == (cable_id, grip_id):
                return m.id
        return None

    def free_manipulators(self) -> list[str]:
        """Ids of the manipulators that hold nothing, in problem order."""
        return [m.id for m in self.manipulators.values() if m.holding is None]

    def bc_at(self, cable_id: str, s: float) -> BC | None:
        """The boundary condition of ``cable_id`` at arc length ``s`` (±1e-9), or None."""
        for bc in self.bcs[cable_id]:
            if abs(bc.s - s) < 1e-9:
                return bc
        return None


@dataclass(frozen=True, slots=True)
class InterlinkStatus:
    """One entry of the vector F of paper eq. (8): distance against usable length [m]."""

    id: str
    distance: float
    limit: float

    @property
    def slack(self) -> bool:
        """Paper eq. (7) with the margin of docs/format.md: distance < length − margin."""
        return self.distance < self.limit


def interlink_status(problem: Problem, shapes: dict[str, CableShape]) -> list[InterlinkStatus]:
    """Distance and limit of every interlink (the vector F of paper eq. 8), in problem order."""
    margin = problem.tolerances.interlink_margin
    ends: dict[str, list[float]] = {}
    for link in problem.interlinks:
        for end in link.ends:
            ends.setdefault(end.cable, []).append(end.s)
    # one evaluation per cable of all its interlink ends, consumed in the same order
    points = {c: iter(shapes[c].points(s)) for c, s in ends.items()}
    out = []
    for link in problem.interlinks:
        a, b = link.ends
        pa = next(points[a.cable])
        pb = next(points[b.cable])
        d = float(np.linalg.norm(pa - pb))
        out.append(InterlinkStatus(link.id, d, link.length - margin))
    return out


def with_shapes(
    problem: Problem,
    mech: Mechanics,
    bcs: dict[str, tuple[BC, ...]],
    manipulators: dict[str, ManipulatorState],
    clamped: dict[str, str],
    previous: State | None,
    *,
    cache: bool = True,
) -> State:
    """A state with every cable's shape solved for ``bcs`` (warm-started from ``previous``).

    ``cache=False`` solves without reading or writing the similarity caches: a side look
    (a motion sample) that must leave no trace on later solves."""
    shapes = {}
    for cable in problem.cables:
        if previous is not None and previous.bcs.get(cable.id) == bcs[cable.id]:
            shapes[cable.id] = previous.shapes[cable.id]  # held exactly as before: unchanged
            continue
        prev = previous.shapes.get(cable.id) if previous is not None else None
        shapes[cable.id] = mech.cable_shape(cable, bcs[cable.id], prev, cache=cache)
    return State(bcs=bcs, manipulators=manipulators, clamped=clamped, shapes=shapes)


def initial_state(problem: Problem, mech: Mechanics) -> State:
    """The initial state: every cable on its supports, every manipulator free at its pose."""
    bcs = {
        c.id: tuple(BC(sp.s, sp.pose, BCKind.SUPPORT, str(j)) for j, sp in enumerate(c.supports))
        for c in problem.cables
    }
    manipulators = {m.id: ManipulatorState(m.id, m.pose) for m in problem.manipulators}
    return with_shapes(problem, mech, bcs, manipulators, {}, None)

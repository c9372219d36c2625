"""The shared builder of generated problems: plain problem data (docs/format.md) assembled piece by
piece, the parameter ranges every family draws from, and the shape solves a family uses to
size interlinks and to check a goal state.

Every number is rounded to :data:`DIGITS` decimals when it is added, so the data that is
checked is the data that is written.
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, TypeAlias

import numpy as np

from domain.errors import InputError
from domain.goal import goal_violations
from domain.initial import check_initial_state
from domain.model import Problem
from domain.problem_io import problem_from_data
from domain.schema import PROBLEM_FORMAT
from domain.state import State

Vector: TypeAlias = Sequence[float] | np.ndarray
"""A 3-vector [m] or direction, as a list, tuple or array."""

DIGITS = 4
"""Decimals of every generated number [m, N·m², N/m]."""

RANGES: dict[str, tuple[float, float]] = {
    "length": (2.0, 6.0),
    "bending_stiffness": (0.2, 5.0),
    "weight": (0.5, 4.0),
    "interlink_length": (0.2, 0.6),
    "manipulators": (1, 4),
}
"""The documented ranges (docs/generate.md): cable length [m], EI [N·m²], weight [N/m],
interlink length [m], manipulator count. A family may draw from a sub-range."""

GJ_RATIO = 0.8
"""Torsional over bending stiffness of every generated cable (GJ = 0.8·EI)."""

MIN_SLACK = 0.04
"""Smallest slack [m] a generated interlink has in the initial and in the goal state."""

SUPPORT_Z = 1.0
"""Height [m] of the supports of the families that hang cables between supports."""


class Reject(Exception):
    """A draw that does not make a valid scenario; the caller draws again (derived seed)."""


class GenerationError(ValueError):
    """No valid scenario for the asked family, seed and options: options a family cannot
    honour, or every draw rejected (the message says why)."""


def r(x: float) -> float:
    """``x`` rounded to :data:`DIGITS` decimals, as a plain float (-0.0 becomes 0.0)."""
    return round(float(x), DIGITS) + 0.0


def vec(v: Vector) -> list[float]:
    """A rounded 3-vector as a list."""
    return [r(x) for x in v]


def uniform(rng: random.Random, name_or_range: str | tuple[float, float]) -> float:
    """A rounded uniform draw from a named range of :data:`RANGES` or from ``(lo, hi)``."""
    lo, hi = RANGES[name_or_range] if isinstance(name_or_range, str) else name_or_range
    return r(rng.uniform(lo, hi))


def drawn_or(given: int | None, rng: random.Random, lo: int, hi: int) -> int:
    """``given``, or (None) a uniform integer draw from ``lo`` … ``hi``; ``rng`` is drawn
    from only when nothing is given, so a family's draws without the option are unchanged."""
    return given if given is not None else rng.randint(lo, hi)


def pose(position: Vector, tangent: Vector) -> dict[str, list[float]]:
    """A pose mapping with rounded position and unit tangent."""
    t = np.asarray(tangent, float)
    return {"position": vec(position), "tangent": vec(t / np.linalg.norm(t))}


@dataclass
class ProblemData:
    """A problem being built: clamps, cables, manipulators, interlinks, as plain data.

    Ids follow the shipped problems: cable ``c1``; its grips ``c1g1``…, references
    ``c1r1``… and their clamps ``kc1r1``; interlinks ``l1``…; manipulators ``m1``….
    """

    name: str
    clamps: list[dict[str, Any]] = field(default_factory=list)
    cables: list[dict[str, Any]] = field(default_factory=list)
    manipulators: list[dict[str, Any]] = field(default_factory=list)
    interlinks: list[dict[str, Any]] = field(default_factory=list)
    goal: list[dict[str, str]] | None = None

    def cable(
        self,
        length: float,
        bending_stiffness: float,
        weight: float,
        supports: Sequence[tuple[float, Vector, Vector]],
    ) -> str:
        """Add a cable held by ``supports`` (s [m], position, tangent); returns its id."""
        cid = f"c{len(self.cables) + 1}"
        self.cables.append(
            {
                "id": cid,
                "length": r(length),
                "bending_stiffness": r(bending_stiffness),
                "torsional_stiffness": r(GJ_RATIO * bending_stiffness),
                "weight": r(weight),
                "grip_points": [],
                "reference_points": [],
                "supports": [{"s": r(s), "pose": pose(p, t)} for s, p, t in supports],
            }
        )
        return cid

    def _cable(self, cid: str) -> dict[str, Any]:
        return next(c for c in self.cables if c["id"] == cid)

    def taken(self, cid: str, s: float, gap: float = 0.02) -> bool:
        """True when arc length ``s`` of ``cid`` is within ``gap`` of a support or grip."""
        c = self._cable(cid)
        arcs = [sp["s"] for sp in c["supports"]] + [g["s"] for g in c["grip_points"]]
        return any(abs(a - s) < gap for a in arcs)

    def grip(self, cid: str, s: float) -> str | None:
        """Add a grip point at ``s`` unless one is there or a support is near; returns its id
        or None when none was added."""
        c = self._cable(cid)
        s = r(s)
        if not 0.0 <= s <= c["length"] or self.taken(cid, s):
            return None
        gid = f"{cid}g{len(c['grip_points']) + 1}"
        c["grip_points"].append({"id": gid, "s": s})
        return gid

    def reference(self, cid: str, s: float, position: Vector, tangent: Vector) -> str:
        """Add a reference point at ``s``, its clamp at the given pose and a grip on it;
        returns the reference id."""
        c = self._cable(cid)
        rid = f"{cid}r{len(c['reference_points']) + 1}"
        self.clamps.append({"id": f"k{rid}", "pose": pose(position, tangent)})
        c["reference_points"].append({"id": rid, "s": r(s), "clamp": f"k{rid}"})
        self.grip(cid, s)
        return rid

    def interlink(self, a: str, sa: float, b: str, sb: float, length: float) -> str:
        """Add an interlink of ``length`` m between ``a``@``sa`` and ``b``@``sb``."""
        lid = f"l{len(self.interlinks) + 1}"
        ends = [{"cable": a, "s": r(sa)}, {"cable": b, "s": r(sb)}]
        self.interlinks.append({"id": lid, "between": ends, "length": r(length)})
        return lid

    def manipulator(
        self, position: Sequence[float], reach: tuple[Sequence[float], float] | None = None
    ) -> str:
        """Add a manipulator at ``position`` (tangent +x), optionally with a reach ball."""
        mid = f"m{len(self.manipulators) + 1}"
        item: dict[str, Any] = {"id": mid, "pose": pose(position, (1.0, 0.0, 0.0))}
        if reach is not None:
            item["reach"] = {"center": vec(reach[0]), "radius": r(reach[1])}
        self.manipulators.append(item)
        return mid

    def data(self, metadata: dict[str, Any] | None = None) -> dict[str, Any]:
        """The problem file's mapping, in the order of the shipped files."""
        out: dict[str, Any] = {"format": PROBLEM_FORMAT, "name": self.name}
        out["clamps"] = self.clamps
        out["cables"] = [
            {k: v for k, v in c.items() if v != [] or k == "supports"} for c in self.cables
        ]
        out["manipulators"] = self.manipulators
        out["interlinks"] = self.interlinks
        if self.goal is not None:
            out["goal"] = self.goal
        if metadata is not None:
            out["metadata"] = metadata
        return out


def load(data: ProblemData | dict[str, Any]) -> tuple[Problem, State]:
    """The problem of ``data`` and its initial state (the checks of ``load_problem``).

    Raises :class:`Reject` with the loader's message when a rule of docs/format.md fails.
    """
    if isinstance(data, ProblemData):
        data = data.data()
    try:
        problem = problem_from_data(data, f"<generated {data['name']}>")
        return problem, check_initial_state(problem)
    except InputError as exc:
        raise Reject(str(exc)) from None


def require_goal_state(problem: Problem) -> None:
    """Raise :class:`Reject` naming the first violation of the goal state, if any."""
    found = goal_violations(problem)
    if found:
        raise Reject(f"goal state: {found[0].message}")


def link_length(rng: random.Random, *distances: float) -> float | None:
    """An interlink length drawn from its range, raised to keep :data:`MIN_SLACK` over every
    distance [m] it must span; None when that exceeds the range."""
    lo, hi = RANGES["interlink_length"]
    need = max(distances) + MIN_SLACK
    if need > hi:
        return None
    return r(max(rng.uniform(lo, hi), need + rng.uniform(0.0, 0.05)))


def distance(states: Sequence[State], a: str, sa: float, b: str, sb: float) -> list[float]:
    """The distance [m] of ``a``@``sa`` and ``b``@``sb`` in each of ``states``."""
    return [float(np.linalg.norm(st.shapes[a].point(sa) - st.shapes[b].point(sb))) for st in states]


def covering_reach(
    position: Sequence[float], points: Sequence[np.ndarray], margin: float
) -> tuple[list[float], float]:
    """A reach ball centred at ``position`` that holds every one of ``points`` with
    ``margin`` m to spare: (centre, radius)."""
    centre = np.asarray(position, float)
    radius = max((float(np.linalg.norm(p - centre)) for p in points), default=0.0) + margin
    return vec(centre), r(math.ceil(radius * 10) / 10)

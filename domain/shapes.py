"""Whole-cable shapes from per-segment solves (SPEC §1, paper §IV): the geometric oracle.

A cable with boundary conditions at arc lengths s_1 < … < s_k is cut into clamped–clamped
segments [s_i, s_{i+1}] and the two hanging ends [0, s_1] and [s_k, L]. Each piece is solved
by :mod:`geometry`, warm-started from the same piece of the previous state so that
quasi-static motion follows one branch of equilibria; a piece whose boundary poses did not
change is not solved again (memo keyed on the exact poses).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from domain.model import Cable, Problem
from geometry import Pose, Shape, ShapeCache, solve_hanging, solve_segment

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class BC:
    """A boundary condition: the cable's pose is fixed at arc length ``s``.

    ``kind`` is 'support', 'clamp' or 'grasp'; ``owner`` the support index, clamp id or
    manipulator id.
    """

    s: float
    pose: Pose
    kind: str
    owner: str


@dataclass(frozen=True, slots=True)
class Piece:
    """Cable arc lengths [a, b] covered by ``shape`` (None when no shape could be solved).

    Cable arc length s maps to shape arc length ``offset + (s - a)``, or ``offset + (b - s)``
    when ``reversed`` (the hanging end before the first BC is solved from that BC backwards).
    ``taut`` marks a clamped–clamped piece that violates the taut rule; ``chord`` is its
    end-to-end distance [m]. Without a shape, positions are the straight chord (for pictures).
    """

    a: float
    b: float
    shape: Shape | None
    start: Pose
    end: Pose | None
    offset: float = 0.0
    reversed: bool = False
    taut: bool = False
    chord: float = 0.0
    reason: str = ""

    @property
    def is_full(self) -> bool:
        """True when the piece is its shape's whole arc (usable as a warm start)."""
        return (
            self.shape is not None
            and self.offset == 0.0
            and (abs(self.shape.rod.length - (self.b - self.a)) < 1e-12)
        )

    def local(self, s: np.ndarray) -> np.ndarray:
        return self.offset + ((self.b - s) if self.reversed else (s - self.a))

    def points(self, s: np.ndarray) -> np.ndarray:
        """Positions (n, 3) [m] at cable arc lengths ``s`` (n,) within [a, b]."""
        if self.shape is not None:
            return np.asarray(self.shape.points(self.local(s)), float).reshape(-1, 3)
        end = self.end.position if self.end is not None else self.start.position
        frac = (s - self.a) / max(self.b - self.a, 1e-12)
        return self.start.position + np.outer(frac, end - self.start.position)

    def pose(self, s: float) -> Pose:
        """The pose of the cable at arc length ``s``, tangent towards increasing s."""
        if self.shape is None:
            end = (
                self.end.position
                if self.end is not None
                else self.start.position + self.start.tangent
            )
            chord = end - self.start.position
            if np.linalg.norm(chord) < 1e-12:  # coincident BCs: no chord direction to use
                chord = self.start.tangent
            return Pose(self.points(np.array([s]))[0], chord)
        p = self.shape.pose(float(self.local(np.array([s]))[0]))
        return p.reversed() if self.reversed else p


@dataclass(frozen=True, slots=True)
class CableShape:
    """The shape of one cable: its pieces in order of arc length."""

    cable: str
    length: float
    pieces: tuple[Piece, ...]

    def piece_at(self, s: float) -> Piece:
        for p in self.pieces:
            if s <= p.b + 1e-12:
                return p
        return self.pieces[-1]

    def points(self, s: np.ndarray | list[float] | float) -> np.ndarray:
        """Positions (n, 3) [m] at cable arc lengths ``s`` (n,) in [0, L]."""
        arr = np.atleast_1d(np.asarray(s, float))
        out = np.empty((arr.size, 3))
        for i, si in enumerate(arr):
            out[i] = self.piece_at(float(si)).points(np.array([si]))[0]
        return out

    def point(self, s: float) -> np.ndarray:
        """The position (3,) [m] at arc length ``s``."""
        return self.points([s])[0]

    def pose(self, s: float) -> Pose:
        """The pose at arc length ``s`` (tangent towards increasing s)."""
        return self.piece_at(s).pose(s)

    def polyline(self, spacing: float = 0.05) -> np.ndarray:
        """Points (n, 3) sampled every ~``spacing`` m, for pictures and distances."""
        n = max(int(np.ceil(self.length / spacing)) + 1, 2)
        return self.points(np.linspace(0.0, self.length, n))


@dataclass
class Mechanics:
    """Solves cable shapes for one problem, with memo, similarity cache and counters.

    Mutable on purpose: it is the cache of a planning or validation run. ``solves`` counts
    calls into the geometry solvers, ``memo_hits`` pieces reused unchanged.
    """

    problem: Problem
    cache: ShapeCache = field(default_factory=ShapeCache)
    solves: int = 0
    memo_hits: int = 0
    _memo: dict[tuple[object, ...], Piece] = field(default_factory=dict)

    def cable_shape(
        self, cable: Cable, bcs: tuple[BC, ...], previous: CableShape | None = None
    ) -> CableShape:
        """The shape of ``cable`` held by ``bcs`` (sorted by s, at least one).

        ``previous`` supplies warm starts for pieces with the same arc-length interval.
        """
        guesses = {}
        if previous is not None:
            guesses = {(p.a, p.b): p.shape for p in previous.pieces if p.is_full}
        pieces = []
        first = bcs[0]
        if first.s > 0.0:
            pieces.append(self._hanging(cable, 0.0, first.s, first.pose, True, guesses))
        for left, right in zip(bcs, bcs[1:], strict=False):
            pieces.append(self._segment(cable, left, right, guesses))
        last = bcs[-1]
        if last.s < cable.length:
            pieces.append(self._hanging(cable, last.s, cable.length, last.pose, False, guesses))
        return CableShape(cable.id, cable.length, tuple(pieces))

    def _segment(
        self, cable: Cable, left: BC, right: BC, guesses: dict[tuple[float, float], Shape | None]
    ) -> Piece:
        key = ("seg", cable.id, left.s, right.s, _pose_key(left.pose), _pose_key(right.pose))
        hit = self._memo.get(key)
        if hit is not None:
            self.memo_hits += 1
            return hit
        arc = right.s - left.s
        chord = float(np.linalg.norm(right.pose.position - left.pose.position))
        ratio = self.problem.tolerances.taut_ratio
        shape = None
        reason = ""
        if chord >= ratio * arc:
            reason = f"chord {chord:.3f} m >= {ratio} x arc {arc:.3f} m"
        else:
            self.solves += 1
            shape = solve_segment(
                left.pose,
                right.pose,
                cable.rod(arc),
                guesses.get((left.s, right.s)),
                cache=self.cache,
            )
            if not shape.success:
                reason = f"{shape.reason}: {shape.message}" if shape.message else shape.reason
                log.debug("segment %s [%.3f, %.3f] failed: %s", cable.id, left.s, right.s, reason)
                shape = None
        piece = Piece(
            left.s,
            right.s,
            shape,
            left.pose,
            right.pose,
            taut=shape is None,
            chord=chord,
            reason=reason,
        )
        self._memo[key] = piece
        return piece

    def _hanging(
        self,
        cable: Cable,
        a: float,
        b: float,
        pose: Pose,
        backwards: bool,
        guesses: dict[tuple[float, float], Shape | None],
    ) -> Piece:
        key = ("hang", cable.id, a, b, backwards, _pose_key(pose))
        hit = self._memo.get(key)
        if hit is not None:
            self.memo_hits += 1
            return hit
        self.solves += 1
        start = pose.reversed() if backwards else pose
        solved = solve_hanging(start, cable.rod(b - a), guesses.get((a, b)), cache=self.cache)
        shape: Shape | None = solved
        reason = ""
        if not solved.success:
            reason = f"{solved.reason}: {solved.message}" if solved.message else solved.reason
            shape = None
        piece = Piece(
            a, b, shape, start, None, reversed=backwards, taut=shape is None, reason=reason
        )
        self._memo[key] = piece
        return piece


def _pose_key(pose: Pose) -> tuple[float, ...]:
    return (*map(float, pose.position), *map(float, pose.tangent), float(pose.roll))

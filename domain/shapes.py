"""Whole-cable shapes from per-segment solves (docs/format.md, paper §IV): the geometric oracle.

A cable with boundary conditions at arc lengths s_1 < … < s_k is cut into clamped–clamped
segments [s_i, s_{i+1}] and the two hanging ends [0, s_1] and [s_k, L]. Each piece is solved
by :mod:`geometry`, warm-started from the same piece of the previous state so that
quasi-static motion follows one branch of equilibria; a piece whose boundary poses did not
change is not solved again (a bounded LRU memo keyed on the exact poses, :data:`MEMO_SIZE`).
"""

from __future__ import annotations

import enum
import logging
from collections import OrderedDict
from dataclasses import dataclass, field, replace

import numpy as np

from domain.model import Cable, Problem
from geometry import Pose, Shape, ShapeCache, ShapeReason, solve_hanging, solve_segment

log = logging.getLogger(__name__)

MEMO_SIZE = 50_000
"""Default bound of a :class:`Mechanics` memo, in pieces (least recently used go first):
a few hundred bytes of key and piece each plus the shapes they hold (about 30 kB for a
3D segment), so a long suite stays within a few hundred MB however many states it visits."""

_MemoKey = tuple[object, ...]


class BCKind(enum.StrEnum):
    """What fixes a cable's pose at a boundary condition (a string enum: it is written and
    compared as its value)."""

    SUPPORT = "support"
    CLAMP = "clamp"
    GRASP = "grasp"


@dataclass(frozen=True, slots=True)
class BC:
    """A boundary condition: the cable's pose is fixed at arc length ``s``.

    ``kind`` is a :class:`BCKind`; ``owner`` the support index, clamp id or manipulator id.
    """

    s: float
    pose: Pose
    kind: BCKind
    owner: str


@dataclass(frozen=True, slots=True)
class Piece:
    """Cable arc lengths [a, b] covered by ``shape`` (None when no shape could be solved).

    Cable arc length s maps to shape arc length ``origin + s``, or ``origin - s`` when
    ``reversed`` (the hanging end before the first BC is solved from that BC backwards). A
    piece may cover only part of its shape: after a grasp splits a piece, both halves are
    restrictions of the shape they were cut from (the shape does not change, docs/format.md).
    ``taut`` marks a piece that breaks the taut rule of docs/format.md, which holds in two cases
    told apart by ``no_equilibrium``: False, the chord is too long (a physical verdict);
    True, the solver found no equilibrium (a numerical failure, ``reason`` says which).
    ``chord`` is the end-to-end distance [m] of a clamped–clamped piece. Without a shape,
    positions are the straight chord (for pictures).
    """

    a: float
    b: float
    shape: Shape | None
    start: Pose
    end: Pose | None
    origin: float | None = None
    reversed: bool = False
    taut: bool = False
    chord: float = 0.0
    reason: str = ""
    no_equilibrium: bool = False

    @property
    def zero(self) -> float:
        """The shape arc length of the piece's own start (``origin`` defaults to a full piece)."""
        if self.origin is not None:
            return self.origin
        return self.b if self.reversed else -self.a

    @property
    def is_full(self) -> bool:
        """True when the piece is its shape's whole arc (usable as a warm start)."""
        if self.shape is None or abs(self.shape.rod.length - (self.b - self.a)) > 1e-12:
            return False
        return abs(self.local(np.array([self.b if self.reversed else self.a]))[0]) < 1e-12

    def local(self, s: np.ndarray) -> np.ndarray:
        """Shape arc lengths of cable arc lengths ``s``."""
        return self.zero - s if self.reversed else self.zero + s

    def restricted(self, a: float, b: float, start: Pose, end: Pose | None) -> Piece:
        """The part [a, b] of this piece (same shape), held by ``start`` and ``end``."""
        chord = 0.0 if end is None else float(np.linalg.norm(end.position - start.position))
        return Piece(a, b, self.shape, start, end, self.zero, self.reversed, chord=chord)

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
        """Positions (n, 3) [m] at cable arc lengths ``s`` (n,) in [0, L]; each piece
        evaluates all of its arc lengths in one call (the piece of ``s`` is
        :meth:`piece_at`'s)."""
        arr = np.atleast_1d(np.asarray(s, float)).ravel()
        if len(self.pieces) == 1:
            return self.pieces[0].points(arr)
        ends = np.array([p.b + 1e-12 for p in self.pieces])
        which = np.minimum(np.searchsorted(ends, arr, side="left"), len(self.pieces) - 1)
        out = np.empty((arr.size, 3))
        for k in np.unique(which):
            mask = which == k
            out[mask] = self.pieces[k].points(arr[mask])
        return out

    def point(self, s: float) -> np.ndarray:
        """The position (3,) [m] at arc length ``s``."""
        return self.points([s])[0]

    def pose(self, s: float) -> Pose:
        """The pose at arc length ``s`` (tangent towards increasing s)."""
        return self.piece_at(s).pose(s)


@dataclass
class Mechanics:
    """Solves cable shapes for one problem, with memo, similarity cache and counters.

    Mutable on purpose: it is the cache of a planning or validation run. ``solves`` counts
    calls into the geometry solvers (``cable_solves`` per cable id), ``memo_hits`` pieces
    reused without a solve, ``memo_evictions`` memo entries dropped to keep at most
    ``memo_size`` (an int >= 1, default :data:`MEMO_SIZE`; least recently used first).
    :meth:`stats` reports them.

    Which equilibrium a cable is in depends on how it got there, so reuse is history-aware:
    a piece whose end poses did not change since the previous state is kept; a piece inside
    a previous piece whose poses at both ends are unchanged (a grasp split it) is the
    restriction of that shape; anything else is solved warm from the previous piece on the
    same interval, memoised on the end poses *and* that warm start.
    """

    problem: Problem
    solves: int = 0
    memo_hits: int = 0
    memo_size: int = MEMO_SIZE
    memo_evictions: int = 0
    cable_solves: dict[str, int] = field(default_factory=dict)
    _memo: OrderedDict[_MemoKey, tuple[Piece, Shape | None]] = field(default_factory=OrderedDict)
    _networks: dict[str, int] = field(default_factory=dict)
    _caches: dict[int, ShapeCache] = field(default_factory=dict)

    def network_of(self, cable_id: str) -> int:
        """The index of the interlink network (:func:`domain.graph.components`, file order)
        of cable ``cable_id`` of this problem; KeyError for an unknown cable."""
        if not self._networks:
            from domain.graph import components

            for k, part in enumerate(components(self.problem)):
                self._networks.update(dict.fromkeys(part, k))
        return self._networks[cable_id]

    def cache_of(self, cable_id: str) -> ShapeCache:
        """The similarity cache of the interlink network of ``cable_id``: one per network,
        so that a cable's shapes never depend on what cables of another network solved
        (the cache's warm starts come from any earlier solve in the cache), and a network
        replays the same inside a problem as alone (:mod:`tamp.decompose`)."""
        k = self.network_of(cable_id)
        cache = self._caches.get(k)
        if cache is None:
            cache = self._caches[k] = ShapeCache()
        return cache

    def __post_init__(self) -> None:
        if isinstance(self.memo_size, bool) or not isinstance(self.memo_size, int):
            raise TypeError(f"memo_size must be an int, got {type(self.memo_size).__name__}")
        if self.memo_size < 1:
            raise ValueError(f"memo_size must be >= 1, got {self.memo_size}")

    def stats(self) -> dict[str, int]:
        """Counters of the run: ``shape_solves``, ``shape_memo_hits``, ``shape_memo_size``
        (entries now), ``shape_memo_evictions`` and the similarity cache's ``similarity_hits``,
        ``similarity_misses`` and ``similarity_warm_starts``."""
        cache = {"hits": 0, "misses": 0, "warm_starts": 0}
        for each in self._caches.values():
            for name, value in each.stats().items():
                if name in cache:
                    cache[name] += value
        return {
            "shape_solves": self.solves,
            "shape_memo_hits": self.memo_hits,
            "shape_memo_size": len(self._memo),
            "shape_memo_evictions": self.memo_evictions,
            "similarity_hits": cache["hits"],
            "similarity_misses": cache["misses"],
            "similarity_warm_starts": cache["warm_starts"],
        }

    def _count_solve(self, cable: str) -> None:
        self.solves += 1
        self.cable_solves[cable] = self.cable_solves.get(cable, 0) + 1

    def _recall(self, key: _MemoKey) -> Piece | None:
        hit = self._memo.get(key)
        if hit is None:
            return None
        self._memo.move_to_end(key)
        self.memo_hits += 1
        return hit[0]

    def _remember(self, key: _MemoKey, piece: Piece, guess: Shape | None) -> None:
        # the guess is kept alive with the entry so that its id in the key stays unique
        self._memo[key] = (piece, guess)
        while len(self._memo) > self.memo_size:
            self._memo.popitem(last=False)
            self.memo_evictions += 1

    def cable_shape(
        self,
        cable: Cable,
        bcs: tuple[BC, ...],
        previous: CableShape | None = None,
        *,
        cache: bool = True,
    ) -> CableShape:
        """The shape of ``cable`` held by ``bcs`` (sorted by s, at least one).

        ``previous`` is the cable's shape in the state this one follows from. With
        ``cache=False`` the similarity cache is neither read nor written (the shape memo
        is: it is exact), so the solve leaves no trace on later ones.
        """
        old = previous.pieces if previous is not None else ()
        spans: list[tuple[float, float, Pose, Pose | None, bool]] = []
        if bcs[0].s > 0.0:
            spans.append((0.0, bcs[0].s, bcs[0].pose, None, True))
        spans += [(u.s, v.s, u.pose, v.pose, False) for u, v in zip(bcs, bcs[1:], strict=False)]
        if bcs[-1].s < cable.length:
            spans.append((bcs[-1].s, cable.length, bcs[-1].pose, None, False))
        pieces = []
        full: dict[tuple[float, float], Shape | None] | None = None
        for a, b, left, right, backwards in spans:
            piece = self._reuse(old, a, b, left, right, backwards)
            if piece is None:
                if full is None:
                    full = {(p.a, p.b): p.shape for p in old if p.is_full}
                guess = full.get((a, b))
                similar = self.cache_of(cable.id) if cache else None
                if right is not None:
                    piece = self._segment(cable, a, b, left, right, guess, similar)
                else:
                    piece = self._hanging(cable, a, b, left, backwards, guess, similar)
            pieces.append(piece)
        return CableShape(cable.id, cable.length, tuple(pieces))

    def _reuse(
        self,
        old: tuple[Piece, ...],
        a: float,
        b: float,
        left: Pose,
        right: Pose | None,
        backwards: bool,
    ) -> Piece | None:
        """The previous piece on [a, b], or the restriction of one covering it, when its poses
        at the held ends are unchanged (any sub-arc of an equilibrium is one); else None.

        For a segment (``right`` set) ``left``/``right`` are the poses at a and b; for a
        hanging span ``left`` is the pose of its one BC (at b when ``backwards``, else at a),
        and the covering piece must hang free at the same end."""
        for p in old:
            if p.shape is None or p.a > a + 1e-12 or p.b < b - 1e-12:
                continue
            if right is None and not (p.end is None and p.reversed == backwards):
                continue
            start = left.reversed() if backwards else left
            if p.a == a and p.b == b and (p.end is None) == (right is None):
                # same interval and kind: the stored BC poses tell, no shape evaluation needed
                if _same_pose(p.start, start) and (
                    p.end is None or right is None or _same_pose(p.end, right)
                ):
                    self.memo_hits += 1
                    return p
                continue
            held = [(b, left)] if backwards else [(a, left)]
            if right is not None:
                held.append((b, right))
            if not all(_same_pose(p.pose(s), pose) for s, pose in held):
                continue
            self.memo_hits += 1
            piece = p.restricted(a, b, start, right)
            ratio = self.problem.tolerances.taut_ratio
            if right is not None and piece.chord >= ratio * (b - a):
                reason = f"chord {piece.chord:.3f} m >= {ratio} x arc {b - a:.3f} m"
                piece = replace(piece, taut=True, reason=reason)
            return piece
        return None

    def _segment(
        self,
        cable: Cable,
        a: float,
        b: float,
        left: Pose,
        right: Pose,
        guess: Shape | None,
        similar: ShapeCache | None,
    ) -> Piece:
        key = ("seg", cable.id, a, b, _pose_key(left), _pose_key(right), id(guess))
        hit = self._recall(key)
        if hit is not None:
            return hit
        chord = float(np.linalg.norm(right.position - left.position))
        ratio = self.problem.tolerances.taut_ratio
        shape = None
        reason = ""
        failed = False
        if chord >= ratio * (b - a):
            reason = f"chord {chord:.3f} m >= {ratio} x arc {b - a:.3f} m"
        else:
            self._count_solve(cable.id)
            solved = solve_segment(left, right, cable.rod(b - a), guess, cache=similar)
            if solved.success:
                shape = solved
            else:
                reason = _failure(solved)
                failed = solved.reason is not ShapeReason.TAUT
                log.debug("segment %s [%.3f, %.3f] failed: %s", cable.id, a, b, reason)
        piece = Piece(
            a,
            b,
            shape,
            left,
            right,
            taut=shape is None,
            chord=chord,
            reason=reason,
            no_equilibrium=failed,
        )
        self._remember(key, piece, guess)
        return piece

    def _hanging(
        self,
        cable: Cable,
        a: float,
        b: float,
        pose: Pose,
        backwards: bool,
        guess: Shape | None,
        similar: ShapeCache | None,
    ) -> Piece:
        key = ("hang", cable.id, a, b, backwards, _pose_key(pose), id(guess))
        hit = self._recall(key)
        if hit is not None:
            return hit
        self._count_solve(cable.id)
        start = pose.reversed() if backwards else pose
        solved = solve_hanging(start, cable.rod(b - a), guess, cache=similar)
        shape: Shape | None = solved
        reason = ""
        if not solved.success:
            reason = _failure(solved)
            shape = None
            log.debug("hanging end %s [%.3f, %.3f] failed: %s", cable.id, a, b, reason)
        piece = Piece(
            a,
            b,
            shape,
            start,
            None,
            reversed=backwards,
            taut=shape is None,
            reason=reason,
            no_equilibrium=shape is None,
        )
        self._remember(key, piece, guess)
        return piece


def _failure(shape: Shape) -> str:
    """Why a solve failed, in words: its reason and message (the message alone for 'no
    equilibrium', which the violation already says)."""
    if shape.reason is ShapeReason.NO_EQUILIBRIUM and shape.message:
        return shape.message
    return f"{shape.reason}: {shape.message}" if shape.message else shape.reason


def _same_pose(p: Pose, q: Pose, tol: float = 1e-9) -> bool:
    """Equal position (within ``tol`` m) and material frame (within 1e-7; rolls are compared
    through the frames). Scalar comparisons first: this is the hottest call of a replay."""
    a, b = p.position, q.position
    if abs(a[0] - b[0]) > tol or abs(a[1] - b[1]) > tol or abs(a[2] - b[2]) > tol:
        return False
    return bool(np.abs(p.frame - q.frame).max() <= 1e-7)


def _pose_key(pose: Pose) -> tuple[float, ...]:
    return (*map(float, pose.position), *map(float, pose.tangent), float(pose.roll))

"""Memo and warm-start cache of shape solutions in non-dimensional form (docs/format.md).

A solution of the canonical problem (:mod:`geometry.canonical`) serves every problem with
the same invariants: translated, rotated about gravity, or scaled in length with
Π = wL³/EI and GJ/EI kept (paper §IV properties 1–3, corrected; docs/similarity.md).
The cache answers an identical request from memory (a *hit*) and otherwise offers the
nearest stored solution of the same coarse cell as a warm start.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from geometry.arguments import integer, real_number
from geometry.canonical import Canonical, CanonicalSolution

if TYPE_CHECKING:
    from geometry.shape import Shape

EXACT = 1e-9
"""Quantum of the exact key (canonical poses in units of L, quaternion components)."""


@dataclass(frozen=True, slots=True)
class CacheKey:
    """Exact and coarse keys of one canonical request."""

    exact: tuple[Any, ...]
    coarse: tuple[Any, ...]


@dataclass(frozen=True, slots=True, eq=False)
class _Entry:
    solution: CanonicalSolution
    cold: bool


def _sign_fixed(q: np.ndarray) -> list[float]:
    """The components of quaternion ``q`` with the sign making the first one that is not
    ~0 positive (``q`` and ``−q`` are one rotation)."""
    values = q.tolist()
    lead = next((v for v in values if abs(v) > 1e-6), values[0])
    return values if lead > 0 else [-v for v in values]


def _quantise(values: list[float], quanta: list[float]) -> tuple[int, ...]:
    """The rounded multiples of ``quanta`` as one hashable value (ties to even, as
    ``numpy.round``)."""
    return tuple([round(v / q) for v, q in zip(values, quanta, strict=True)])


class ShapeCache:
    """Solutions by non-dimensional key; counts ``hits``, ``misses``, ``solves`` and
    ``warm_starts`` (misses served a stored neighbour as initial guess).

    ``max_entries`` bounds memory (least recently used entries go first); ``resolution``
    is the coarse cell size of the warm-start lookup (units of L and of quaternion
    components). Thread-safe. ``max_entries`` must be an int >= 1 and ``resolution`` a
    finite number > 0 (``ArgumentTypeError`` / ``ValueError`` otherwise).
    """

    def __init__(self, max_entries: int = 4096, resolution: float = 0.05) -> None:
        max_entries = integer(max_entries, "max_entries", 1, 2**40)
        resolution = real_number(resolution, "resolution")
        if not resolution > 0:
            raise ValueError(f"resolution must be > 0, got {resolution}")
        self.max_entries = max_entries
        self.resolution = resolution
        self._memo: OrderedDict[tuple[Any, ...], _Entry] = OrderedDict()
        self._cells: dict[tuple[Any, ...], tuple[Any, ...]] = {}
        self._lock = threading.Lock()
        self.hits = 0
        self.misses = 0
        self.solves = 0
        self.warm_starts = 0

    def __len__(self) -> int:
        return len(self._memo)

    def stats(self) -> dict[str, int]:
        """Counters as a dict: hits, misses, solves, warm_starts, entries."""
        return {
            "hits": self.hits,
            "misses": self.misses,
            "solves": self.solves,
            "warm_starts": self.warm_starts,
            "entries": len(self._memo),
        }

    def key(self, kind: str, can: Canonical, planar: bool, options: object) -> CacheKey:
        """Key of a canonical request; ``options`` (a frozen SolverOptions) is part of it."""
        vec = _sign_fixed(can.q0)
        if can.q1 is not None and can.chord is not None:
            vec += _sign_fixed(can.q1) + can.chord.tolist()
        vec += [math.log(max(can.pi_g, 1e-300)), float(can.gamma)]
        coarse = [self.resolution] * (len(vec) - 2) + [4 * self.resolution] * 2
        head = (kind, planar, options)
        exact = _quantise(vec, [EXACT] * len(vec))
        return CacheKey(head + (exact,), head + (_quantise(vec, coarse),))

    def lookup(
        self, key: CacheKey, guess: Shape | None, to_shape: Callable[[CanonicalSolution], Shape]
    ) -> Shape | None:
        """The memoised shape for ``key`` if it is on the requested branch: a cold-solved
        entry for a request without guess, an entry close to ``guess`` otherwise."""
        with self._lock:
            entry = self._memo.get(key.exact)
            if entry is not None:
                self._memo.move_to_end(key.exact)
        if entry is not None:
            shape = to_shape(entry.solution)
            if (guess is None and entry.cold) or (guess is not None and _close(shape, guess)):
                with self._lock:
                    self.hits += 1
                return shape
        with self._lock:
            self.misses += 1
        return None

    def neighbour(
        self, key: CacheKey, to_shape: Callable[[CanonicalSolution], Shape]
    ) -> Shape | None:
        """A stored solution of the same coarse cell, mapped to the request, or None."""
        with self._lock:
            exact = self._cells.get(key.coarse)
            entry = None if exact is None else self._memo.get(exact)
            if entry is None or not entry.solution.converged:
                return None
            self.warm_starts += 1
        return to_shape(entry.solution)

    def store(self, key: CacheKey, solution: CanonicalSolution, cold: bool) -> None:
        """Record a solver run; converged solutions are kept."""
        with self._lock:
            self.solves += 1
            if not solution.converged:
                return
            self._memo[key.exact] = _Entry(solution, cold)
            self._memo.move_to_end(key.exact)
            self._cells[key.coarse] = key.exact
            while len(self._memo) > self.max_entries:
                old, _ = self._memo.popitem(last=False)
                self._cells = {c: e for c, e in self._cells.items() if e != old}


def _close(shape: Shape, guess: Shape) -> bool:
    """Same branch: node positions within 0.1·L and twist within π/2 of the guess's."""
    s = np.clip(shape.nodes / shape.rod.length * guess.rod.length, 0, guess.rod.length)
    scale = guess.rod.length / shape.rod.length
    dev = np.max(
        np.linalg.norm(
            guess.points(s)
            - guess.start.position
            - scale * (shape.node_positions - shape.start.position),
            axis=1,
        )
    )
    return bool(dev <= 0.1 * guess.rod.length)

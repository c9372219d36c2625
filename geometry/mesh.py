"""Arc-length meshes and the trapezoidal quadrature of the discrete rod.

Every solver works on the non-dimensional rod ``σ/L = s ∈ [0, 1]``. Nodes are graded
smoothly towards clamped ends, where the bending boundary layer of a heavy cable lives
(its width is ``L·Π^(-1/2)``). The grading map is smooth, so the trapezoidal / midpoint
discretisation stays second-order accurate in ``1/N``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from geometry.rotations import Array


@dataclass(frozen=True, slots=True, eq=False)
class Mesh:
    """Nodes ``s`` ``(N+1,)`` on [0, 1] and the weights of the discrete rod.

    ``h`` ``(N,)`` segment lengths; ``b`` ``(N+1,)`` trapezoidal weights so that the chord is
    ``Σ b_j t_j``; ``gravity`` ``(N+1,)`` weights so that ``∫ z ds = Σ gravity_j t_z,j``
    (with the start height as origin); ``cumulative`` ``(N+1, N+1)`` maps node tangents to node
    positions, ``x_i = Σ_j cumulative[i, j] t_j``.
    """

    s: Array
    h: Array
    b: Array
    gravity: Array
    cumulative: Array

    @property
    def n_segments(self) -> int:
        return int(self.h.size)


def _grading(xi: Array, grading: float, clamped_end: bool) -> Array:
    if clamped_end:
        return xi - grading * np.sin(2 * np.pi * xi) / (2 * np.pi)
    return xi - grading * np.sin(np.pi * xi) / np.pi


@lru_cache(maxsize=64)
def make_mesh(n_segments: int, grading: float = 0.5, clamped_end: bool = True) -> Mesh:
    """Graded mesh of ``n_segments`` segments on [0, 1].

    The local spacing is ``(1 - grading)/N`` at a clamped end and ``(1 + grading)/N`` in the
    middle; ``clamped_end=False`` grades the start only (for a free end at ``s = 1``).
    Cached per arguments; the arrays are read-only.
    """
    if n_segments < 2:
        raise ValueError(f"n_segments must be >= 2, got {n_segments}")
    if not 0.0 <= grading < 1.0:
        raise ValueError(f"grading must be in [0, 1), got {grading}")
    s = _grading(np.linspace(0.0, 1.0, n_segments + 1), grading, clamped_end)
    s[0], s[-1] = 0.0, 1.0
    h = np.diff(s)
    b = np.zeros(n_segments + 1)
    b[:-1] += h / 2
    b[1:] += h / 2
    cumulative = np.zeros((n_segments + 1, n_segments + 1))
    for i in range(1, n_segments + 1):
        cumulative[i] = cumulative[i - 1]
        cumulative[i, i - 1] += h[i - 1] / 2
        cumulative[i, i] += h[i - 1] / 2
    gravity = cumulative.T @ b
    for arr in (s, h, b, gravity, cumulative):
        arr.setflags(write=False)
    return Mesh(s=s, h=h, b=b, gravity=gravity, cumulative=cumulative)

"""Non-dimensional, gravity-aligned form of a boundary-value problem (docs/format.md similarity).

Translation and rotation about the gravity axis map solutions to solutions (paper §IV,
properties 1–2), and dividing lengths by L leaves a problem that depends only on the scaled
poses, Π = wL³/EI and GJ/EI (property 3, corrected). Every solver works on this canonical
form: start at the origin, lengths in units of L, rotated about z so that a reference
direction (the chord, else the start tangent, else the start director) lies in the +x half
of the xz-plane.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from geometry.pose import Pose, RodParams
from geometry.rotations import Array, quat_about_z, quat_multiply

HORIZONTAL_TOL = 1e-9


@dataclass(frozen=True, slots=True, eq=False)
class Canonical:
    """A problem in canonical form.

    ``angle`` [rad]: world = Rz(angle)·canonical; ``q0``/``q1`` ``(4,)`` canonical end
    frames (``q1`` None when hanging); ``chord`` ``(3,)`` end minus start in units of L
    (None when hanging); ``pi_g`` = wL³/EI; ``gamma`` = GJ/EI; ``origin`` the start position
    [m]; ``length`` L [m].
    """

    angle: float
    q0: Array
    q1: Array | None
    chord: Array | None
    pi_g: float
    gamma: float
    origin: Array
    length: float


def _heading(*candidates: tuple[float, float]) -> float:
    """The heading of the first candidate ``(x, y)`` that is not vertical (numpy's hypot and
    arctan2 on scalars, as on the arrays before)."""
    for x, y in candidates:
        if np.hypot(x, y) > HORIZONTAL_TOL:
            return float(np.arctan2(y, x))
    return 0.0


def canonicalize(start: Pose, end: Pose | None, rod: RodParams) -> Canonical:
    """Canonical form of a segment (``end`` given) or a hanging end (``end`` None). Scalar
    arithmetic on 3-vectors (the same IEEE operations as numpy's, without its per-call
    overhead)."""
    tx, ty, _ = start.tangent.tolist()
    d1x, d1y, _ = start.frame[:, 0].tolist()
    if end is None:
        angle = _heading((tx, ty), (d1x, d1y))
        q1 = chord = None
    else:
        length = rod.length
        (px, py, pz), (ex, ey, ez) = start.position.tolist(), end.position.tolist()
        cx, cy, cz = (ex - px) / length, (ey - py) / length, (ez - pz) / length
        angle = _heading((cx, cy), (tx, ty), (d1x, d1y))
        q1 = _turned_about_z(end.quaternion, -angle)
        chord = _rotated_z3(cx, cy, cz, -angle)
    q0 = _turned_about_z(start.quaternion, -angle)
    return Canonical(
        angle, q0, q1, chord, rod.gravity_number, rod.torsion_ratio, start.position, rod.length
    )


def _turned_about_z(q: Array, angle: float) -> Array:
    """``quat_about_z(angle) ⊗ q`` for one quaternion ``(4,)``, in scalar arithmetic."""
    c, s = math.cos(angle / 2), math.sin(angle / 2)
    w, x, y, z = np.asarray(q, dtype=float).tolist()
    return np.array([c * w - s * z, c * x - s * y, c * y + s * x, c * z + s * w])


def _rotated_z3(x: float, y: float, z: float, angle: float) -> Array:
    """The vector ``(x, y, z)`` rotated by ``angle`` about z, as :func:`rotate_z` computes
    it (numpy's cos and sin, then the same products and sums in scalars)."""
    c, s = float(np.cos(angle)), float(np.sin(angle))
    return np.array((c * x - s * y, s * x + c * y, z))


def rotate_z(v: Array, angle: float) -> Array:
    """Vectors ``(..., 3)`` rotated by ``angle`` [rad] about z."""
    if isinstance(v, np.ndarray) and v.shape == (3,) and v.dtype == np.float64:
        x, y, z = v.tolist()
        return _rotated_z3(x, y, z, angle)
    c, s = np.cos(angle), np.sin(angle)
    out = np.array(v, dtype=float, copy=True)
    out[..., 0] = c * v[..., 0] - s * v[..., 1]
    out[..., 1] = s * v[..., 0] + c * v[..., 1]
    return out


def quats_rotate_z(q: Array, angle: float) -> Array:
    """Quaternions ``(..., 4)`` of frames rotated by ``angle`` [rad] about world z."""
    return quat_multiply(np.broadcast_to(quat_about_z(angle), q.shape), q)


@dataclass(frozen=True, slots=True, eq=False)
class CanonicalSolution:
    """A solution in canonical form (the unit the cache stores).

    ``s`` ``(N+1,)`` nodes on [0, 1]; ``energy`` in units of EI/L with heights from the
    start; ``lam`` the end-force multipliers; ``twist`` total twist [rad]; ``theta`` the
    planar node angles when ``planar``; ``nodes`` computes, on first use of :attr:`quats`
    or :attr:`positions`, the canonical frames ``(N+1, 4)`` and the positions ``(N+1, 3)``
    from the start in units of L (a planar solution needs only its angles until then).
    """

    s: Array
    energy: float
    lam: Array
    converged: bool
    stable: bool | None
    iterations: int
    message: str
    planar: bool
    twist: float
    nodes: Callable[[], tuple[Array, Array]]
    theta: Array | None = None
    _cached: list[tuple[Array, Array]] = field(default_factory=list, init=False, repr=False)

    def __reduce__(self) -> tuple[object, tuple[object, ...]]:
        # ``nodes`` is a closure: pickle the arrays it computes, behind a picklable callable
        known = _Known(self._values())
        args = (self.s, self.energy, self.lam, self.converged, self.stable, self.iterations,
                self.message, self.planar, self.twist, known, self.theta)  # fmt: skip
        return (CanonicalSolution, args)

    def _values(self) -> tuple[Array, Array]:
        if not self._cached:
            self._cached.append(self.nodes())
        return self._cached[0]

    @property
    def quats(self) -> Array:
        """Canonical node frames ``(N+1, 4)``."""
        return self._values()[0]

    @property
    def positions(self) -> Array:
        """Node positions ``(N+1, 3)`` from the start, in units of L."""
        return self._values()[1]


@dataclass(frozen=True, slots=True, eq=False)
class _Known:
    """``nodes`` of an unpickled :class:`CanonicalSolution`: the arrays themselves."""

    values: tuple[Array, Array]

    def __call__(self) -> tuple[Array, Array]:
        return self.values


def total_twist(quats: Array) -> float:
    """Sum of the twist components of node-to-node rotations [rad] of frames ``(N+1, 4)``."""
    w0, x0, y0, z0 = quats[:-1].T
    w1, x1, y1, z1 = quats[1:].T
    rw = w0 * w1 + x0 * x1 + y0 * y1 + z0 * z1
    rz = w0 * z1 - z0 * w1 - x0 * y1 + y0 * x1
    return float(np.sum(2.0 * np.arctan2(rz, rw)))

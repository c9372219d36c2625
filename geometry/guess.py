"""Cold-start curves: a length-matched Bézier curve with a gravity-wise bump.

For a clamped–clamped segment the guess is the cubic Bézier curve through the end points
with the end tangents, plus a bump ``d·16u²(1−u)²·ĝ`` that leaves both end tangents
unchanged and sags along ``ĝ`` (gravity, made perpendicular to the chord). ``d`` (or the
Bézier handle length, when the plain curve is already too long) is chosen by a bracketed
Newton iteration so that the curve has unit length. The nodes of a mesh are then placed by
arc length. This is only an initial iterate: Newton's method makes it an equilibrium.
"""

from __future__ import annotations

import math
from functools import lru_cache

import casadi as ca
import numpy as np

from geometry.compiled import CompiledFunction
from geometry.mesh import Mesh
from geometry.rotations import Array, frames_from_quats, quat_multiply

_SAMPLES = 97
_U = np.linspace(0.0, 1.0, _SAMPLES)
_BASIS = np.stack(
    [3 * (1 - _U) ** 2 * _U, 3 * (1 - _U) * _U**2, _U**3, 16 * _U**2 * (1 - _U) ** 2], axis=1
)
_STEPS = np.diff(_BASIS, axis=0)
"""Differences of the basis between consecutive samples ``(96, 4)``: the chords of a curve
``Σ basis·controls`` are ``_STEPS @ controls``, affine in a handle length or bump size."""
_START = _STEPS[:, 0:1].copy()
_HANDLE_END = _STEPS[:, 1:2].copy()
_CHORD = (_STEPS[:, 1:2] + _STEPS[:, 2:3]).copy()
_BUMP = _STEPS[:, 3:4].copy()
_MAX_ROOT_STEPS = 60
_LENGTH_TOL = 1e-12
_DOWN = np.array([0.0, 0.0, -1.0])


def _bump_direction(chord: Array, t0: Array, t1: Array) -> Array:
    """Gravity made perpendicular to the chord; else (gravity along the chord) the first of
    ``t0 − t1``, ``t0 × ĝ``, x̂ that is not along it, else ŷ (built only when needed)."""
    norm2 = float(chord @ chord)
    candidates = (
        lambda: _DOWN,
        lambda: t0 - t1,
        lambda: np.cross(t0, _DOWN),
        lambda: np.array([1.0, 0.0, 0.0]),
    )
    for make in candidates:
        cand = make()
        g = cand - (cand @ chord) / norm2 * chord if norm2 > 1e-24 else cand
        size = math.sqrt(float(g @ g))
        if size > 1e-6:
            return g / size
    return np.array([0.0, 1.0, 0.0])


def _length(steps: Array) -> float:
    return float(np.sqrt(np.einsum("ij,ij->i", steps, steps)).sum())


def _unit_length_parameter(p: Array, q: Array, hi: float, f_hi: float) -> float:
    """The ``u`` in ``[0, hi]`` at which the polyline of chords ``p + u·q`` ``(K, 3)`` has unit
    length, given that it is shorter at 0 and longer (by ``f_hi`` > 0) at ``hi``.

    The length ``ℓ(u) = Σ_k |p_k + u q_k|`` is convex, so Newton's method from ``hi``
    decreases monotonically to the root (quadratically: a handful of steps); it is kept
    bracketed, halving the bracket when round-off throws it out. With ``|p_k + u q_k|² =
    a_k + 2u h_k + u² c_k`` and ``w_k = 1/|p_k + u q_k|``, ``ℓ = Σ (a_k + 2u h_k + u² c_k) w_k``
    and ``ℓ' = Σ (h_k + u c_k) w_k``: one product with the ``(3, K)`` rows ``(a, h, c)`` gives
    both."""
    pq = np.stack([p, q])
    gram = np.einsum("ikl,jkl->ijk", pq, pq)
    rows = np.stack([gram[0, 0], gram[0, 1], gram[1, 1]])

    def length_and_slope(u: float) -> tuple[float, float]:
        squares = np.array((1.0, 2.0 * u, u * u)) @ rows
        if squares.min() > 0.0:
            a_w, h_w, c_w = (rows @ squares**-0.5).tolist()
            return a_w + u * (2.0 * h_w + u * c_w), h_w + u * c_w
        # a chord of (nearly) zero length: its length's slope is 0 there
        sq = np.sqrt(np.abs(squares))
        safe = np.divide(1.0, sq, out=np.zeros_like(sq), where=sq > 0.0)
        return float(sq.sum()), float((rows[1] + u * rows[2]) @ safe)

    lo, u, f_u = 0.0, hi, f_hi
    _, d_u = length_and_slope(hi)
    for _ in range(_MAX_ROOT_STEPS):
        nxt = u - f_u / d_u if d_u > 0.0 else 0.5 * (lo + hi)
        if not lo < nxt < hi:
            nxt = 0.5 * (lo + hi)
        ell, d_u = length_and_slope(nxt)
        f_u = ell - 1.0
        if f_u > 0.0:
            hi = nxt
        else:
            lo = nxt
        done = abs(f_u) <= _LENGTH_TOL or abs(nxt - u) <= _LENGTH_TOL * abs(u)
        u = nxt
        if done or hi - lo <= _LENGTH_TOL * hi:
            break
    return u


def _curve(t0: Array, t1: Array, chord: Array) -> tuple[Array, Array]:
    """The normalised arc length ``(97,)`` at the samples of the unit-length guess curve and
    its derivative there ``(97, 3)`` (central differences, one-sided at the ends).

    One compiled call (:func:`_curve_graph`); where its fixed number of Newton steps has
    not reached the unit length to 1e-11, the numpy iteration instead."""
    arc, deriv, excess = _curve_function()(t0, t1, chord)
    if abs(float(excess[0])) <= 1e-11 and math.isfinite(float(arc[-1])):
        return arc, deriv
    return _curve_numpy(t0, t1, chord)


_GRAPH_STEPS = 12
"""Newton steps of the compiled root search (the numpy one needs 3–6 from its bracket)."""


@lru_cache(maxsize=1)
def _curve_function() -> CompiledFunction:
    return CompiledFunction("guess_curve", (_SAMPLES, _GRAPH_STEPS), _curve_graph)


def _curve_graph() -> ca.Function:
    """``(t0, t1, chord) -> (arc (97), derivative (97, 3), length − 1)``: the curve of
    :func:`_curve_numpy` with the root by :data:`_GRAPH_STEPS` safeguarded Newton steps
    from the top of the bracket (the bump's bracket ``(1 + ℓ_base)/ℓ_bump``, where the
    length is >= 1, instead of doubling: the root is the same)."""
    t0, t1, chord = ca.SX.sym("t0", 3), ca.SX.sym("t1", 3), ca.SX.sym("chord", 3)
    norm2 = ca.dot(chord, chord)
    handle = ca.fmax(ca.sqrt(norm2) / 3.0, 0.15)
    p = ca.DM(_CHORD) @ chord.T
    q = ca.DM(_START) @ t0.T - ca.DM(_HANDLE_END) @ t1.T
    base = p + handle * q

    def length(steps: ca.SX) -> ca.SX:
        return ca.sum1(ca.sqrt(ca.sum2(steps * steps)))

    bump = ca.DM(_BUMP) @ _bump_direction_graph(chord, norm2, t0, t1).T
    base_length = length(base)
    long = base_length > 1.0
    start = ca.if_else(long, p, base)
    slope = ca.if_else(long, q, bump)
    u = ca.if_else(long, handle, ca.fmax(1.0, (1.0 + base_length) / length(bump)))
    a = ca.sum2(start * start)
    h = ca.sum2(start * slope)
    c = ca.sum2(slope * slope)
    excess = length(start + u * slope) - 1.0
    for _ in range(_GRAPH_STEPS):
        sq = ca.sqrt(ca.fmax(a + u * (2.0 * h + u * c), 0.0))
        excess = ca.sum1(sq) - 1.0
        deriv = ca.sum1((h + u * c) / ca.fmax(sq, 1e-300))
        nxt = u - excess / deriv
        u = ca.if_else(ca.logic_and(deriv > 0, nxt > 0), nxt, 0.5 * u)
    steps = start + u * slope
    excess = length(steps) - 1.0
    seg = ca.sqrt(ca.sum2(steps * steps))
    arc = [ca.SX(0.0)]
    for k in range(_SAMPLES - 1):
        arc.append(arc[-1] + seg[k])
    arc_v = ca.vertcat(*arc) / arc[-1]
    mid = 0.5 * (steps[1:, :] + steps[:-1, :])
    tang = ca.vertcat(steps[0, :], mid, steps[-1, :])
    return ca.Function("guess_curve", [t0, t1, chord], [arc_v, tang, excess])


def _bump_direction_graph(chord: ca.SX, norm2: ca.SX, t0: ca.SX, t1: ca.SX) -> ca.SX:
    """:func:`_bump_direction` as a symbolic expression."""
    down = ca.SX(ca.DM(_DOWN))
    candidates = [down, t0 - t1, ca.cross(t0, down), ca.SX(ca.DM([1.0, 0.0, 0.0]))]
    out = ca.SX(ca.DM([0.0, 1.0, 0.0]))
    for cand in reversed(candidates):
        projected = cand - ca.dot(cand, chord) / ca.fmax(norm2, 1e-300) * chord
        g = ca.if_else(norm2 > 1e-24, projected, cand)
        size = ca.sqrt(ca.dot(g, g))
        out = ca.if_else(size > 1e-6, g / ca.fmax(size, 1e-300), out)
    return out


def _curve_numpy(t0: Array, t1: Array, chord: Array) -> tuple[Array, Array]:
    """:func:`_curve` in numpy: the reference, and the fallback where the compiled
    iteration has not converged."""
    handle = max(math.sqrt(float(chord @ chord)) / 3.0, 0.15)
    # chords of the Bézier curve with handle k: p + k·q
    p = _CHORD * chord
    q = _START * t0 - _HANDLE_END * t1
    base = p + handle * q
    excess = _length(base) - 1.0
    if excess > 0.0:
        # shorter at handle 0 (the chord, |chord| < 1)
        steps = p + _unit_length_parameter(p, q, handle, excess) * q
    elif excess == 0.0:
        steps = base
    else:
        bump = _BUMP * _bump_direction(chord, t0, t1)
        hi = 1.0
        while (excess := _length(base + hi * bump) - 1.0) < 0.0:
            hi *= 2.0
        amount = _unit_length_parameter(base, bump, hi, excess) if excess > 0.0 else hi
        steps = base + amount * bump
    arc = np.empty(_SAMPLES)
    arc[0] = 0.0
    np.cumsum(np.sqrt(np.einsum("ij,ij->i", steps, steps)), out=arc[1:])
    arc /= arc[-1]
    deriv = np.empty((_SAMPLES, 3))
    np.add(steps[1:], steps[:-1], out=deriv[1:-1])
    deriv[1:-1] *= 0.5
    deriv[0], deriv[-1] = steps[0], steps[-1]
    return arc, deriv


def guess_tangents(t0: Array, t1: Array, chord: Array, mesh: Mesh) -> Array:
    """Unit tangents ``(N+1, 3)`` at the mesh nodes of a unit-length curve from the origin to
    ``chord`` (``|chord| < 1``) leaving along ``t0`` and arriving along ``t1``."""
    arc, deriv = _curve(t0, t1, chord)
    tang = np.empty((mesh.s.size, 3))
    for k in range(3):
        tang[:, k] = np.interp(mesh.s, arc, deriv[:, k])
    tang /= np.sqrt(np.einsum("ij,ij->i", tang, tang))[:, None]
    tang[0], tang[-1] = t0, t1
    return tang


def guess_angles(t0: Array, t1: Array, chord: Array, mesh: Mesh) -> Array:
    """Unwrapped tangent angles ``(N+1,)`` [rad] (from +x towards +z) of the
    :func:`guess_tangents` curve, for tangents and chord in the xz-plane."""
    arc, deriv = _curve(t0, t1, chord)
    # the angle of a tangent does not depend on its length: no normalisation
    raw = np.arctan2(np.interp(mesh.s, arc, deriv[:, 2]), np.interp(mesh.s, arc, deriv[:, 0]))
    raw[0], raw[-1] = math.atan2(t0[2], t0[0]), math.atan2(t1[2], t1[0])
    # numpy.unwrap's arithmetic without its generality: add the 2π corrections to the raw
    # angles where consecutive ones jump by π or more
    jump = np.diff(raw)
    if float(np.abs(jump).max()) < np.pi:
        return raw
    fixed = np.mod(jump + np.pi, 2 * np.pi) - np.pi
    fixed[(fixed == -np.pi) & (jump > 0)] = np.pi
    correction = fixed - jump
    correction[np.abs(jump) < np.pi] = 0.0
    raw[1:] += np.cumsum(correction)
    return raw


def transport_frames(tangents: Array, q0: Array) -> Array:
    """Unit quaternions ``(N+1, 4)`` of frames parallel-transported along node tangents
    ``(N+1, 3)`` from the start frame ``q0``; consecutive quaternions have positive dot."""
    a, b = tangents[:-1], tangents[1:]
    # quaternion of the minimal rotation a -> b: (1 + a·b, a × b), normalised
    rot = np.concatenate([1.0 + np.sum(a * b, axis=1, keepdims=True), np.cross(a, b)], axis=1)
    norm = np.linalg.norm(rot, axis=1)
    for k in np.flatnonzero(norm < 1e-12):
        rot[k] = [0.0, *_any_perpendicular(a[k])]
        norm[k] = 1.0
    rot /= norm[:, None]
    out = [list(map(float, q0))]
    for rw, rx, ry, rz in rot.tolist():
        qw, qx, qy, qz = out[-1]
        out.append(
            [
                rw * qw - rx * qx - ry * qy - rz * qz,
                rw * qx + rx * qw + ry * qz - rz * qy,
                rw * qy - rx * qz + ry * qw + rz * qx,
                rw * qz + rx * qy - ry * qx + rz * qw,
            ]
        )
    return np.array(out)


def _any_perpendicular(a: Array) -> Array:
    v = np.cross(a, [1.0, 0.0, 0.0])
    if np.linalg.norm(v) < 1e-6:
        v = np.cross(a, [0.0, 1.0, 0.0])
    return v / np.linalg.norm(v)


def twist_to_match(quats: Array, q_end: Array, s: Array) -> tuple[Array, float]:
    """Add a uniform twist along ``s`` ``(N+1,)`` to frames ``(N+1, 4)`` so the last frame has
    the director of ``q_end``; the twist angle [rad] is in ``(-π, π]``. Returns the new
    quaternions and the angle."""
    r_last = frames_from_quats(quats[-1])
    r_end = frames_from_quats(q_end)
    t = r_last[:, 2]
    d1, d1_target = r_last[:, 0], r_end[:, 0]
    angle = float(np.arctan2(np.cross(d1, d1_target) @ t, d1 @ d1_target))
    half = 0.5 * angle * s
    about_t = np.stack([np.cos(half), np.zeros_like(s), np.zeros_like(s), np.sin(half)], axis=1)
    out = quat_multiply(quats, about_t)
    return out, angle


def guess_frames(q0: Array, q1: Array, chord: Array, mesh: Mesh) -> Array:
    """Cold-start frames ``(N+1, 4)`` for a segment between frames ``q0`` and ``q1``."""
    r0, r1 = frames_from_quats(q0), frames_from_quats(q1)
    tang = guess_tangents(r0[:, 2], r1[:, 2], chord, mesh)
    quats, _ = twist_to_match(transport_frames(tang, q0), q1, mesh.s)
    return quats

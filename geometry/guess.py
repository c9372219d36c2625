"""Cold-start curves: a length-matched Bézier curve with a gravity-wise bump.

For a clamped–clamped segment the guess is the cubic Bézier curve through the end points
with the end tangents, plus a bump ``d·16u²(1−u)²·ĝ`` that leaves both end tangents
unchanged and sags along ``ĝ`` (gravity, made perpendicular to the chord). ``d`` (or the
Bézier handle length, when the plain curve is already too long) is chosen by bisection so
that the curve has unit length. The nodes of a mesh are then placed by arc length. This is
only an initial iterate: Newton's method makes it an equilibrium.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from geometry.mesh import Mesh
from geometry.rotations import Array, frames_from_quats, quat_multiply

_SAMPLES = 97
_U = np.linspace(0.0, 1.0, _SAMPLES)
_BASIS = np.stack(
    [3 * (1 - _U) ** 2 * _U, 3 * (1 - _U) * _U**2, _U**3, 16 * _U**2 * (1 - _U) ** 2], axis=1
)
_MAX_ROOT_STEPS = 60
_LENGTH_TOL = 1e-12


def _bump_direction(chord: Array, t0: Array, t1: Array) -> Array:
    down = np.array([0.0, 0.0, -1.0])
    norm = float(np.linalg.norm(chord))
    for cand in (down, t0 - t1, np.cross(t0, down), np.array([1.0, 0.0, 0.0])):
        g = cand - (cand @ chord) * chord / norm**2 if norm > 1e-12 else cand
        if np.linalg.norm(g) > 1e-6:
            return g / np.linalg.norm(g)
    return np.array([0.0, 1.0, 0.0])


def _length(points: Array) -> float:
    d = points[1:] - points[:-1]
    return float(np.sqrt(np.einsum("ij,ij->i", d, d)).sum())


def _unit_length_parameter(curve: Callable[[float], Array], lo: float, hi: float) -> float:
    """The parameter in ``[lo, hi]`` at which ``curve`` has unit length, for a bracket with
    the curve shorter at ``lo`` and longer at ``hi``: the Illinois variant of regula falsi
    (a handful of length evaluations where bisection needs two dozen), kept bracketed."""
    f_lo, f_hi = _length(curve(lo)) - 1.0, _length(curve(hi)) - 1.0
    if f_lo >= 0.0 or f_hi <= 0.0:
        return lo if abs(f_lo) <= abs(f_hi) else hi
    mid, side = lo, 0
    for _ in range(_MAX_ROOT_STEPS):
        mid = hi - f_hi * (hi - lo) / (f_hi - f_lo)
        f_mid = _length(curve(mid)) - 1.0
        if abs(f_mid) <= _LENGTH_TOL or hi - lo <= _LENGTH_TOL * hi:
            break
        if f_mid > 0.0:
            hi, f_hi = mid, f_mid
            if side == 1:
                f_lo *= 0.5
            side = 1
        else:
            lo, f_lo = mid, f_mid
            if side == -1:
                f_hi *= 0.5
            side = -1
    return mid


def guess_tangents(t0: Array, t1: Array, chord: Array, mesh: Mesh) -> Array:
    """Unit tangents ``(N+1, 3)`` at the mesh nodes of a unit-length curve from the origin to
    ``chord`` (``|chord| < 1``) leaving along ``t0`` and arriving along ``t1``."""
    dist = float(np.linalg.norm(chord))
    g = _bump_direction(chord, t0, t1)
    handle = max(dist / 3.0, 0.15)
    bump_shape = np.outer(_BASIS[:, 3], g)

    def with_handle(k: float) -> Array:
        return _BASIS[:, :3] @ np.stack([k * t0, chord - k * t1, chord])

    if _length(with_handle(handle)) > 1.0:
        handle = _unit_length_parameter(with_handle, 0.0, handle)
        pts = with_handle(handle)
    else:
        base = with_handle(handle)
        hi = 1.0
        while _length(base + hi * bump_shape) < 1.0:
            hi *= 2.0
        bump = _unit_length_parameter(lambda d: base + d * bump_shape, 0.0, hi)
        pts = base + bump * bump_shape
    seg = np.sqrt(np.einsum("ij,ij->i", np.diff(pts, axis=0), np.diff(pts, axis=0)))
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    arc /= arc[-1]
    deriv = np.gradient(pts, axis=0)
    tang = np.stack([np.interp(mesh.s, arc, deriv[:, k]) for k in range(3)], axis=1)
    tang /= np.linalg.norm(tang, axis=1, keepdims=True)
    tang[0], tang[-1] = t0, t1
    return tang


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

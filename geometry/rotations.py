"""Unit quaternions and material frames, vectorised over leading axes.

Quaternions are ``(w, x, y, z)`` arrays of shape ``(..., 4)``. The rotation ``R(q)`` maps the
body frame onto the world frame; its columns are the material directors ``d1, d2, d3 = t``
of a cable cross-section (docs/format.md).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

VERTICAL_TOL = 1e-9
"""Below this horizontal tangent norm the roll reference switches from +z to +x (docs/format.md)."""


def quat_multiply(p: Array, q: Array) -> Array:
    """Hamilton product ``p ⊗ q`` of quaternions of shape ``(..., 4)``."""
    pw, px, py, pz = p[..., 0], p[..., 1], p[..., 2], p[..., 3]
    qw, qx, qy, qz = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    out = np.empty(np.broadcast_shapes(p.shape, q.shape))
    out[..., 0] = pw * qw - px * qx - py * qy - pz * qz
    out[..., 1] = pw * qx + px * qw + py * qz - pz * qy
    out[..., 2] = pw * qy - px * qz + py * qw + pz * qx
    out[..., 3] = pw * qz + px * qy - py * qx + pz * qw
    return out


def quat_conjugate(q: Array) -> Array:
    """Conjugate (inverse for unit quaternions), shape ``(..., 4)``."""
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_about_z(angle: float) -> Array:
    """Unit quaternion of a rotation by ``angle`` [rad] about the world z axis, shape ``(4,)``."""
    return np.array([np.cos(angle / 2), 0.0, 0.0, np.sin(angle / 2)])


def frames_from_quats(q: Array) -> Array:
    """Rotation matrices ``(..., 3, 3)`` (columns d1, d2, t) of unit quaternions ``(..., 4)``."""
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    r = np.empty(q.shape[:-1] + (3, 3))
    r[..., 0, 0] = 1 - 2 * (y * y + z * z)
    r[..., 0, 1] = 2 * (x * y - w * z)
    r[..., 0, 2] = 2 * (x * z + w * y)
    r[..., 1, 0] = 2 * (x * y + w * z)
    r[..., 1, 1] = 1 - 2 * (x * x + z * z)
    r[..., 1, 2] = 2 * (y * z - w * x)
    r[..., 2, 0] = 2 * (x * z - w * y)
    r[..., 2, 1] = 2 * (y * z + w * x)
    r[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return r


def tangents_from_quats(q: Array) -> Array:
    """Third directors ``t = R(q) e3`` of quaternions ``(..., 4)``, shape ``(..., 3)``."""
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    out = np.empty(q.shape[:-1] + (3,))
    out[..., 0] = 2 * (x * z + w * y)
    out[..., 1] = 2 * (y * z - w * x)
    out[..., 2] = 1 - 2 * (x * x + y * y)
    return out


def quats_from_frames(r: Array) -> Array:
    """Unit quaternions ``(..., 4)`` with ``w >= 0`` of rotation matrices ``(..., 3, 3)``.

    Shepperd's method: the largest of the four candidate pivots is used, so the map is
    accurate for every rotation.
    """
    r = np.asarray(r, dtype=float)
    flat = r.reshape(-1, 3, 3)
    out = np.empty((flat.shape[0], 4))
    tr = np.trace(flat, axis1=1, axis2=2)
    diag = np.stack([tr, flat[:, 0, 0], flat[:, 1, 1], flat[:, 2, 2]], axis=1)
    pivot = np.argmax(diag, axis=1)
    for k, m in enumerate(flat):
        if pivot[k] == 0:
            s = 2.0 * np.sqrt(max(1.0 + tr[k], 0.0))
            out[k] = [
                s / 4,
                (m[2, 1] - m[1, 2]) / s,
                (m[0, 2] - m[2, 0]) / s,
                (m[1, 0] - m[0, 1]) / s,
            ]
        elif pivot[k] == 1:
            s = 2.0 * np.sqrt(max(1.0 + m[0, 0] - m[1, 1] - m[2, 2], 0.0))
            out[k] = [
                (m[2, 1] - m[1, 2]) / s,
                s / 4,
                (m[0, 1] + m[1, 0]) / s,
                (m[0, 2] + m[2, 0]) / s,
            ]
        elif pivot[k] == 2:
            s = 2.0 * np.sqrt(max(1.0 + m[1, 1] - m[0, 0] - m[2, 2], 0.0))
            out[k] = [
                (m[0, 2] - m[2, 0]) / s,
                (m[0, 1] + m[1, 0]) / s,
                s / 4,
                (m[1, 2] + m[2, 1]) / s,
            ]
        else:
            s = 2.0 * np.sqrt(max(1.0 + m[2, 2] - m[0, 0] - m[1, 1], 0.0))
            out[k] = [
                (m[1, 0] - m[0, 1]) / s,
                (m[0, 2] + m[2, 0]) / s,
                (m[1, 2] + m[2, 1]) / s,
                s / 4,
            ]
    out *= np.where(out[:, :1] < 0, -1.0, 1.0)
    out /= np.linalg.norm(out, axis=1, keepdims=True)
    return out.reshape(r.shape[:-2] + (4,))


def roll_reference(t: Array) -> Array:
    """Zero-roll director of unit tangents ``t`` ``(..., 3)``: the projection of +z onto the
    plane normal to ``t``, or of +x where ``t`` is vertical (docs/format.md). Shape ``(..., 3)``."""
    t = np.asarray(t, dtype=float)
    ez = np.broadcast_to(np.array([0.0, 0.0, 1.0]), t.shape)
    ex = np.broadcast_to(np.array([1.0, 0.0, 0.0]), t.shape)
    vertical = np.hypot(t[..., 0], t[..., 1]) < VERTICAL_TOL
    axis = np.where(vertical[..., None], ex, ez)
    e = axis - np.sum(axis * t, axis=-1, keepdims=True) * t
    return e / np.linalg.norm(e, axis=-1, keepdims=True)


def frames_from_tangent_roll(t: Array, roll: Array | float) -> Array:
    """Material frames ``(..., 3, 3)`` (columns d1, d2, t) of unit tangents ``(..., 3)`` and
    rolls [rad]: ``d1 = cos(roll) e + sin(roll) t × e`` with ``e`` the roll reference."""
    t = np.asarray(t, dtype=float)
    e = roll_reference(t)
    c = np.cos(roll)[..., None] if np.ndim(roll) else np.cos(roll)
    s = np.sin(roll)[..., None] if np.ndim(roll) else np.sin(roll)
    d1 = c * e + s * np.cross(t, e)
    d2 = np.cross(t, d1)
    return np.stack([d1, d2, t], axis=-1)


def roll_of_frames(r: Array) -> Array:
    """Roll angles [rad] in ``(-π, π]`` of material frames ``(..., 3, 3)`` (docs/format.md)."""
    t = r[..., :, 2]
    d1 = r[..., :, 0]
    e = roll_reference(t)
    return np.arctan2(np.sum(d1 * np.cross(t, e), axis=-1), np.sum(d1 * e, axis=-1))


def frame_from_tangent_roll(t: Array, roll: float) -> Array:
    """One material frame ``(3, 3)``: :func:`frames_from_tangent_roll` for a single unit
    tangent ``(3,)`` in scalar arithmetic (a pose is built per request; the array version
    costs about ten times more for one vector)."""
    tx, ty, tz = (float(v) for v in t)
    if math.hypot(tx, ty) < VERTICAL_TOL:
        ex, ey, ez = 1.0 - tx * tx, -tx * ty, -tx * tz
    else:
        ex, ey, ez = -tz * tx, -tz * ty, 1.0 - tz * tz
    norm = math.sqrt(ex * ex + ey * ey + ez * ez)
    ex, ey, ez = ex / norm, ey / norm, ez / norm
    c, s = math.cos(roll), math.sin(roll)
    d1x = c * ex + s * (ty * ez - tz * ey)
    d1y = c * ey + s * (tz * ex - tx * ez)
    d1z = c * ez + s * (tx * ey - ty * ex)
    d2x, d2y, d2z = ty * d1z - tz * d1y, tz * d1x - tx * d1z, tx * d1y - ty * d1x
    return np.array([[d1x, d2x, tx], [d1y, d2y, ty], [d1z, d2z, tz]])


def quat_from_frame(r: Array) -> Array:
    """Unit quaternion ``(4,)`` with ``w >= 0`` of one rotation matrix ``(3, 3)``:
    :func:`quats_from_frames` (Shepperd's method) in scalar arithmetic."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = r.tolist()
    tr = m00 + m11 + m22
    pivot = max(range(4), key=[tr, m00, m11, m22].__getitem__)
    if pivot == 0:
        s = 2.0 * math.sqrt(max(1.0 + tr, 0.0))
        q = [s / 4, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s]
    elif pivot == 1:
        s = 2.0 * math.sqrt(max(1.0 + m00 - m11 - m22, 0.0))
        q = [(m21 - m12) / s, s / 4, (m01 + m10) / s, (m02 + m20) / s]
    elif pivot == 2:
        s = 2.0 * math.sqrt(max(1.0 + m11 - m00 - m22, 0.0))
        q = [(m02 - m20) / s, (m01 + m10) / s, s / 4, (m12 + m21) / s]
    else:
        s = 2.0 * math.sqrt(max(1.0 + m22 - m00 - m11, 0.0))
        q = [(m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, s / 4]
    sign = -1.0 if q[0] < 0 else 1.0
    norm = math.sqrt(sum(v * v for v in q))
    return np.array([sign * v / norm for v in q])

"""Does a solution meet the boundary conditions it was asked for? (issue 21)

Every shape :func:`geometry.solve.solve_segment` and :func:`geometry.solve.solve_hanging`
report as a success passes this check, whatever path produced it (Newton, IPOPT, a cache
hit, a similarity neighbour as warm start, a guess): the end position and frame of the
solution are recomputed from its node frames (independently of the positions the solver
kept) and compared with the request in canonical units (lengths in units of L, angles in
radians). Translation, rotation about z and the scale by L that map a canonical solution to
the world are exact, so an error of ``e`` here is ``e·L`` metres in the world.
"""

from __future__ import annotations

import math

import numpy as np

from geometry.canonical import Canonical, CanonicalSolution
from geometry.rotations import Array, tangents_from_quats

BC_TOLERANCE = 1e-6
"""Largest accepted miss of a boundary condition: end position [units of L] and end
frames [rad, angle of the rotation between the computed and the requested frame]. Newton
stops at steps of 1e-4 with a constraint residual of ~1e-8; the planar path accepts end
frames that agree to 1e-7 rad (``transfer.planar_data``); a cache hit may be 1e-9 away."""


def frame_angle(q: Array, target: Array) -> float:
    """Angle [rad] of the rotation from unit quaternion ``target`` to ``q`` (sign-blind),
    ``2·atan2(|v|, |w|)`` of ``conj(target) ⊗ q``: accurate for small angles too."""
    return _angle(_floats(q), _floats(target))


def _angle(q: list[float], target: list[float]) -> float:
    """:func:`frame_angle` of quaternions given as lists of floats."""
    w0, x0, y0, z0 = target
    w1, x1, y1, z1 = q
    rw = w0 * w1 + x0 * x1 + y0 * y1 + z0 * z1
    rx = w0 * x1 - x0 * w1 - y0 * z1 + z0 * y1
    ry = w0 * y1 - y0 * w1 - z0 * x1 + x0 * z1
    rz = w0 * z1 - z0 * w1 - x0 * y1 + y0 * x1
    return 2.0 * math.atan2(math.sqrt(rx * rx + ry * ry + rz * rz), abs(rw))


def _floats(q: Array) -> list[float]:
    """The entries of a 1-D array as Python floats (``tolist``: far cheaper than a loop)."""
    return np.asarray(q, dtype=float).tolist()


def _trapezoid_end(s: Array, tangents: Array) -> Array:
    """``Σ_j b_j t_j``: the end position of the discrete rod from its node tangents."""
    h = np.diff(s)
    b = np.zeros(s.size)
    b[:-1] += 0.5 * h
    b[1:] += 0.5 * h
    return np.asarray(b @ tangents, dtype=float)


def _end_miss(sol: CanonicalSolution, chord: Array) -> float:
    """Largest component of ``end − chord``, the end ``Σ_j b_j t_j`` from the node tangents;
    a planar solution's from its angles (the same sum, ``Σ_k h_k (t_k + t_{k+1})/2``, in the
    plane: its y component is 0)."""
    if sol.theta is None:
        end = _trapezoid_end(sol.s, _node_tangents(sol))
        return float(np.max(np.abs(end - chord)))
    th, s = sol.theta, sol.s
    h = s[1:] - s[:-1]
    cos, sin = np.cos(th), np.sin(th)
    end_x = 0.5 * float((cos[:-1] + cos[1:]) @ h)
    end_z = 0.5 * float((sin[:-1] + sin[1:]) @ h)
    cx, cy, cz = _floats(chord)
    return max(abs(end_x - cx), abs(cy), abs(end_z - cz))


def _node_tangents(sol: CanonicalSolution) -> Array:
    if sol.theta is not None:  # planar: the angles, without placing the frames
        th = sol.theta
        return np.stack([np.cos(th), np.zeros_like(th), np.sin(th)], axis=1)
    return tangents_from_quats(sol.quats)


def _turned_about_y(q: list[float], angle: float) -> list[float]:
    """``q`` turned by ``angle`` about the canonical y axis (``solve._planar_quats``)."""
    half = -0.5 * angle
    w, x, y, z = q
    c, s = math.cos(half), math.sin(half)
    return [c * w - s * y, c * x + s * z, c * y + s * w, c * z - s * x]


def _end_frames(sol: CanonicalSolution, q0: list[float]) -> tuple[list[float], list[float]]:
    """The first and last node frames of ``sol``. A planar solution's frames are ``q0``
    turned about y by ``θ_i − θ(q0)``: a first angle that is not the tangent angle of the
    clamped start frame shows as a start-frame miss."""
    if sol.theta is None:
        quats = sol.quats
        return _floats(quats[0]), _floats(quats[-1])
    w, x, y, z = q0
    theta_q0 = math.atan2(1 - 2 * (x * x + y * y), 2 * (x * z + w * y))
    first, last = sol.theta[[0, -1]].tolist()
    return _turned_about_y(q0, first - theta_q0), _turned_about_y(q0, last - theta_q0)


def bc_miss(sol: CanonicalSolution, can: Canonical) -> tuple[float, str]:
    """The largest miss of the requested BCs and which one it is (``'end position'``,
    ``'start frame'``, ``'end frame'``, ``'free end moment'``); ``(inf, …)`` for a
    solution that is not finite."""
    q0 = _floats(can.q0)
    first, last = _end_frames(sol, q0)
    worst, what = _angle(first, q0), "start frame"
    misses: tuple[tuple[float, str], ...]
    if can.chord is not None and can.q1 is not None:
        misses = ((_end_miss(sol, can.chord), "end position"),
                  (_angle(last, _floats(can.q1)), "end frame"))  # fmt: skip
    elif sol.theta is not None:
        # free end: the discrete moment balance of the last node, (θ_N − θ_{N−1})/h_N
        # + Π g_N cos θ_N = 0, with g_N = h_N²/4 its gravity weight (mesh.gravity)
        th, h = sol.theta, float(sol.s[-1] - sol.s[-2])
        moment = (th[-1] - th[-2]) / h + can.pi_g * 0.25 * h * h * math.cos(th[-1])
        misses = ((abs(float(moment)) / max(1.0, can.pi_g), "free end moment"),)
    else:
        misses = ()
    # the first largest, a non-finite miss (NaN too) the largest of all
    worst = worst if math.isfinite(worst) else math.inf
    for value, name in misses:
        value = value if math.isfinite(value) else math.inf
        if value > worst:
            worst, what = value, name
    return worst, what


def meets_bcs(sol: CanonicalSolution, can: Canonical) -> str:
    """``''`` when ``sol`` meets the BCs of ``can`` to :data:`BC_TOLERANCE`, else why not."""
    miss, what = bc_miss(sol, can)
    if miss <= BC_TOLERANCE:
        return ""
    return f"{what} missed by {miss:.3g} (tolerance {BC_TOLERANCE:g}, units of L or rad)"

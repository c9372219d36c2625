"""Between world shapes and canonical solutions: guesses in, results out.

A solve works on the canonical problem (:mod:`geometry.canonical`); this module maps a
previous :class:`~geometry.shape.Shape` into it as a warm start (frames, planar angles, end
force) and a canonical solution back out as a :class:`~geometry.shape.Shape` (lazily: the
node arrays are placed in the world on first use). It also decides the planar path.
"""

from __future__ import annotations

import math

import numpy as np

from geometry.canonical import Canonical, CanonicalSolution, quats_rotate_z, rotate_z
from geometry.mesh import Mesh
from geometry.pose import Pose, RodParams
from geometry.rotations import (
    Array,
    frames_from_quats,
    roll_of_frames,
    tangents_from_quats,
)
from geometry.shape import Shape, ShapeReason

PLANAR_TOL = 1e-9
"""Out-of-plane components (units of L, or of unit vectors) accepted by the planar path."""


def planar_angles(q: Array) -> tuple[float, float] | None:
    """``(θ, φ)`` of a canonical frame whose tangent lies in the xz-plane: θ the tangent
    angle from +x towards +z, φ the director's angle from ``b = ŷ × t`` towards ``ŷ``."""
    w, x, y, z = np.asarray(q, dtype=float).tolist()
    # the third and first columns of frames_from_quats(q), in scalar arithmetic
    tx, ty, tz = 2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)
    if abs(ty) > PLANAR_TOL:
        return None
    d1x, d1y, d1z = 1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)
    return math.atan2(tz, tx), math.atan2(d1y, d1x * tz - d1z * tx)


PlanarAngles = tuple[tuple[float, float], tuple[float, float]]


def planar_data(can: Canonical) -> PlanarAngles | None:
    """The ``(θ, φ)`` of both ends when the segment takes the planar path, else None."""
    assert can.chord is not None and can.q1 is not None
    if abs(can.chord[1]) > PLANAR_TOL:
        return None
    a0, a1 = planar_angles(can.q0), planar_angles(can.q1)
    if a0 is None or a1 is None:
        return None
    if abs(math.remainder(a0[1] - a1[1], 2 * math.pi)) >= 1e-7:
        return None
    return a0, a1


def guess_canonical(guess: Shape, mesh: Mesh) -> tuple[CanonicalSolution, float] | None:
    """The guess's own canonical solution and rotation when it lives on ``mesh``."""
    found = guess._canonical
    if not isinstance(found, tuple):
        return None
    s = found[0].s
    # meshes are cached, so identity is the common answer; an unpickled guess has a copy
    if s is mesh.s or (s.shape == mesh.s.shape and np.array_equal(s, mesh.s)):
        return found
    return None


def guess_quats(guess: Shape, can: Canonical, mesh: Mesh) -> Array:
    own = guess_canonical(guess, mesh)
    if own is not None:
        return quats_rotate_z(own[0].quats, own[1] - can.angle)
    nodes = guess.nodes / guess.rod.length
    if nodes.size == mesh.s.size and np.allclose(nodes, mesh.s, rtol=0.0, atol=1e-12):
        q = guess.node_quaternions
    else:
        q = guess.quaternions(np.clip(mesh.s * guess.rod.length, 0.0, guess.rod.length))
    return quats_rotate_z(q, -can.angle)


def guess_theta(guess: Shape, can: Canonical, mesh: Mesh) -> Array:
    """Unwrapped canonical tangent angles ``(N+1,)`` of a guess; straight from its planar
    angles when it is a planar solution on the same mesh (no frames needed)."""
    own = guess_canonical(guess, mesh)
    if own is not None and own[0].theta is not None:
        theta, delta = own[0].theta, own[1] - can.angle
        if abs(math.sin(delta)) < 1e-12:
            return theta if math.cos(delta) > 0 else np.pi - theta
        return np.unwrap(np.arctan2(np.sin(theta), np.cos(theta) * math.cos(delta)))
    return unwrapped_theta(guess_quats(guess, can, mesh))


def guess_lam(guess: Shape | None, can: Canonical) -> Array | None:
    if guess is None or guess.hanging:
        return None
    scale = guess.rod.length**2 / guess.rod.bending_stiffness
    return rotate_z(guess.end_force * scale, -can.angle)


def unwrapped_theta(quats: Array) -> Array:
    t = tangents_from_quats(quats)
    return np.unwrap(np.arctan2(t[:, 2], t[:, 0]))


def _finite_nodes(sol: CanonicalSolution) -> bool:
    with np.errstate(all="ignore"):  # placing a diverged iterate may overflow: no warning
        return bool(np.isfinite(sol.positions).all() and np.isfinite(sol.quats).all())


def to_shape(
    sol: CanonicalSolution,
    can: Canonical,
    start: Pose,
    end: Pose | None,
    rod: RodParams,
    elapsed: float,
    warm: bool = False,
) -> Shape:
    """The world :class:`Shape` of a canonical solution (node arrays placed on first use).

    A failed solution whose last iterate is not finite becomes a straight
    :func:`failed_shape` with ``reason='did not converge'``."""
    if not sol.converged and not _finite_nodes(sol):
        # a diverged iterate (NaN or ±inf) is no shape to draw or warm-start from
        return failed_shape(start, end, rod, sol.message, elapsed, ShapeReason.DID_NOT_CONVERGE)
    origin, angle, length = can.origin, can.angle, rod.length

    def nodes() -> tuple[Array, Array]:
        return origin + length * rotate_z(sol.positions, angle), quats_rotate_z(sol.quats, angle)

    hanging = end is None
    if end is None:
        frame = frames_from_quats(quats_rotate_z(sol.quats[-1], angle))
        tip = origin + length * rotate_z(sol.positions[-1], angle)
        end = Pose(tip, frame[:, 2], float(roll_of_frames(frame)))
    force = np.zeros(3)
    if not hanging and sol.lam.size:
        lam3 = sol.lam if sol.lam.size == 3 else np.array([sol.lam[0], 0.0, sol.lam[1]])
        force = rod.bending_stiffness / rod.length**2 * rotate_z(lam3, can.angle)
    energy = rod.bending_stiffness / rod.length * sol.energy
    energy += rod.weight * rod.length * float(start.position[2])
    reason = ShapeReason.NONE if sol.converged else ShapeReason.DID_NOT_CONVERGE
    return Shape(
        rod=rod,
        start=start,
        end=end,
        nodes=rod.length * sol.s,
        success=sol.converged,
        source=nodes,
        canonical=(sol, angle),
        reason=reason,
        message=sol.message,
        energy=energy,
        stable=sol.stable,
        solve_time_s=elapsed,
        iterations=sol.iterations,
        warm=warm,
        planar=sol.planar,
        hanging=hanging,
        end_force=force,
    )


def taut_shape(start: Pose, end: Pose, rod: RodParams, ratio: float, elapsed: float) -> Shape:
    """The failed shape of a segment whose chord/length ``ratio`` is at least 1."""
    msg = f"chord/length = {ratio:.6g} >= 1: no inextensible equilibrium"
    return failed_shape(start, end, rod, msg, elapsed, ShapeReason.TAUT)


def failed_shape(
    start: Pose,
    end: Pose | None,
    rod: RodParams,
    message: str,
    elapsed: float,
    reason: ShapeReason = ShapeReason.NO_EQUILIBRIUM,
) -> Shape:
    """A failed shape (``success`` False, ``reason``, ``message``) whose nodes are a straight
    line of length L from ``start`` along the chord (along the start tangent for a hanging
    end or coincident ends), so that pictures and queries still work; ``end`` is the requested
    end pose, or for a hanging end the tip of the line."""
    s = np.linspace(0.0, 1.0, 3)
    chord = None if end is None else end.position - start.position
    span = 0.0 if chord is None else float(np.linalg.norm(chord))
    direction = start.tangent if chord is None or not span > 0 else chord / span
    positions = start.position + rod.length * s[:, None] * direction
    quats = np.repeat(start.quaternion[None], 3, axis=0)
    hanging = end is None
    if end is None:
        end = Pose(positions[-1], start.tangent, start.roll)
    return Shape(
        rod=rod,
        start=start,
        end=end,
        nodes=rod.length * s,
        node_positions=positions,
        node_quaternions=quats,
        success=False,
        reason=reason,
        message=message,
        solve_time_s=elapsed,
        hanging=hanging,
    )

"""Public shape solvers: ``solve_segment`` (clamped–clamped) and ``solve_hanging``
(clamped–free), SPEC §1 and §6.

Each call checks its arguments, puts the problem in canonical non-dimensional form
(:mod:`geometry.canonical`), asks the cache, picks the exact planar path when the boundary
conditions lie in one vertical plane with zero twist (every hanging end does), else the 3D
quaternion rod, and maps the solution back to a :class:`~geometry.shape.Shape`.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import replace

import numpy as np

from geometry.canonical import (
    Canonical,
    CanonicalSolution,
    canonicalize,
    quats_rotate_z,
    rotate_z,
    total_twist,
)
from geometry.guess import guess_frames
from geometry.mesh import Mesh, make_mesh
from geometry.newton import NewtonOptions, NewtonResult
from geometry.options import SolverOptions
from geometry.planar import solve_planar_hanging, solve_planar_segment
from geometry.pose import Pose, RodParams
from geometry.rod3d import solve_rod_segment
from geometry.rotations import (
    Array,
    frames_from_quats,
    quat_multiply,
    roll_of_frames,
    tangents_from_quats,
)
from geometry.shape import Shape
from geometry.similarity import ShapeCache

log = logging.getLogger(__name__)

PLANAR_TOL = 1e-9
"""Out-of-plane components (units of L, or of unit vectors) accepted by the planar path."""
TAUT_EPS = 1e-9


DEFAULT_OPTIONS = SolverOptions()


def _check_common(start: object, rod: object, guess: object, options: object) -> None:
    if not isinstance(start, Pose):
        raise ValueError(f"start must be a Pose, got {type(start).__name__}")
    if not isinstance(rod, RodParams):
        raise ValueError(f"rod must be a RodParams, got {type(rod).__name__}")
    if guess is not None and not isinstance(guess, Shape):
        raise ValueError(f"guess must be a Shape or None, got {type(guess).__name__}")
    if options is not None and not isinstance(options, SolverOptions):
        raise ValueError(f"options must be a SolverOptions, got {type(options).__name__}")


def solve_segment(
    start: Pose,
    end: Pose,
    rod: RodParams,
    guess: Shape | None = None,
    *,
    options: SolverOptions | None = None,
    cache: ShapeCache | None = None,
) -> Shape:
    """Equilibrium of a clamped–clamped segment of arc length ``rod.length`` from ``start``
    to ``end`` (SPEC §1 energy, minimised).

    ``guess`` (a nearby previous shape) makes the solve warm and keeps it on the guess's
    branch of equilibria. Returns a :class:`Shape`; a chord ``|p_end − p_start| >= L`` gives
    ``reason='taut'`` without solving, non-convergence ``'did not converge'``. Only bad
    arguments raise (``ValueError`` naming the argument).
    """
    _check_common(start, rod, guess, options)
    if not isinstance(end, Pose):
        raise ValueError(f"end must be a Pose, got {type(end).__name__}")
    opts = options or DEFAULT_OPTIONS
    t_start = time.perf_counter()
    can = canonicalize(start, end, rod)
    assert can.chord is not None
    chord_ratio = float(np.linalg.norm(can.chord))
    if chord_ratio >= 1.0 - TAUT_EPS:
        return _taut_shape(start, end, rod, chord_ratio, time.perf_counter() - t_start)
    planar = opts.planar and (guess is None or guess.planar) and _is_planar(can)
    key = None
    if cache is not None:
        key = cache.key("segment", can, planar, opts)
        hit = cache.lookup(key, guess, lambda sol: _to_shape(sol, can, start, end, rod, 0.0))
        if hit is not None:
            return replace(hit, solve_time_s=time.perf_counter() - t_start)
        if guess is None:
            guess = cache.neighbour(key, lambda sol: _to_shape(sol, can, start, end, rod, 0.0))
    sol = _solve_canonical_segment(can, guess, planar, opts)
    if cache is not None and key is not None:
        cache.store(key, sol, cold=guess is None)
    shape = _to_shape(sol, can, start, end, rod, time.perf_counter() - t_start)
    return replace(shape, warm=guess is not None)


def solve_hanging(
    start: Pose,
    rod: RodParams,
    guess: Shape | None = None,
    *,
    options: SolverOptions | None = None,
    cache: ShapeCache | None = None,
) -> Shape:
    """Equilibrium of a cable clamped at ``start`` and free at arc length ``rod.length``
    (zero force and moment there). Always planar: it hangs in the vertical plane of the
    start tangent (of the start director when the tangent is vertical), untwisted.

    Returns a :class:`Shape` whose ``end`` is the computed free-end pose; failure is
    reported in it. Only bad arguments raise ``ValueError``.
    """
    _check_common(start, rod, guess, options)
    opts = options or DEFAULT_OPTIONS
    t_start = time.perf_counter()
    can = canonicalize(start, None, rod)
    key = None
    if cache is not None:
        key = cache.key("hanging", can, True, opts)
        hit = cache.lookup(key, guess, lambda sol: _to_shape(sol, can, start, None, rod, 0.0))
        if hit is not None:
            return replace(hit, solve_time_s=time.perf_counter() - t_start)
        if guess is None:
            guess = cache.neighbour(key, lambda sol: _to_shape(sol, can, start, None, rod, 0.0))
    sol = _solve_canonical_hanging(can, guess, opts)
    if cache is not None and key is not None:
        cache.store(key, sol, cold=guess is None)
    shape = _to_shape(sol, can, start, None, rod, time.perf_counter() - t_start)
    return replace(shape, warm=guess is not None)


def _planar_angles(q: Array) -> tuple[float, float] | None:
    """``(θ, φ)`` of a canonical frame whose tangent lies in the xz-plane: θ the tangent
    angle from +x towards +z, φ the director's angle from ``b = ŷ × t`` towards ``ŷ``."""
    frame = frames_from_quats(q)
    t, d1 = frame[:, 2], frame[:, 0]
    if abs(t[1]) > PLANAR_TOL:
        return None
    b = np.array([t[2], 0.0, -t[0]])
    return float(np.arctan2(t[2], t[0])), float(np.arctan2(d1[1], d1 @ b))


def _is_planar(can: Canonical) -> bool:
    assert can.chord is not None and can.q1 is not None
    if abs(can.chord[1]) > PLANAR_TOL:
        return False
    a0, a1 = _planar_angles(can.q0), _planar_angles(can.q1)
    if a0 is None or a1 is None:
        return False
    return abs(math.remainder(a0[1] - a1[1], 2 * math.pi)) < 1e-7


def _planar_quats(theta: Array, q0: Array) -> Array:
    half = -0.5 * (theta - theta[0])
    about_y = np.stack([np.cos(half), np.zeros_like(half), np.sin(half), np.zeros_like(half)], 1)
    return quat_multiply(about_y, np.broadcast_to(q0, about_y.shape))


def _guess_quats(guess: Shape, can: Canonical, mesh: Mesh) -> Array:
    nodes = guess.nodes / guess.rod.length
    if nodes.size == mesh.s.size and np.allclose(nodes, mesh.s, rtol=0.0, atol=1e-12):
        q = guess.node_quaternions
    else:
        q = guess.quaternions(np.clip(mesh.s * guess.rod.length, 0.0, guess.rod.length))
    return quats_rotate_z(q, -can.angle)


def _guess_lam(guess: Shape | None, can: Canonical) -> Array | None:
    if guess is None or guess.hanging:
        return None
    scale = guess.rod.length**2 / guess.rod.bending_stiffness
    return rotate_z(guess.end_force * scale, -can.angle)


def _unwrapped_theta(quats: Array) -> Array:
    t = tangents_from_quats(quats)
    return np.unwrap(np.arctan2(t[:, 2], t[:, 0]))


def _nearest(angle: float, target: float) -> float:
    """The angle equal to ``target`` modulo 2π that is nearest to ``angle``."""
    return angle + math.remainder(target - angle, 2 * math.pi)


def _solve_canonical_segment(
    can: Canonical, guess: Shape | None, planar: bool, opts: SolverOptions
) -> CanonicalSolution:
    assert can.chord is not None and can.q1 is not None
    grading = opts.grading_for(can.pi_g)
    newton = opts.newton()
    if planar:
        mesh = make_mesh(opts.planar_segments, grading)
        sol = _planar_segment(can, guess, mesh, replace(newton, max_iter=min(newton.max_iter, 30)))
        if sol.converged:
            return sol
        log.debug("planar segment failed (%s); trying the 3D rod", sol.message)
        guess = None
    mesh = make_mesh(opts.segments, grading)
    if guess is not None:
        quats = _guess_quats(guess, can, mesh)
        quats[0], quats[-1] = can.q0, can.q1
    else:
        quats = guess_frames(can.q0, can.q1, can.chord, mesh)
    lam = _guess_lam(guess, can)
    res = solve_rod_segment(quats, can.chord, can.pi_g, can.gamma, grading, lam, newton, False)
    if not res.result.converged and guess is not None:
        quats = guess_frames(can.q0, can.q1, can.chord, mesh)
        res = solve_rod_segment(quats, can.chord, can.pi_g, can.gamma, grading, None, newton, False)
    if not res.result.converged and opts.ipopt_fallback:
        res = solve_rod_segment(quats, can.chord, can.pi_g, can.gamma, grading, None, newton, True)
    if res.result.converged and res.result.stable is False and opts.retry_unstable:
        rng = np.random.default_rng(0)
        bumped = (
            res.quats
            + 0.05 * rng.standard_normal(res.quats.shape) * np.sin(np.pi * mesh.s)[:, None]
        )
        bumped[0], bumped[-1] = can.q0, can.q1
        again = solve_rod_segment(bumped, can.chord, can.pi_g, can.gamma, grading, None, newton)
        if again.result.converged and again.result.stable:
            res = replace(
                again,
                result=replace(
                    again.result, iterations=again.result.iterations + res.result.iterations
                ),
            )
    positions = mesh.cumulative @ tangents_from_quats(res.quats)
    r = res.result
    return CanonicalSolution(
        mesh.s,
        res.quats,
        positions,
        res.energy,
        res.lam,
        r.converged,
        r.stable,
        r.iterations,
        r.message,
        False,
        total_twist(res.quats),
    )


def _planar_segment(
    can: Canonical, guess: Shape | None, mesh: Mesh, newton: NewtonOptions
) -> CanonicalSolution:
    assert can.chord is not None and can.q1 is not None
    a0, a1 = _planar_angles(can.q0), _planar_angles(can.q1)
    assert a0 is not None and a1 is not None
    if guess is not None:
        theta = _unwrapped_theta(_guess_quats(guess, can, mesh))
    else:
        theta = _unwrapped_theta(guess_frames(can.q0, can.q1, can.chord, mesh))
    theta = theta - theta[0] + a0[0]
    theta[0] = a0[0]
    theta[-1] = _nearest(theta[-1], a1[0])
    chord2 = np.array([can.chord[0], can.chord[2]])
    lam3 = _guess_lam(guess, can)
    lam = None if lam3 is None else lam3[[0, 2]]
    sol = solve_planar_segment(theta, chord2, can.pi_g, mesh, lam, newton)
    if not sol.result.converged and guess is None:
        # the other winding of the end angle (the guess curve's may be the hard one)
        wind = 2 * np.pi if theta[-1] < theta[-2] else -2 * np.pi
        other = theta + wind * mesh.s
        alt = solve_planar_segment(other, chord2, can.pi_g, mesh, None, newton)
        if alt.result.converged:
            sol = alt
    if sol.result.converged and sol.result.stable is False:
        bumped = sol.theta + 0.05 * np.sin(np.pi * mesh.s) * np.cos(3 * np.pi * mesh.s)
        again = solve_planar_segment(bumped, chord2, can.pi_g, mesh, None, newton)
        if again.result.converged and again.result.stable:
            sol = again
    return _planar_solution(sol.theta, sol.lam, sol.energy, sol.result, can.q0, mesh)


def _planar_solution(
    theta: Array, lam: Array, energy: float, result: NewtonResult, q0: Array, mesh: Mesh
) -> CanonicalSolution:
    t2 = np.stack([np.cos(theta), np.zeros_like(theta), np.sin(theta)], axis=1)
    r = result
    return CanonicalSolution(
        mesh.s,
        _planar_quats(theta, q0),
        mesh.cumulative @ t2,
        energy,
        lam,
        r.converged,
        r.stable,
        r.iterations,
        r.message,
        True,
        0.0,
        theta,
    )


def _solve_canonical_hanging(
    can: Canonical, guess: Shape | None, opts: SolverOptions
) -> CanonicalSolution:
    grading = opts.grading_for(can.pi_g)
    mesh = make_mesh(opts.planar_segments, grading, clamped_end=False)
    a0 = _planar_angles(can.q0)
    assert a0 is not None
    theta0 = a0[0]
    if guess is not None:
        theta = _unwrapped_theta(_guess_quats(guess, can, mesh))
        theta = theta - theta[0] + theta0
    else:
        rate = 3.0 * can.pi_g / (1.0 + can.pi_g) * max(1.0, can.pi_g ** (1 / 3))
        theta = theta0 + (-0.5 * np.pi - theta0) * (1.0 - np.exp(-rate * mesh.s))
        if abs(theta0 - 0.5 * np.pi) < 1e-6:
            theta = theta - 0.05 * np.sin(0.5 * np.pi * mesh.s)
    newton = opts.newton()
    sol = solve_planar_hanging(theta, can.pi_g, mesh, newton)
    if sol.result.converged and sol.result.stable is False and opts.retry_unstable:
        again = solve_planar_hanging(sol.theta - 0.1 * mesh.s, can.pi_g, mesh, newton)
        if again.result.converged and again.result.stable:
            sol = again
    return _planar_solution(sol.theta, sol.lam, sol.energy, sol.result, can.q0, mesh)


def _to_shape(
    sol: CanonicalSolution,
    can: Canonical,
    start: Pose,
    end: Pose | None,
    rod: RodParams,
    elapsed: float,
) -> Shape:
    positions = can.origin + rod.length * rotate_z(sol.positions, can.angle)
    quats = quats_rotate_z(sol.quats, can.angle)
    hanging = end is None
    if end is None:
        frame = frames_from_quats(quats[-1])
        end = Pose(positions[-1], frame[:, 2], float(roll_of_frames(frame)))
    force = np.zeros(3)
    if not hanging and sol.lam.size:
        lam3 = sol.lam if sol.lam.size == 3 else np.array([sol.lam[0], 0.0, sol.lam[1]])
        force = rod.bending_stiffness / rod.length**2 * rotate_z(lam3, can.angle)
    energy = rod.bending_stiffness / rod.length * sol.energy
    energy += rod.weight * rod.length * float(start.position[2])
    reason = "" if sol.converged else "did not converge"
    return Shape(
        rod=rod,
        start=start,
        end=end,
        nodes=rod.length * sol.s,
        node_positions=positions,
        node_quaternions=quats,
        success=sol.converged,
        reason=reason,
        message=sol.message,
        energy=energy,
        stable=sol.stable,
        solve_time_s=elapsed,
        iterations=sol.iterations,
        planar=sol.planar,
        hanging=hanging,
        end_force=force,
    )


def _taut_shape(start: Pose, end: Pose, rod: RodParams, ratio: float, elapsed: float) -> Shape:
    s = np.linspace(0.0, 1.0, 3)
    chord = end.position - start.position
    direction = chord / np.linalg.norm(chord) if np.linalg.norm(chord) > 0 else start.tangent
    positions = start.position + rod.length * s[:, None] * direction
    quats = np.repeat(start.quaternion[None], 3, axis=0)
    return Shape(
        rod=rod,
        start=start,
        end=end,
        nodes=rod.length * s,
        node_positions=positions,
        node_quaternions=quats,
        success=False,
        reason="taut",
        message=f"chord/length = {ratio:.6g} >= 1: no inextensible equilibrium",
        solve_time_s=elapsed,
    )

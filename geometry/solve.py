"""Public shape solvers: ``solve_segment`` (clamped–clamped) and ``solve_hanging``
(clamped–free), docs/format.md and §6.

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
from functools import lru_cache

import numpy as np

from geometry.arguments import optional, require
from geometry.bcs import meets_bcs
from geometry.canonical import Canonical, CanonicalSolution, canonicalize, total_twist
from geometry.guess import guess_angles, guess_frames
from geometry.mesh import Mesh, make_mesh
from geometry.newton import NewtonOptions, NewtonResult
from geometry.options import SolverOptions
from geometry.planar import solve_planar_hanging, solve_planar_segment
from geometry.pose import Pose, RodParams
from geometry.rod3d import solve_rod_segment
from geometry.rotations import Array, tangents_from_quats
from geometry.shape import Shape, ShapeReason
from geometry.similarity import ShapeCache
from geometry.transfer import (
    PlanarAngles,
    failed_shape,
    guess_lam,
    guess_quats,
    guess_theta,
    planar_angles,
    planar_data,
    taut_shape,
    to_shape,
)

log = logging.getLogger(__name__)

TAUT_EPS = 1e-9


DEFAULT_OPTIONS = SolverOptions()


MAX_GRAVITY_NUMBER = 1e12
"""Largest Π = w·L³/EI the solvers take on: beyond it the rod is a chain to double
precision (boundary layers of width Π^-½ L far below the mesh), so a solve returns at once
with ``reason='no equilibrium'`` instead of iterating on round-off."""

MIN_LENGTH = 1e-9
"""Shortest rod [m] the solvers take on: below a nanometre a shape is round-off (poses are
compared to 1e-9 m), and the scales EI/L² of the results would overflow."""

MAX_TORSION_RATIO = 1e9
"""Largest GJ/EI the solvers take on (the similarity cache keys it to 1e-9 in int64)."""


def _check_common(
    start: object, rod: object, guess: object, options: object, cache: object
) -> tuple[Pose, RodParams, Shape | None, SolverOptions, ShapeCache | None]:
    """The arguments, type-checked (``ArgumentTypeError`` naming the one that is wrong)."""
    return (
        require(start, Pose, "start"),
        require(rod, RodParams, "rod"),
        optional(guess, Shape, "guess"),
        optional(options, SolverOptions, "options") or DEFAULT_OPTIONS,
        optional(cache, ShapeCache, "cache"),
    )


def _beyond_range(can: Canonical) -> str:
    """Why the solvers cannot take the canonical problem on, or '' when they can (the
    length is checked before: canonical chords of shorter rods could overflow)."""
    if not can.pi_g <= MAX_GRAVITY_NUMBER:
        limit = MAX_GRAVITY_NUMBER
        return f"w·L³/EI = {can.pi_g:.3g} is beyond the solver's range (at most {limit:g})"
    if not can.gamma <= MAX_TORSION_RATIO:
        limit = MAX_TORSION_RATIO
        return f"GJ/EI = {can.gamma:.3g} is beyond the solver's range (at most {limit:g})"
    return ""


def _too_short(rod: RodParams) -> str:
    limit = MIN_LENGTH
    return f"length {rod.length:.3g} m is below the solver's range (at least {limit:g} m)"


def _quiet() -> np.errstate:
    """Floating-point warnings of degenerate iterates are not the user's business: a
    numerical failure is reported in the returned shape. Only the iterative solves run
    under it (a non-default errstate makes every numpy call a little slower)."""
    return np.errstate(all="ignore")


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
    to ``end`` (docs/format.md energy, minimised).

    ``guess`` (a nearby previous shape) makes the solve warm and keeps it on the guess's
    branch of equilibria. Returns a :class:`Shape`; ``success`` False means: a chord
    ``|p_end − p_start| >= L`` (``reason='taut'``, a physical verdict, without solving),
    ``L`` below :data:`MIN_LENGTH`, Π beyond :data:`MAX_GRAVITY_NUMBER` or GJ/EI beyond
    :data:`MAX_TORSION_RATIO` (``'no equilibrium'``, without solving), or Newton and IPOPT
    failing (``'did not converge'``); ``message`` says more. The solvers print nothing
    (details go to ``logging`` at DEBUG). Only bad arguments raise:
    :class:`~geometry.arguments.ArgumentTypeError` (a ``TypeError``, also a ``ValueError``)
    naming the argument of the wrong type.
    """
    start, rod, guess, opts, cache = _check_common(start, rod, guess, options, cache)
    end = require(end, Pose, "end")
    return _segment(start, end, rod, guess, opts, cache)


def _segment(
    start: Pose,
    end: Pose,
    rod: RodParams,
    guess: Shape | None,
    opts: SolverOptions,
    cache: ShapeCache | None,
) -> Shape:
    t_start = time.perf_counter()
    if rod.length < MIN_LENGTH:
        # chord/L in Python floats: a huge quotient is inf, never a numpy overflow warning
        chord_ratio = float(np.linalg.norm(end.position - start.position)) / rod.length
        if chord_ratio >= 1.0 - TAUT_EPS:
            return taut_shape(start, end, rod, chord_ratio, time.perf_counter() - t_start)
        return failed_shape(start, end, rod, _too_short(rod), time.perf_counter() - t_start)
    can = canonicalize(start, end, rod)
    assert can.chord is not None
    chord_ratio = float(np.linalg.norm(can.chord))
    if chord_ratio >= 1.0 - TAUT_EPS:
        return taut_shape(start, end, rod, chord_ratio, time.perf_counter() - t_start)
    beyond = _beyond_range(can)
    if beyond:
        return failed_shape(start, end, rod, beyond, time.perf_counter() - t_start)
    angles = planar_data(can) if opts.planar and (guess is None or guess.planar) else None
    key = None
    if cache is not None:
        key = cache.key("segment", can, angles is not None, opts)
        hit = cache.lookup(key, guess, lambda sol: to_shape(sol, can, start, end, rod, 0.0))
        if hit is not None:
            return _checked(hit, can).replaced(solve_time_s=time.perf_counter() - t_start)
        if guess is None:
            guess = cache.neighbour(key, lambda sol: to_shape(sol, can, start, end, rod, 0.0))
    with _quiet():
        sol = _solve_canonical_segment(can, guess, angles, opts)
    sol, missed = _meeting_bcs(sol, can)
    if cache is not None and key is not None:
        cache.store(key, sol, cold=guess is None)
    elapsed = time.perf_counter() - t_start
    return _with_reason(to_shape(sol, can, start, end, rod, elapsed, guess is not None), missed)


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
    reported in it (``reason`` 'no equilibrium' for L, Π or GJ/EI beyond the limits of
    :func:`solve_segment`, 'did not converge' when Newton fails; a diverged iterate is
    replaced by a straight line along the start tangent). Only bad arguments raise, as for
    :func:`solve_segment`.
    """
    start, rod, guess, opts, cache = _check_common(start, rod, guess, options, cache)
    return _hanging(start, rod, guess, opts, cache)


def _hanging(
    start: Pose,
    rod: RodParams,
    guess: Shape | None,
    opts: SolverOptions,
    cache: ShapeCache | None,
) -> Shape:
    t_start = time.perf_counter()
    if rod.length < MIN_LENGTH:
        return failed_shape(start, None, rod, _too_short(rod), time.perf_counter() - t_start)
    can = canonicalize(start, None, rod)
    beyond = _beyond_range(can)
    if beyond:
        return failed_shape(start, None, rod, beyond, time.perf_counter() - t_start)
    key = None
    if cache is not None:
        key = cache.key("hanging", can, True, opts)
        hit = cache.lookup(key, guess, lambda sol: to_shape(sol, can, start, None, rod, 0.0))
        if hit is not None:
            return _checked(hit, can).replaced(solve_time_s=time.perf_counter() - t_start)
        if guess is None:
            guess = cache.neighbour(key, lambda sol: to_shape(sol, can, start, None, rod, 0.0))
    with _quiet():
        sol = _solve_canonical_hanging(can, guess, opts)
    sol, missed = _meeting_bcs(sol, can)
    if cache is not None and key is not None:
        cache.store(key, sol, cold=guess is None)
    elapsed = time.perf_counter() - t_start
    return _with_reason(to_shape(sol, can, start, None, rod, elapsed, guess is not None), missed)


def _meeting_bcs(sol: CanonicalSolution, can: Canonical) -> tuple[CanonicalSolution, bool]:
    """``sol``, made a failure when it is a success that misses its BCs (and whether)."""
    if not sol.converged:
        return sol, False
    why = meets_bcs(sol, can)
    if not why:
        return sol, False
    log.warning("a converged shape misses its boundary conditions: %s", why)
    return replace(sol, converged=False, stable=None, message=why), True


def _with_reason(shape: Shape, missed: bool) -> Shape:
    return shape.replaced(reason=ShapeReason.BCS_NOT_MET) if missed else shape


def _checked(shape: Shape, can: Canonical) -> Shape:
    """A cache hit, or its failure when its solution misses the request's BCs."""
    found = shape._canonical
    assert isinstance(found, tuple)
    sol, missed = _meeting_bcs(found[0], can)
    if not missed:
        return shape
    failed = to_shape(sol, can, shape.start, None if shape.hanging else shape.end, shape.rod, 0.0)
    return _with_reason(failed, True)


def _planar_quats(theta: Array, q0: Array) -> Array:
    """Frames ``(N+1, 4)``: ``q0`` turned about y by ``θ_i − θ_0`` (closed-form product)."""
    half = -0.5 * (theta - theta[0])
    w, x, y, z = q0
    return np.outer(np.cos(half), [w, x, y, z]) + np.outer(np.sin(half), [-y, z, w, -x])


@lru_cache(maxsize=32)
def _newton_options(opts: SolverOptions, planar: bool) -> NewtonOptions:
    newton = opts.newton()
    return replace(newton, max_iter=min(newton.max_iter, 30)) if planar else newton


def _tangent(q: Array) -> Array:
    """The tangent ``(3,)`` of a unit quaternion (as ``tangents_from_quats``, in scalars)."""
    w, x, y, z = q.tolist()
    return np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])


def _nearest(angle: float, target: float) -> float:
    """The angle equal to ``target`` modulo 2π that is nearest to ``angle``."""
    return angle + math.remainder(target - angle, 2 * math.pi)


def _solve_canonical_segment(
    can: Canonical,
    guess: Shape | None,
    angles: PlanarAngles | None,
    opts: SolverOptions,
) -> CanonicalSolution:
    assert can.chord is not None and can.q1 is not None
    grading = opts.grading_for(can.pi_g)
    newton = _newton_options(opts, False)
    if angles is not None:
        mesh = make_mesh(opts.planar_segments, grading)
        sol = _planar_segment(can, guess, mesh, angles, _newton_options(opts, True))
        if sol.converged:
            return sol
        log.debug("planar segment failed (%s); trying the 3D rod", sol.message)
        guess = None
    mesh = make_mesh(opts.segments, grading)
    if guess is not None:
        quats = guess_quats(guess, can, mesh)
        quats[0], quats[-1] = can.q0, can.q1
    else:
        quats = guess_frames(can.q0, can.q1, can.chord, mesh)
    lam = guess_lam(guess, can)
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
                    again.result,
                    iterations=again.result.iterations + res.result.iterations,
                ),
            )
    quats = res.quats
    nodes = (quats, mesh.cumulative @ tangents_from_quats(quats))
    r = res.result
    return CanonicalSolution(
        mesh.s,
        res.energy,
        res.lam,
        r.converged,
        r.stable,
        r.iterations,
        r.message,
        False,
        total_twist(quats),
        lambda: nodes,
    )


def _planar_segment(
    can: Canonical,
    guess: Shape | None,
    mesh: Mesh,
    angles: PlanarAngles,
    newton: NewtonOptions,
) -> CanonicalSolution:
    assert can.chord is not None and can.q1 is not None
    a0, a1 = angles
    if guess is not None:
        theta = guess_theta(guess, can, mesh)
    else:
        # tangents are all a planar guess needs (no frames to transport)
        theta = guess_angles(_tangent(can.q0), _tangent(can.q1), can.chord, mesh)
    theta = theta - theta[0] + a0[0]
    theta[0] = a0[0]
    theta[-1] = _nearest(theta[-1], a1[0])
    chord2 = np.array([can.chord[0], can.chord[2]])
    lam3 = guess_lam(guess, can)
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
    theta.setflags(write=False)

    def nodes() -> tuple[Array, Array]:
        t2 = np.stack([np.cos(theta), np.zeros_like(theta), np.sin(theta)], axis=1)
        return _planar_quats(theta, q0), mesh.cumulative @ t2

    r = result
    return CanonicalSolution(
        mesh.s,
        energy,
        lam,
        r.converged,
        r.stable,
        r.iterations,
        r.message,
        True,
        0.0,
        nodes,
        theta,
    )


def _solve_canonical_hanging(
    can: Canonical, guess: Shape | None, opts: SolverOptions
) -> CanonicalSolution:
    grading = opts.grading_for(can.pi_g)
    mesh = make_mesh(opts.planar_segments, grading, clamped_end=False)
    a0 = planar_angles(can.q0)
    assert a0 is not None
    theta0 = a0[0]
    if guess is not None:
        theta = guess_theta(guess, can, mesh)
        theta = theta - theta[0] + theta0
    else:
        rate = 3.0 * can.pi_g / (1.0 + can.pi_g) * max(1.0, can.pi_g ** (1 / 3))
        theta = theta0 + (-0.5 * np.pi - theta0) * (1.0 - np.exp(-rate * mesh.s))
        if abs(theta0 - 0.5 * np.pi) < 1e-6:
            theta = theta - 0.05 * np.sin(0.5 * np.pi * mesh.s)
    newton = _newton_options(opts, False)
    sol = solve_planar_hanging(theta, can.pi_g, mesh, newton)
    if sol.result.converged and sol.result.stable is False and opts.retry_unstable:
        again = solve_planar_hanging(sol.theta - 0.1 * mesh.s, can.pi_g, mesh, newton)
        if again.result.converged and again.result.stable:
            sol = again
    return _planar_solution(sol.theta, sol.lam, sol.energy, sol.result, can.q0, mesh)

"""The canonical solves: planar segment, 3D segment and hanging rod (docs/shape-model.md).

:mod:`geometry.solve` checks arguments, canonicalises, asks the cache and checks the BCs;
this module turns one canonical problem into a :class:`CanonicalSolution`: the planar path
when it applies (its equilibrium also checked out of the plane,
:mod:`geometry.outofplane`), else the 3D rod from a warm or cold start, with the retries of
docs/shape-model.md.
"""

from __future__ import annotations

import logging
import math
from dataclasses import replace
from functools import lru_cache

import numpy as np

from geometry.canonical import Canonical, CanonicalSolution, total_twist
from geometry.catenary import heavy_start
from geometry.guess import guess_angles, guess_frames
from geometry.heavy_cold import cold_heavy
from geometry.mesh import Mesh, make_mesh
from geometry.newton import NewtonOptions, NewtonResult
from geometry.options import SolverOptions
from geometry.outofplane import stable_out_of_plane
from geometry.planar import solve_planar_hanging, solve_planar_segment
from geometry.rod3d import RodSolution, solve_rod_segment
from geometry.rotations import Array, quat_multiply, tangents_from_quats
from geometry.shape import Shape
from geometry.transfer import (
    PlanarAngles,
    guess_lam,
    guess_quats,
    guess_theta,
    planar_angles,
)

log = logging.getLogger(__name__)


def planar_quats(theta: Array, q0: Array) -> Array:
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


def solve_canonical_segment(
    can: Canonical,
    guess: Shape | None,
    angles: PlanarAngles | None,
    opts: SolverOptions,
    planar_bcs: PlanarAngles | None = None,
) -> CanonicalSolution:
    """The canonical solution: the planar path when ``angles`` (the end angles of planar BCs
    whose guess, if any, is planar), else the 3D rod, warm from ``guess`` or cold.
    ``planar_bcs``: the end angles when the BCs are planar but the guess is not (a 3D
    branch): the 3D rod follows it and the solution goes back to the planar path when the
    branch returns to the plane or ends unstable (``opts.out_of_plane``)."""
    assert can.chord is not None and can.q1 is not None
    grading = opts.grading_for(can.pi_g)
    if angles is not None:
        mesh = make_mesh(opts.planar_segments, grading)
        newton = _newton_options(opts, True)
        if guess is None:
            fast = _one_call_heavy(can, mesh, angles, newton, opts)
            if fast is not None:
                return fast
        heavy = None if guess is not None else heavy_start(can, mesh, angles)
        sol = None if heavy is None else _planar_segment(can, heavy, False, mesh, angles, newton)
        if sol is None or not sol.converged or sol.stable is False:
            # light, warm, or the catenary did not lead to a stable equilibrium: the
            # Bézier curve or the guess
            start = _planar_start(can, guess, mesh, angles)
            sol = _planar_segment(can, start, guess is None, mesh, angles, newton)
        if sol.converged:
            return _checked_out_of_plane(can, sol, mesh, angles, opts)
        log.debug("planar segment failed (%s); trying the 3D rod", sol.message)
        guess = None
    mesh = make_mesh(opts.segments, grading)
    if guess is not None:
        quats = guess_quats(guess, can, mesh)
        quats[0], quats[-1] = can.q0, can.q1
        back = planar_bcs is not None and opts.out_of_plane
        # planar BCs (``back``): no retries here, an unstable or failed 3D branch goes back
        # to the planar path
        lam = guess_lam(guess, can)
        res = _rod_attempt(can, quats, lam, mesh, opts, ipopt=False, retry=not back)
        if not res.result.converged and not back:
            res = _rod_attempt(can, guess_frames(can.q0, can.q1, can.chord, mesh), None, mesh, opts)
        sol3 = _rod_solution(res, mesh, res.result.iterations)
        if not back:
            return sol3
        assert planar_bcs is not None
        if sol3.converged and sol3.stable:
            # a 3D branch of planar BCs that has come back to the plane: the planar path
            return _replanarised(can, sol3, planar_bcs, opts) or sol3
        # a 3D guess of planar BCs that ends unstable or nowhere: the planar path, cold
        log.debug("3D warm start of planar BCs: %s, stable %s", sol3.message, sol3.stable)
        return solve_canonical_segment(can, None, planar_bcs, opts)
    return _coldest(can, mesh, opts)


def _one_call_heavy(
    can: Canonical, mesh: Mesh, angles: PlanarAngles, newton: NewtonOptions, opts: SolverOptions
) -> CanonicalSolution | None:
    """The path below from the catenary start of a heavy segment, in one call
    (:mod:`geometry.heavy_cold`) where it ends at a stable equilibrium; None elsewhere."""
    fast = cold_heavy(can, mesh, angles, newton, opts.out_of_plane)
    if fast is None:
        return None
    theta, lam, energy, iterations = fast
    result = NewtonResult(theta[1:-1], lam, True, iterations, True, "converged", energy)
    return _planar_solution(theta, lam, energy, result, can.q0, mesh)


def _checked_out_of_plane(
    can: Canonical, sol: CanonicalSolution, mesh: Mesh, angles: PlanarAngles, opts: SolverOptions
) -> CanonicalSolution:
    """The converged planar ``sol``, tested out of its plane when it is stable in it
    (``opts.out_of_plane``); when it is unstable out of the plane, the stable equilibrium
    the 3D rod reaches from it (planar again when it lies in the plane), else ``sol`` with
    ``stable`` False."""
    if sol.stable is not True or not opts.out_of_plane:
        return sol
    stable = _stable_out_of_plane(can, sol, mesh, opts)
    if stable is not False:
        return sol if stable else replace(sol, stable=None)
    escaped = _out_of_plane(can, sol, mesh, opts)
    if escaped is None:
        return replace(sol, stable=False)
    return _replanarised(can, escaped, angles, opts) or escaped


REPLANAR_TOL = 1e-2
"""Largest out-of-plane offset (units of L), tangent component and total twist [rad] of a
3D solution of planar BCs that is taken back to the planar path (which must then find an
equilibrium stable in 3D: a 3D descent along a nearly flat mode stops ~1e-3 L short of it)."""


def _replanarised(
    can: Canonical, sol3: CanonicalSolution, angles: PlanarAngles, opts: SolverOptions
) -> CanonicalSolution | None:
    """The planar solution on the planar mesh warm from the 3D ``sol3`` when ``sol3`` lies in
    the plane and the planar one is stable in 3D too, else None."""
    quats, positions = sol3.quats, sol3.positions
    tangents = tangents_from_quats(quats)
    off = max(np.abs(positions[:, 1]).max(), np.abs(tangents[:, 1]).max(), abs(sol3.twist))
    if not off <= REPLANAR_TOL:
        return None
    mesh = make_mesh(opts.planar_segments, opts.grading_for(can.pi_g))
    theta = np.interp(mesh.s, sol3.s, np.unwrap(np.arctan2(tangents[:, 2], tangents[:, 0])))
    theta = theta - theta[0] + angles[0][0]
    theta[-1] = _nearest(theta[-1], angles[1][0])
    sol = _planar_segment(can, theta, False, mesh, angles, _newton_options(opts, True))
    if not (sol.converged and sol.stable and _stable_out_of_plane(can, sol, mesh, opts)):
        return None
    return replace(sol, iterations=sol.iterations + sol3.iterations)


def _stable_out_of_plane(
    can: Canonical, sol: CanonicalSolution, mesh: Mesh, opts: SolverOptions
) -> bool | None:
    """:func:`~geometry.outofplane.stable_out_of_plane` of the converged planar ``sol``."""
    assert sol.theta is not None and can.chord is not None
    chord2 = np.array([can.chord[0], can.chord[2]])
    newton = _newton_options(opts, True)
    return stable_out_of_plane(
        sol.theta, sol.lam, chord2, can.pi_g, can.gamma, mesh, opts.grading_for(can.pi_g), newton
    )


TWIST_BRANCHES = (0.0, 2 * math.pi, -2 * math.pi)
"""Extra uniform twist [rad] added to the cold guess (whose twist spreads the roll mismatch
in (−π, π]): a cold 3D solve tries each and keeps the lowest-energy stable equilibrium."""


def _coldest(can: Canonical, mesh: Mesh, opts: SolverOptions) -> CanonicalSolution:
    """A cold 3D solve (no history): the lowest-energy stable equilibrium over the twist
    branches of :data:`TWIST_BRANCHES` (only the first with ``opts.cold_branches`` False);
    a stable one beats an unstable one, a converged one a failure."""
    assert can.chord is not None and can.q1 is not None
    base = guess_frames(can.q0, can.q1, can.chord, mesh)
    best: RodSolution | None = None
    iterations = 0
    for extra in TWIST_BRANCHES if opts.cold_branches else TWIST_BRANCHES[:1]:
        quats = base if extra == 0.0 else _twisted(base, extra * mesh.s)
        res = _rod_attempt(can, quats, None, mesh, opts, ipopt=extra == 0.0)
        iterations += res.result.iterations
        if best is None or _rank(res) < _rank(best):
            best = res
    assert best is not None
    return _rod_solution(best, mesh, iterations)


def _rank(res: RodSolution) -> tuple[int, float]:
    r = res.result
    return (0 if r.stable else 1 if r.converged else 2), res.energy if r.converged else 0.0


def _twisted(quats: Array, angle: Array) -> Array:
    """Frames ``(N+1, 4)`` turned about their own tangents by ``angle`` ``(N+1,)``."""
    half = 0.5 * angle
    zero = np.zeros_like(half)
    return quat_multiply(quats, np.stack([np.cos(half), zero, zero, np.sin(half)], axis=1))


def _rod_attempt(
    can: Canonical,
    quats: Array,
    lam: Array | None,
    mesh: Mesh,
    opts: SolverOptions,
    ipopt: bool = True,
    retry: bool = True,
) -> RodSolution:
    """Newton from ``quats``; IPOPT when it fails (``ipopt`` and the option); when it lands
    on an unstable equilibrium, one retry (Newton only) from a perturbed start (``retry``
    and the option)."""
    assert can.chord is not None and can.q1 is not None
    grading = opts.grading_for(can.pi_g)
    newton = _newton_options(opts, False)
    res = solve_rod_segment(quats, can.chord, can.pi_g, can.gamma, grading, lam, newton, False)
    if not res.result.converged and ipopt and opts.ipopt_fallback:
        res = solve_rod_segment(quats, can.chord, can.pi_g, can.gamma, grading, None, newton, True)
    if res.result.converged and res.result.stable is False and retry and opts.retry_unstable:
        rng = np.random.default_rng(0)
        bumped = (
            res.quats
            + 0.05 * rng.standard_normal(res.quats.shape) * np.sin(np.pi * mesh.s)[:, None]
        )
        bumped[0], bumped[-1] = can.q0, can.q1
        # no IPOPT: it has no inertia control and would end on a saddle again
        again = solve_rod_segment(
            bumped, can.chord, can.pi_g, can.gamma, grading, None, newton, False
        )
        if again.result.converged and again.result.stable:
            iterations = again.result.iterations + res.result.iterations
            res = replace(again, result=replace(again.result, iterations=iterations))
    return res


def _rod_solution(res: RodSolution, mesh: Mesh, iterations: int) -> CanonicalSolution:
    quats = res.quats
    nodes = (quats, mesh.cumulative @ tangents_from_quats(quats))
    r = res.result
    return CanonicalSolution(
        mesh.s,
        res.energy,
        res.lam,
        r.converged,
        r.stable,
        iterations,
        r.message,
        False,
        total_twist(quats),
        lambda: nodes,
    )


OUT_OF_PLANE_KICK = 0.2
"""Size [rad] of the out-of-plane rotation of the frames from which the 3D rod is solved
when a planar equilibrium is unstable out of its plane."""


def _out_of_plane(
    can: Canonical, planar: CanonicalSolution, pmesh: Mesh, opts: SolverOptions
) -> CanonicalSolution | None:
    """The 3D equilibrium reached from the out-of-plane-unstable planar one ``planar``,
    kicked out of its plane (else from the cold 3D guess); None when neither gives a
    stable equilibrium."""
    assert can.chord is not None and can.q1 is not None and planar.theta is not None
    grading = opts.grading_for(can.pi_g)
    mesh = make_mesh(opts.segments, grading)
    theta = np.interp(mesh.s, pmesh.s, planar.theta)
    quats = planar_quats(theta, can.q0)
    # generic smooth kicks (tilt c and twist a, zero at the clamps): Newton's descent with
    # inertia control grows their components along the unstable modes
    x = np.pi * mesh.s
    lam = np.array([planar.lam[0], 0.0, planar.lam[1]])
    newton = _newton_options(opts, False)
    cos, sin = np.cos(theta), np.sin(theta)
    starts: list[tuple[Array, Array | None]] = []
    for sign in (1.0, -1.0):
        c = sign * OUT_OF_PLANE_KICK * (np.sin(x) + 0.5 * np.sin(2 * x) + 0.25 * np.sin(3 * x))
        a = OUT_OF_PLANE_KICK * (np.sin(x) - 0.5 * np.sin(2 * x) + 0.25 * np.sin(3 * x))
        omega = np.stack([a * cos - c * sin, np.zeros_like(a), a * sin + c * cos], axis=1)
        turn = np.concatenate([np.ones((omega.shape[0], 1)), 0.5 * omega], axis=1)
        kicked = quat_multiply(turn, quats)
        kicked[0], kicked[-1] = can.q0, can.q1
        starts.append((kicked, lam))
    # second the cold guess: a bulge that turns over about its chord to hang the other way
    # (a long, nearly flat descent from a kick) is the cold guess's gravity-wise bump
    starts.insert(1, (guess_frames(can.q0, can.q1, can.chord, mesh), None))
    for start, lam0 in starts:
        res = solve_rod_segment(start, can.chord, can.pi_g, can.gamma, grading, lam0, newton, False)
        r = res.result
        log.debug(
            "unstable out of plane: 3D %s in %d, stable %s", r.message, r.iterations, r.stable
        )
        if r.converged and r.stable:
            break
    if not (r.converged and r.stable):
        return None
    return _rod_solution(res, mesh, r.iterations + planar.iterations)


def _planar_start(
    can: Canonical, guess: Shape | None, mesh: Mesh, angles: PlanarAngles
) -> tuple[Array, Array | None]:
    """The planar Newton's start: node angles ``(N+1,)`` meeting the end angles, and the
    multipliers ``(2,)`` of a guess (None cold)."""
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
    lam3 = guess_lam(guess, can)
    return theta, None if lam3 is None else lam3[[0, 2]]


def _planar_segment(
    can: Canonical,
    start: Array | tuple[Array, Array | None],
    cold: bool,
    mesh: Mesh,
    angles: PlanarAngles,
    newton: NewtonOptions,
) -> CanonicalSolution:
    """Planar Newton from ``start`` (angles, or angles and multipliers); ``cold`` continues
    it once by as many iterations when it stops at its limit, then allows the other winding
    of the end angle when it still fails."""
    assert can.chord is not None
    theta, lam = start if isinstance(start, tuple) else (start, None)
    chord2 = np.array([can.chord[0], can.chord[2]])
    sol = solve_planar_segment(theta, chord2, can.pi_g, mesh, lam, newton)
    if not sol.result.converged and cold and sol.result.iterations >= newton.max_iter:
        # a slow descent (a nearly taut rod) is not a wrong winding: the other winding
        # converges there onto a kink of one element-sized loop (issue 21's chain-102)
        more = solve_planar_segment(sol.theta.copy(), chord2, can.pi_g, mesh, sol.lam, newton)
        if more.result.converged:
            iterations = sol.result.iterations + more.result.iterations
            sol = replace(more, result=replace(more.result, iterations=iterations))
    if not sol.result.converged and cold:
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
        return planar_quats(theta, q0), mesh.cumulative @ t2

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


def solve_canonical_hanging(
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

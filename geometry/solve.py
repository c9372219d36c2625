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

import numpy as np

from geometry.arguments import optional, require
from geometry.bcs import meets_bcs
from geometry.canonical import Canonical, CanonicalSolution, canonicalize
from geometry.canonical_solve import solve_canonical_hanging as _solve_canonical_hanging
from geometry.canonical_solve import solve_canonical_segment as _solve_canonical_segment
from geometry.options import SolverOptions
from geometry.pose import Pose, RodParams
from geometry.shape import Shape, ShapeReason
from geometry.similarity import ShapeCache
from geometry.transfer import (
    failed_shape,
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
    # |chord| as np.linalg.norm computes it (x·x, then the square root), without its calls
    chord_ratio = math.sqrt(float(can.chord.dot(can.chord)))
    if chord_ratio >= 1.0 - TAUT_EPS:
        return taut_shape(start, end, rod, chord_ratio, time.perf_counter() - t_start)
    beyond = _beyond_range(can)
    if beyond:
        return failed_shape(start, end, rod, beyond, time.perf_counter() - t_start)
    bcs = planar_data(can) if opts.planar else None
    angles = bcs if guess is None or guess.planar else None
    key = None
    if cache is not None:
        key = cache.key("segment", can, angles is not None, opts)
        hit = cache.lookup(key, guess, lambda sol: to_shape(sol, can, start, end, rod, 0.0))
        if hit is not None:
            return _checked(hit, can).replaced(solve_time_s=time.perf_counter() - t_start)
        if guess is None:
            guess = cache.neighbour(key, lambda sol: to_shape(sol, can, start, end, rod, 0.0))
    with _quiet():
        sol = _solve_canonical_segment(can, guess, angles, opts, bcs)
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

"""Build the compiled-function cache before timed work starts (``dlotamp bench``).

A process that meets an empty cache runs its shape functions interpreted while it compiles
them in the background (:mod:`geometry.compiled`), which costs CPU time and changes its
speed midway; timed runs would then depend on the cache's state. :func:`build_cache`
pays that once, up front.
"""

from __future__ import annotations

import numpy as np

from geometry import (
    banded_lapack,
    catenary,
    guess,
    heavy_cold,
    outofplane,
    planar,
    planar_newton,
    rod3d,
)
from geometry.compiled import CompiledFunction, wait_for_compiles
from geometry.pose import Pose, RodParams
from geometry.solve import SolverOptions, solve_hanging, solve_segment

FACTORIES = (
    rod3d.rod_functions,
    banded_lapack._pivot_function,
    planar.planar_step_function,
    guess._curve_function,
    planar.planar_functions,
    outofplane._mapped_element,
    outofplane._check_function,
    catenary._start_function,
    planar_newton.newton_function,
    heavy_cold.cold_function,
)
"""The per-process factories (``lru_cache``) of the solver's compiled functions: clearing
them makes the next solve resolve its functions again (load or build)."""

_ROD = RodParams(2.0, 0.3, 0.2, 1.0)
_START = Pose(np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]))
_ENDS = (
    Pose(np.array([1.2, 0.0, 0.8]), np.array([1.0, 0.0, 0.0])),
    Pose(np.array([1.0, 0.6, 1.1]), np.array([0.0, 1.0, 0.0]), 0.3),
)


def build_cache(
    options: SolverOptions | None = None, timeout_s: float | None = None
) -> dict[str, bool]:
    """Load or build every compiled function the default solver paths use with ``options``
    (default :class:`SolverOptions`): the 3D rod's, the planar segment's, the guesses' and
    the out-of-plane test's (each resolved, whether or not a solve would call it), after
    solving one planar, one 3D and one hanging shape (for any other a solve needs); wait
    for the builds (each at most ``timeout_s`` s).

    Returns ``{function and discretisation: native}`` (False where it runs interpreted: no
    compiler, a refused cache, a failed or unfinished compile). Never raises for a shape
    that does not converge (the functions are resolved all the same).
    """
    opts = options if options is not None else SolverOptions()
    for end in _ENDS:
        solve_segment(_START, end, _ROD, options=opts)
    solve_hanging(_START, _ROD, options=opts)
    rod = rod3d.rod_functions(opts.segments)
    functions: list[CompiledFunction] = [rod.full, rod.merit, rod.step, guess._curve_function()]
    functions += [*planar.planar_functions(opts.planar_segments)]
    functions.append(planar.planar_step_function(opts.planar_segments))
    functions.append(planar_newton.newton_function(opts.planar_segments))
    functions.append(catenary._start_function(opts.planar_segments))
    functions.append(heavy_cold.cold_function(opts.planar_segments))
    if opts.out_of_plane:
        # the out-of-plane test's elements and inertia, on the planar mesh and (for the
        # extrapolated curvature of a shape it calls unstable) on the one of half its segments
        functions.append(outofplane._check_function(opts.planar_segments))
        for n in {opts.planar_segments, opts.planar_segments // 2}:
            functions.append(outofplane._mapped_element(n))
            functions.append(planar_newton.newton_function(n))
            functions.append(banded_lapack._pivot_function(4, 2 * (n - 1)))
    for fun in functions:
        fun.wait(0.0)  # resolves it: loaded, or built and compiling
    return wait_for_compiles(timeout_s)

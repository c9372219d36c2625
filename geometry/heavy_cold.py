"""The cold solve of a heavy planar segment in one compiled call (issue 21, item 5).

A cold planar solve of a heavy segment (``Π >= HEAVY_GRAVITY_NUMBER``) is, on its usual
path, three compiled calls with Python between them: the catenary start
(:func:`geometry.catenary.catenary_start`, then :func:`~geometry.catenary.heavy_start`
fixes its end angles), the Newton iterations (:mod:`geometry.planar_newton`) and the
out-of-plane test (:func:`geometry.outofplane.out_of_plane_stable`). :func:`cold_graph`
chains the three graphs in one function, with the end angles fixed in between by the same
operations (``math.remainder`` as ``fmod`` and one exact correction). Python reads the
outcome: where the catenary applies, its root converged, the iterations converged (all of
them plain) and the equilibrium is stable out of its plane, that is the answer, the same
bit for bit as the usual path's (tested); anywhere else :func:`cold_heavy` returns None and
the usual path runs from the start (same inputs, same answer), which costs the call
(about 40 µs) on the few segments that take it.
"""

from __future__ import annotations

import logging
import math
from functools import lru_cache, partial

import casadi as ca
import numpy as np

from geometry import catenary
from geometry import planar_newton as pn
from geometry.canonical import Canonical
from geometry.compiled import CompiledFunction
from geometry.mesh import Mesh
from geometry.newton import NewtonOptions
from geometry.newton import log as newton_log
from geometry.outofplane import _check_graph, summary_verdict
from geometry.planar import _segment_parameters
from geometry.rotations import Array
from geometry.transfer import PlanarAngles

# the head of the output: the catenary applies, its root converged, the Newton state's
# status, iterations and energy, the out-of-plane summary (4); then λ (2), θ (N+1)
APPLIES, ROOTS, STATUS, DONE, ENERGY, SUMMARY = 0, 1, 2, 3, 4, 5
LAM = SUMMARY + 4
THETA = LAM + 2


def _remainder(x: ca.MX, y: float) -> tuple[ca.MX, ca.MX]:
    """``math.remainder(x, y)`` and whether it is exact here: ``fmod`` is exact, and the
    correction by ``y`` of a remainder beyond ``y/2`` is exact (Sterbenz); a tie
    (``|fmod| = y/2``, where ``remainder`` rounds to the even multiple) is not decided here."""
    r = ca.fmod(x, y)
    out = pn.select(r > 0.5 * y, r - y, pn.select(r < -0.5 * y, r + y, r))
    return out, ca.fabs(r) != 0.5 * y


def cold_graph(n_segments: int) -> ca.Function:
    """``(s, b (N+1), q = (θ₀, θ₁, span, rise, Π), γ, mesh (3N+2), settings (3), radius)
    -> out``: :func:`geometry.catenary._start_graph`, the end angles as
    :func:`geometry.catenary.heavy_start` fixes them, :func:`geometry.planar_newton.newton_graph`
    from there (with the trust radius ``radius``), and where it converged
    :func:`geometry.outofplane._check_graph`; ``out`` as the indices above."""
    n = n_segments
    s, b, q = ca.MX.sym("s", n + 1), ca.MX.sym("b", n + 1), ca.MX.sym("q", 5)
    gamma, mesh = ca.MX.sym("gamma"), ca.MX.sym("mesh", 3 * n + 2)
    opts, radius = ca.MX.sym("settings", pn.SETTINGS), ca.MX.sym("radius")
    th0, th1, span, rise, pi_g = (q[i] for i in range(5))
    theta, lam, flags = catenary._start_graph(n)(s, b, q)
    # heavy_start: theta += th0 − theta[0]; theta[0] = th0; the end on its nearest winding
    theta = theta + (th0 - theta[0])
    shifted_end = theta[n]
    turn, exact = _remainder(th1 - shifted_end, 2.0 * math.pi)
    end = shifted_end + turn
    x = theta[1:n]
    newton = pn.newton_graph(n)
    state = ca.vertcat(float(pn.Status.RUNNING), 0.0, 1.0, radius, 0.0, lam, x)
    par = ca.vertcat(span, rise, pi_g, th0, end, mesh)
    usable = pn.all_of(flags[0], flags[1], exact)
    solved = pn.skippable("heavy_cold_newton", newton)(usable, state, par, opts)
    converged = solved[pn.STATUS] == float(pn.Status.CONVERGED)
    lam_out, theta_out = solved[pn.LAM : pn.X], ca.vertcat(th0, solved[pn.X :], end)
    check = _check_graph(n)
    no_check = ca.Function(
        "heavy_cold_unchecked", check.mx_in(), [ca.DM([0.0, math.nan, 1.0, 0.0])]
    )
    summary = ca.Function.if_else("heavy_cold_check", check, no_check)(
        converged, theta_out, lam_out, ca.vertcat(pi_g, gamma), mesh[:n], mesh[n : 2 * n + 1],
        mesh[2 * n + 1 :],
    )  # fmt: skip
    head = ca.vertcat(flags[0], ca.logic_and(flags[1], exact), solved[pn.STATUS],
                      solved[pn.DONE], solved[pn.ENERGY], summary)  # fmt: skip
    out = ca.vertcat(head, lam_out, theta_out)
    return ca.Function("heavy_cold", [s, b, q, gamma, mesh, opts, radius], [out])


@lru_cache(maxsize=16)
def cold_function(n_segments: int) -> CompiledFunction:
    """The compiled (when possible) :func:`cold_graph`."""
    return CompiledFunction("heavy_cold", (n_segments,), partial(cold_graph, n_segments))


def cold_heavy(
    can: Canonical, mesh: Mesh, angles: PlanarAngles, newton: NewtonOptions, out_of_plane: bool
) -> tuple[Array, Array, float, int] | None:
    """The cold planar equilibrium of the heavy canonical segment ``can`` as the usual path
    finds it from the catenary — node angles ``(N+1,)``, multipliers ``(2,)``, energy and
    Newton iterations — when it is stable in its plane (and, with ``out_of_plane``, out of
    it) and every iteration was plain; None otherwise (light, the catenary does not apply,
    or anything the usual path decides in Python), and then the usual path must run."""
    # the module's threshold, read at the call (as heavy_start reads it)
    if can.pi_g < catenary.HEAVY_GRAVITY_NUMBER or not newton.inertia_control:
        return None
    if newton_log.isEnabledFor(logging.DEBUG):
        return None  # the usual path logs its iterations
    assert can.chord is not None
    span, rise = float(can.chord[0]), float(can.chord[2])
    if not catenary._chord_fits(span, rise):
        return None
    (th0, _), (th1, _) = angles
    q = np.array((th0, th1, span, rise, can.pi_g))
    conf, mesh_par = pn.settings(newton), _segment_parameters(mesh)
    (out,) = cold_function(mesh.n_segments)(
        mesh.s, mesh.b, q, can.gamma, mesh_par, conf, newton.max_step
    )
    applies, roots, status, done, energy, *summary = out[:LAM].tolist()
    if not (applies and roots and status == pn.Status.CONVERGED):
        return None
    if out_of_plane and summary_verdict(*summary) is not True:
        return None
    return out[THETA:], out[LAM:THETA], energy, int(done)

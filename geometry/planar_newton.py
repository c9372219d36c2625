"""The planar segment's plain Newton iterations in one compiled call (issue 21, item 5).

:func:`geometry.newton.newton_kkt` runs one compiled step per iteration
(:mod:`geometry.planar_step`) and decides in Python what to do with it. Most iterations of
a planar solve are *plain*: the unshifted Hessian already gives a descent step, and the
step is either the final one, short enough to take whole, or accepted whole by the merit
test. :func:`newton_graph` runs up to :data:`ITERATIONS` such iterations in one call,
with the same arithmetic in the same order as ``newton_kkt`` (the step is the same
compiled function, the decisions are its comparisons), and hands the iterate back to
Python at the first iteration that is not plain: one that needs an inertia shift, fails a
finiteness or rank test, or whose full step the merit test rejects (backtracking and the
second-order correction stay in Python). Python runs that one iteration and calls again.
The iterates, multipliers, iteration counts and verdicts are those of the Python loop
(tested bit for bit); what changes is that a cold solve's three or four steps cost one
call and no Python between them.

An iteration branch is a ``Switch``: an iteration past the end (converged, handed back, or
the iteration limit) evaluates nothing but the test.
"""

from __future__ import annotations

from enum import IntEnum
from functools import lru_cache, partial

import casadi as ca
import numpy as np

from geometry.banded_step import _HEAD, scalar_count
from geometry.compiled import CompiledFunction
from geometry.newton import Iterate, NewtonOptions, NewtonResult, PlainIterations
from geometry.planar_step import step_graph
from geometry.rotations import Array

ITERATIONS = 12
"""Plain iterations one call may run (a cold heavy solve takes 3–6; a call that runs out
is called again)."""


class Status(IntEnum):
    """Where a call of the fused iterations stopped (the first entry of its state)."""

    RUNNING = 0
    """Ran out of iterations (or reached the iteration limit): call again or stop."""
    CONVERGED = 1
    """The step was below ``step_tol``: the state holds ``x + dx``, the new multipliers and
    the energy at ``x + dx``; the solution is stable (the unshifted reduced Hessian is
    positive definite)."""
    HANDED_BACK = 2
    """The next iteration is not plain: the state is the iterate before it, for Python."""


# the state: status, iterations done, ν, radius, energy (at convergence), λ (2), x (n)
STATUS, DONE, NU, RADIUS, ENERGY, LAM = 0, 1, 2, 3, 4, 5
X = LAM + 2
# the settings: the iteration limit, step_tol, full_step_below
_LIMIT, _STEP_TOL, _FULL_BELOW = 0, 1, 2
SETTINGS = 3


@lru_cache(maxsize=16)
def settings(options: NewtonOptions) -> Array:
    """The ``settings`` input of :func:`newton_graph` for ``options`` (read-only)."""
    out = np.array([float(options.max_iter), options.step_tol, options.full_step_below])
    out.setflags(write=False)
    return out


def _finite(v: ca.MX) -> ca.MX:
    """``math.isfinite(v)``: ``|v| < ∞`` is false for ±∞ and NaN."""
    return ca.fabs(v) < ca.inf


def select(condition: ca.MX, if_true: ca.MX | float, if_false: ca.MX | float) -> ca.MX:
    """``if_true`` where ``condition`` else ``if_false``, exactly: a ``Switch`` of the two
    evaluated values (MX's plain ``if_else`` adds the two masked branches, which turns a
    −0.0 into +0.0; its short-circuit form re-evaluates each branch's whole expression)."""
    size = if_true.numel() if isinstance(if_true, ca.MX) else 1
    return _pick(size)(condition, if_true, if_false)


@lru_cache(maxsize=64)
def _pick(size: int) -> ca.Function:
    """``(condition, a, b) -> a if condition else b`` for ``(size,)`` values."""
    a, b = ca.MX.sym("a", size), ca.MX.sym("b", size)
    first = ca.Function(f"pick_first_{size}", [a, b], [a])
    second = ca.Function(f"pick_second_{size}", [a, b], [b])
    return ca.Function.if_else(f"pick_{size}", first, second)


def skippable(name: str, fun: ca.Function) -> ca.Function:
    """``(condition, *inputs of fun) ->`` ``fun``'s output where ``condition``, else its first
    input unchanged (a ``Switch``: a skipped call evaluates nothing); ``fun``'s first output
    has the shape of its first input."""
    args = fun.mx_in()
    return ca.Function.if_else(name, fun, ca.Function(f"{name}_idle", args, [args[0]]))


def all_of(*conditions: ca.MX) -> ca.MX:
    """The conjunction of ``conditions``."""
    out = conditions[0]
    for c in conditions[1:]:
        out = ca.logic_and(out, c)
    return out


def _positive_count2(s00: ca.MX, s01: ca.MX, s10: ca.MX, s11: ca.MX) -> ca.MX:
    """:func:`geometry.banded_step._positive_count2` as an expression."""
    return ca.if_else(s00 * s11 - s01 * s10 < 0, 1, ca.if_else(s00 + s11 > 0, 2, 0))


def _iteration(n_segments: int) -> ca.Function:
    """``(state, par, settings) -> state'``: one plain iteration of ``newton_kkt`` from a
    running state (see :class:`Status`)."""
    n = n_segments - 1
    step = step_graph(n_segments)
    state = ca.MX.sym("state", X + n)
    par = ca.MX.sym("par", step.size1_in(2))
    opts = ca.MX.sym("settings", SETTINGS)
    x, lam = state[X:], state[LAM:X]
    nu, radius, done = state[NU], state[RADIUS], state[DONE]
    out, dx, _, x_try = step(x, lam, par, 0.0, radius)
    v = [out[i] for i in range(scalar_count(2))]
    f, g_sum, band_sum, y_sum, neg, smallest, scale, det, size, slope_g = v[:_HEAD]
    lam_new = out[_HEAD + 2 : _HEAD + 4]
    at_s = _HEAD + 4
    f_try = v[at_s + 4]
    c_norm, lam_max, c_try_norm = v[at_s + 7 : at_s + 10]
    # banded_step_kkt's tests of its first (unshifted) try, and newton_kkt's
    pos = _positive_count2(*v[at_s : at_s + 4])
    inertia = ca.logic_or(neg == 0, ca.logic_and(neg <= 2, neg + pos == 2))
    finite_kkt = all_of(_finite(f + g_sum + band_sum), _finite(y_sum))
    unshifted = all_of(finite_kkt, smallest > 1e-13 * scale, inertia)
    solved = all_of(det != 0, _finite(det), _finite(size))
    capped = size > radius
    dx = select(capped, dx * (radius / size), dx)
    slope_g = select(capped, slope_g * (radius / size), slope_g)
    converged = size <= opts[_STEP_TOL]
    whole = ca.logic_or(converged, size <= opts[_FULL_BELOW])
    nu_new = ca.fmax(nu, 1.2 * lam_max)
    phi = f + nu_new * c_norm
    slope = slope_g - nu_new * c_norm
    phi_try = f_try + nu_new * c_try_norm
    finite = all_of(_finite(phi), _finite(slope), _finite(phi_try))
    accepted = ca.logic_and(finite, phi_try <= phi + 1e-4 * ca.fmin(slope, 0.0))
    plain = all_of(unshifted, solved, ca.logic_or(whole, accepted))
    # the three ways an iteration ends: converged, a short step taken whole, a long step
    # accepted whole by the merit test (newton_kkt's order of operations in each)
    x_next = select(whole, x + dx, x_try)
    lam_next = select(whole, lam_new, lam + (lam_new - lam))
    nu_next = select(whole, nu, nu_new)
    widen = ca.logic_and(ca.logic_not(whole), capped)
    radius_next = select(widen, ca.fmin(4.0 * radius, 16.0), radius)
    status = ca.if_else(converged, float(Status.CONVERGED), float(Status.RUNNING))
    energy = select(converged, f_try, 0.0)
    taken = ca.vertcat(status, done + 1, nu_next, radius_next, energy, lam_next, x_next)
    back = ca.vertcat(float(Status.HANDED_BACK), state[DONE:])
    new = select(plain, taken, back)
    return ca.Function("planar_newton_iteration", [state, par, opts], [new])


def newton_graph(n_segments: int) -> ca.Function:
    """``(state, par, settings) -> state'``: up to :data:`ITERATIONS` plain iterations of the
    planar segment of ``n_segments`` from ``state`` (its status :attr:`Status.RUNNING`);
    ``par`` as :func:`geometry.planar_step.step_graph`'s."""
    body = _iteration(n_segments)
    state = ca.MX.sym("state", body.size1_in(0))
    par = ca.MX.sym("par", body.size1_in(1))
    opts = ca.MX.sym("settings", SETTINGS)
    branch = skippable("planar_newton_branch", body)
    cur = state
    for _ in range(ITERATIONS):
        running = ca.logic_and(cur[STATUS] == float(Status.RUNNING), cur[DONE] < opts[_LIMIT])
        cur = branch(running, cur, par, opts)
    return ca.Function("planar_newton", [state, par, opts], [cur])


@lru_cache(maxsize=16)
def newton_function(n_segments: int) -> CompiledFunction:
    """The compiled (when possible) fused iterations of the planar segment."""
    return CompiledFunction("planar_newton", (n_segments,), partial(newton_graph, n_segments))


def plain_iterations(n_segments: int, par: Array, options: NewtonOptions) -> PlainIterations:
    """The :data:`~geometry.newton.PlainIterations` of the planar segment of ``n_segments``
    with the step's parameters ``par``, for :func:`geometry.newton.newton_kkt`."""
    fused = newton_function(n_segments)
    conf = settings(options)
    head = np.zeros(X)

    def run(state: Iterate, done: int) -> tuple[Iterate, int, bool] | NewtonResult:
        head[STATUS:LAM] = Status.RUNNING, done, state.nu, state.radius, 0.0
        head[LAM:X] = state.lam
        (out,) = fused(np.concatenate((head, state.x)), par, conf)
        status, ran, nu, radius, energy = out[:LAM].tolist()
        if status == Status.CONVERGED:
            return NewtonResult(out[X:], out[LAM:X], True, int(ran), True, "converged", energy)
        after = Iterate(out[X:], out[LAM:X], nu, radius)
        return after, int(ran), status == Status.HANDED_BACK

    return run

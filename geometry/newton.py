"""Newton's method on the KKT system of an equality-constrained energy with a banded Hessian.

Solves ``min f(x)  s.t.  c(x) = 0`` with ``m`` (few) constraints: the Hessian of the
Lagrangian is banded (the discrete rod couples neighbouring nodes only) and the constraint
Jacobian ``J`` is a dense ``(m, n)`` block (end position of the rod). A step solves the KKT
system by the Schur complement ``S = J H⁻¹ Jᵀ`` with a banded factorisation of ``H``: the
solve is a :data:`SolveKKT` (LAPACK, :mod:`geometry.banded_lapack`, or one compiled call,
:mod:`geometry.banded_step`); this module is the iteration around it.

The inertia of the KKT matrix is controlled as in IPOPT: ``H`` is shifted by ``δI`` until
the reduced Hessian ``Zᵀ H Z`` on the null space of ``J`` is positive definite, so every step
is a descent step towards a *minimum*. The inertia identity used is

    neg(Zᵀ H Z) = neg(H) + pos(S) − m     (H non-singular, J full rank),

which costs a few banded eigenvalues and an ``m × m`` eigenproblem. The same identity at the
solution, with ``δ = 0``, is the stability test of an equilibrium.
Globalisation: backtracking on the ℓ1 merit ``f + ν‖c‖₁``.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from geometry.rotations import Array

log = logging.getLogger(__name__)

Evaluate = Callable[[Array, Array], tuple[float, Array, Array, Array, Array]]
"""``(x, λ) -> (f, g (n,), H lower-banded (bw+1, n), c (m,), J (m, n))``."""
Merit = Callable[[Array], tuple[float, Array]]
"""``x -> (f, c)``, the cheap evaluation used by the line search."""


class KKTStep(NamedTuple):
    """The Newton–KKT system at one iterate, solved with an inertia-correcting shift.

    ``f`` the energy, ``c`` ``(m,)`` the constraints, ``c_norm`` ``‖c‖₁``, ``dx`` ``(n,)``
    the full step, ``size`` its max-norm, ``slope`` ``g·dx``, ``lam_new`` ``(m,)`` the new
    multipliers and ``lam_max`` their max-norm,
    ``y_j`` ``(n, m)`` ``(H + δI)⁻¹Jᵀ`` and ``schur`` ``(m, m)`` ``J y_j`` (for the
    second-order correction; None when ``m = 0``), ``shift`` the ``δ >= 0`` used, ``stable``
    whether ``δ = 0`` gave a positive definite reduced Hessian (None: not known, then
    ``check_stable()`` tells at convergence). ``trial`` ``(x, f, c, ‖c‖₁)``
    at the full step capped at the radius, when the solver evaluated it.
    """

    f: float
    c: Array
    c_norm: float
    dx: Array
    size: float
    slope: float
    lam_new: Array
    lam_max: float
    y_j: Array | None
    schur: Array | None
    shift: float
    stable: bool | None
    check_stable: Callable[[], bool | None] | None = None
    trial: tuple[Array, float, Array, float] | None = None


SolveKKT = Callable[[Array, Array, float], KKTStep | str]
"""``(x, λ, radius) ->`` the solved :class:`KKTStep`, or why it cannot be solved (a
message). ``radius`` is the step cap in force: a solver may evaluate the merit at the
capped full step and return it as ``trial`` = ``(x_try, f, c, ‖c‖₁)``, saving the line search
its first evaluation."""


@dataclass(frozen=True, slots=True)
class NewtonOptions:
    """Knobs of :func:`newton_kkt` (non-dimensional units)."""

    max_iter: int = 60
    step_tol: float = 1e-4
    max_step: float = 0.6
    first_shift: float = 1e-4
    full_step_below: float = 1e-2
    inertia_control: bool = True


DEFAULT_NEWTON = NewtonOptions()


@dataclass(frozen=True, slots=True)
class NewtonResult:
    """Outcome of :func:`newton_kkt`.

    ``x`` (n,) and ``lam`` (m,) the last iterate and multipliers; ``converged``; ``iterations``
    (Hessian evaluations); ``stable``: reduced Hessian positive definite at the solution,
    ``None`` when not converged; ``message`` says why it stopped; ``energy`` ``f(x)`` when
    the solver evaluated it at the returned ``x`` (else None).
    """

    x: Array
    lam: Array
    converged: bool
    iterations: int
    stable: bool | None
    message: str
    energy: float | None = None


def small_solve(a: Array, b: Array) -> Array:
    """``a⁻¹ b`` for the small ``(m, m)`` Schur complement (closed form for ``m = 2``,
    where LAPACK's call overhead dominates). Raises ``LinAlgError`` when singular."""
    if a.shape[0] == 2:
        det = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
        if not det or not np.isfinite(det):
            raise np.linalg.LinAlgError("singular 2 x 2 system")
        inv = np.array([[a[1, 1], -a[0, 1]], [-a[1, 0], a[0, 0]]]) / det
        return inv @ b
    return np.asarray(np.linalg.solve(a, b), dtype=np.float64)


def l1_norm(a: Array) -> float:
    """``‖a‖₁`` (the array method: less call overhead than ``np.sum`` on tiny arrays)."""
    return float(np.abs(a).sum())


class Iterate(NamedTuple):
    """Newton's state between iterations: the iterate, the multipliers, the merit's penalty
    ``ν`` and the trust radius."""

    x: Array
    lam: Array
    nu: float
    radius: float


PlainIterations = Callable[[Iterate, int], "tuple[Iterate, int, bool] | NewtonResult"]
"""``(state, iterations done) ->`` the state and count after the *plain* iterations that
follow (:mod:`geometry.planar_newton`: no inertia shift, the step taken whole) and whether
it stopped before one that is not plain (else it ran out of iterations); or the result
when one of them converged. The same arithmetic as :func:`newton_kkt`'s loop, in one
call."""


def newton_kkt(
    solve_kkt: SolveKKT,
    merit: Merit,
    x0: Array,
    lam0: Array,
    options: NewtonOptions = DEFAULT_NEWTON,
    plain: PlainIterations | None = None,
) -> NewtonResult:
    """Minimise ``f`` subject to ``c = 0`` from ``(x0, lam0)``; ``solve_kkt`` gives the
    shifted Newton step at an iterate (:func:`geometry.banded_lapack.banded_kkt`, or one
    compiled call per shift for the planar and 3D segments, :mod:`geometry.banded_step`).
    ``plain``: runs the plain iterations in one call (the planar segment's); the
    iterations it hands back run here.

    Returns a :class:`NewtonResult`; non-convergence (iteration limit, failed line search,
    singular constraints, the messages of ``solve_kkt``) is reported in it, never raised.
    ``stable`` at convergence is the positive definiteness of the reduced Hessian (``None``
    when inertia control is off and ``H`` is indefinite).
    """
    state = Iterate(np.array(x0, dtype=float), np.array(lam0, dtype=float), 1.0, options.max_step)
    debug = log.isEnabledFor(logging.DEBUG)
    if debug:
        plain = None  # the log has a line per iteration
    done = 0
    fuse = plain is not None
    while done < options.max_iter:
        if fuse and plain is not None:
            fused = plain(state, done)
            if isinstance(fused, NewtonResult):
                return fused
            state, ran, handed_back = fused
            if not handed_back and ran > done:
                done = ran
                continue  # the call ran out of iterations: call again
            done = ran
        done += 1
        after = _iteration(solve_kkt, merit, state, done, options, debug)
        if isinstance(after, NewtonResult):
            return after
        # back to the one call once an iteration is plain again (while they are not,
        # calling it would only hand each one back)
        state, fuse = after
    return NewtonResult(state.x, state.lam, False, options.max_iter, None, "iteration limit")


def _iteration(
    solve_kkt: SolveKKT,
    merit: Merit,
    state: Iterate,
    it: int,
    options: NewtonOptions,
    debug: bool,
) -> tuple[Iterate, bool] | NewtonResult:
    """Iteration ``it`` of :func:`newton_kkt` from ``state``: the next state and whether
    the iteration was plain (unshifted, its step taken whole), or the result when it
    converged or failed."""
    x, lam, nu, radius = state
    m = lam.size
    kkt = solve_kkt(x, lam, radius)
    if isinstance(kkt, str):
        return NewtonResult(x, lam, False, it, None, kkt)
    f, c, c_norm, dx, step, slope_g, lam_new, lam_max, y_j, schur, shift, stable_here = kkt[:12]
    trial = kkt.trial
    if debug:
        log.debug(
            "newton it %d: step %.2e shift %.1e |c| %.1e",
            it,
            step,
            shift,
            np.max(np.abs(c), initial=0.0),
        )
    capped = step > radius
    if capped:
        dx = dx * (radius / step)
        slope_g *= radius / step
    if step <= options.step_tol:
        if stable_here is None and kkt.check_stable is not None:
            stable_here = kkt.check_stable()
        lam_out = np.asarray(lam_new, dtype=float)
        energy = None if trial is None else trial[1]
        return NewtonResult(x + dx, lam_out, True, it, stable_here, "converged", energy)
    if step <= options.full_step_below:
        return Iterate(x + dx, lam_new, nu, radius), shift == 0.0
    if m:
        nu = max(nu, 1.2 * lam_max)
    phi = f + nu * c_norm
    slope = slope_g - nu * c_norm
    alpha = 1.0
    while True:
        if alpha == 1.0 and trial is not None:
            x_try, f_try, c_try, c_try_norm = trial
        else:
            x_try = x + alpha * dx
            f_try, c_try = merit(x_try)
            c_try_norm = l1_norm(c_try)
        phi_try = f_try + nu * c_try_norm
        if math.isfinite(phi_try) and phi_try <= phi + 1e-4 * alpha * min(slope, 0.0):
            break
        if alpha == 1.0 and y_j is not None and schur is not None and math.isfinite(phi_try):
            # second-order correction against the Maratos effect: restore c = 0 to
            # second order along the range of Jᵀ with the same factorisation
            x_soc = x_try - y_j @ small_solve(schur, c_try)
            f_soc, c_soc = merit(x_soc)
            phi_soc = f_soc + nu * l1_norm(c_soc)
            if math.isfinite(phi_soc) and phi_soc <= phi + 1e-4 * min(slope, 0.0):
                x_try = x_soc
                break
        alpha *= 0.5
        if alpha < 1e-8:
            return NewtonResult(x, lam, False, it, None, "line search failed")
    if debug:
        log.debug("newton it %d: alpha %.3g", it, alpha)
    # the step cap is a trust radius: widen it while capped steps are accepted whole
    if alpha == 1.0 and capped:
        radius = min(4.0 * radius, 16.0)
    elif alpha < 1.0 and options.inertia_control:
        # shrink to the length accepted (not below step_tol): a long step the merit
        # rejects (a soft mode) is not retried at full length every iteration; the
        # steps of a descent direction (inertia control) only
        taken = alpha * min(step, radius)
        radius = max(options.step_tol, min(options.max_step, 0.5 * radius, 2.0 * taken))
    elif alpha < 1.0:
        radius = max(options.max_step, 0.5 * radius)
    return Iterate(x_try, lam + alpha * (lam_new - lam), nu, radius), shift == 0.0 and alpha == 1.0

"""Newton's method on the KKT system of an equality-constrained energy with a banded Hessian.

Solves ``min f(x)  s.t.  c(x) = 0`` with ``m`` (few) constraints: the Hessian of the
Lagrangian is banded (the discrete rod couples neighbouring nodes only) and the constraint
Jacobian ``J`` is a dense ``(m, n)`` block (end position of the rod). A step solves the KKT
system by the Schur complement ``S = J H⁻¹ Jᵀ`` with a banded factorisation of ``H``.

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
from functools import lru_cache, partial

import casadi as ca
import numpy as np
from scipy.linalg import lapack

from geometry.compiled import CompiledFunction
from geometry.rotations import Array
from geometry.tridiagonal import Solved, tridiagonal_with_inertia

log = logging.getLogger(__name__)

Evaluate = Callable[[Array, Array], tuple[float, Array, Array, Array, Array]]
"""``(x, λ) -> (f, g (n,), H lower-banded (bw+1, n), c (m,), J (m, n))``."""
Merit = Callable[[Array], tuple[float, Array]]
"""``x -> (f, c)``, the cheap evaluation used by the line search."""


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
    ``None`` when not converged; ``message`` says why it stopped.
    """

    x: Array
    lam: Array
    converged: bool
    iterations: int
    stable: bool | None
    message: str


class _Factor:
    """Banded factorisation of ``H`` (LAPACK Cholesky when positive definite, else LU).

    The LU of an indefinite ``H`` is computed on first need (:meth:`factor_lu`): when the
    inertia count alone rejects ``H``, the shift is raised without it.
    """

    def __init__(self, hband: Array) -> None:
        self.hband = hband
        self.bw = hband.shape[0] - 1
        self.chol: Array | None = None
        self.lu: tuple[Array, Array] | None = None
        chol, info = lapack.dpbtrf(hband, lower=1)
        if info == 0:
            self.chol = chol

    def factor_lu(self) -> None:
        """LU-factor an indefinite ``H``; raises ``LinAlgError`` when it is singular."""
        if self.chol is not None or self.lu is not None:
            return
        hband, bw, n = self.hband, self.bw, self.hband.shape[1]
        full = np.zeros((3 * bw + 1, n))
        full[2 * bw :] = hband
        for k in range(1, bw + 1):
            full[2 * bw - k, k:] = hband[k, : n - k]
        lu, piv, info = lapack.dgbtrf(full, bw, bw)
        if info != 0:
            raise np.linalg.LinAlgError("singular Hessian")
        self.lu = (lu, piv)

    @property
    def positive_definite(self) -> bool:
        return self.chol is not None

    def solve(self, rhs: Array) -> Array:
        if self.chol is not None:
            x, info = lapack.dpbtrs(self.chol, rhs, lower=1)
        else:
            self.factor_lu()
            assert self.lu is not None
            x, info = lapack.dgbtrs(self.lu[0], self.bw, self.bw, rhs, self.lu[1])
        if info != 0:
            raise np.linalg.LinAlgError("banded solve failed")
        return x

    def negative_count(self) -> int:
        """Number of negative eigenvalues of ``H`` (Sylvester: negative LDLᵀ pivots)."""
        if self.chol is not None:
            return 0
        (pivots,) = _pivot_function(*self.hband.shape)(self.hband)
        if not np.all(np.isfinite(pivots)) or np.any(pivots == 0.0):
            raise np.linalg.LinAlgError("zero pivot in the inertia count")
        return int(np.sum(pivots < 0))


@lru_cache(maxsize=32)
def _pivot_function(rows: int, n: int) -> CompiledFunction:
    """CasADi function: lower-banded ``(rows, n)`` symmetric matrix -> its LDLᵀ pivots
    (no pivoting), ``O(n·bw²)`` operations without Python overhead (compiled when a C
    compiler is available)."""
    return CompiledFunction("ldl_pivots", (rows, n), partial(_pivot_graph, rows, n))


def _pivot_graph(rows: int, n: int) -> ca.Function:
    band = ca.SX.sym("band", rows, n)
    bw = rows - 1
    low: dict[tuple[int, int], ca.SX] = {}
    piv: list[ca.SX] = []
    for j in range(n):
        dj = band[0, j]
        for k in range(max(0, j - bw), j):
            dj = dj - low[j, k] ** 2 * piv[k]
        piv.append(dj)
        for i in range(j + 1, min(n, j + bw + 1)):
            acc = band[i - j, j]
            for k in range(max(0, i - bw), j):
                acc = acc - low[i, k] * low[j, k] * piv[k]
            low[i, j] = acc / dj
    return ca.Function("ldl_pivots", [band], [ca.vertcat(*piv)])


def reduced_negative_count(hband: Array, jac: Array) -> int:
    """``neg(Zᵀ H Z)`` for lower-banded ``H`` ``(bw+1, n)`` and ``J`` ``(m, n)``.

    Raises ``numpy.linalg.LinAlgError`` when ``H`` is singular.
    """
    fac = _Factor(hband)
    if fac.positive_definite:
        return 0
    neg_h = fac.negative_count()
    if jac.shape[0] == 0:
        return neg_h
    return neg_h + _positive_count(jac @ fac.solve(jac.T)) - jac.shape[0]


def _reduced_negative_count(fac: _Factor, jac: Array) -> tuple[int, Array | None]:
    m = jac.shape[0]
    neg_h = fac.negative_count()
    if neg_h > m:
        return neg_h - m, None
    if m == 0:
        return neg_h, None
    y = fac.solve(jac.T)
    return neg_h + _positive_count(jac @ y) - m, y


def _small_solve(a: Array, b: Array) -> Array:
    """``a⁻¹ b`` for the small ``(m, m)`` Schur complement (closed form for ``m = 2``,
    where LAPACK's call overhead dominates). Raises ``LinAlgError`` when singular."""
    if a.shape[0] == 2:
        det = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
        if not det or not np.isfinite(det):
            raise np.linalg.LinAlgError("singular 2 x 2 system")
        inv = np.array([[a[1, 1], -a[0, 1]], [-a[1, 0], a[0, 0]]]) / det
        return inv @ b
    return np.asarray(np.linalg.solve(a, b), dtype=np.float64)


def _finite(*arrays: Array) -> bool:
    """All entries finite (a NaN or ±inf anywhere makes the sum non-finite)."""
    return all(math.isfinite(float(a.sum())) for a in arrays)


def _positive_count(s: Array) -> int:
    """Positive eigenvalues of a small symmetric matrix (closed form up to 2 × 2)."""
    if s.shape[0] == 1:
        return int(s[0, 0] > 0)
    if s.shape[0] == 2:
        det = s[0, 0] * s[1, 1] - s[0, 1] * s[1, 0]
        if det < 0:
            return 1
        return 2 if s[0, 0] + s[1, 1] > 0 else 0
    return int(np.sum(np.linalg.eigvalsh((s + s.T) / 2) > 0))


def _factor_with_inertia(
    hband: Array, jac: Array, options: NewtonOptions
) -> tuple[_Factor, Array | None, float] | None:
    """Factor ``H + δI`` with the smallest tried ``δ >= 0`` making the reduced Hessian
    positive definite; ``None`` if no shift works."""
    shift = 0.0
    scale = 0.0
    for _ in range(40):
        hs = hband
        if shift:
            hs = hband.copy()
            hs[0] += shift
        try:
            fac = _Factor(hs)
            if fac.positive_definite:
                return fac, None, shift
            if not options.inertia_control:
                fac.factor_lu()
                return fac, None, shift
            neg, y_j = _reduced_negative_count(fac, jac)
            if neg == 0:
                fac.factor_lu()
        except (np.linalg.LinAlgError, ValueError):
            neg, y_j = 1, None
        if neg == 0:
            return fac, y_j, shift
        if shift == 0.0:
            scale = max(1.0, float(np.max(np.abs(hband[0]))))
            shift = options.first_shift * scale
        else:
            shift *= 8.0
    return None


def newton_kkt(
    evaluate: Evaluate,
    merit: Merit,
    x0: Array,
    lam0: Array,
    options: NewtonOptions = DEFAULT_NEWTON,
    tridiagonal_kkt: bool = False,
) -> NewtonResult:
    """Minimise ``f`` subject to ``c = 0`` from ``(x0, lam0)``.

    ``tridiagonal_kkt``: a tridiagonal ``H`` with two constraints is factored and solved
    by one compiled call per shift (:func:`geometry.tridiagonal.tridiagonal_with_inertia`)
    instead of LAPACK.

    Returns a :class:`NewtonResult`; non-convergence (iteration limit, failed line search,
    singular constraints) is reported in it, never raised. ``stable`` at convergence is the
    positive definiteness of the reduced Hessian (``None`` when inertia control is off and
    ``H`` is indefinite).
    """
    x = np.array(x0, dtype=float)
    lam = np.array(lam0, dtype=float)
    m = lam.size
    nu = 1.0
    radius = options.max_step
    debug = log.isEnabledFor(logging.DEBUG)
    for it in range(1, options.max_iter + 1):
        f, g, hband, c, jac = evaluate(x, lam)
        if not (np.isfinite(f) and _finite(g, hband)):
            return NewtonResult(x, lam, False, it, None, "non-finite energy or derivatives")
        y_g: Array | None = None
        y_j: Array | None
        fac: _Factor | Solved
        if tridiagonal_kkt and hband.shape[0] == 2 and m == 2:
            solved = tridiagonal_with_inertia(
                hband, jac, g, options.first_shift, options.inertia_control
            )
            if solved is None:
                return NewtonResult(x, lam, False, it, None, "inertia correction failed")
            fac, y_j, shift, y_g = solved
        else:
            factored = _factor_with_inertia(hband, jac, options)
            if factored is None:
                return NewtonResult(x, lam, False, it, None, "inertia correction failed")
            fac, y_j, shift = factored
        stable_here: bool | None = shift == 0.0
        if not options.inertia_control and not fac.positive_definite:
            stable_here = None
        try:
            if y_g is not None:
                pass
            elif m and y_j is None:
                assert isinstance(fac, _Factor)
                both = fac.solve(np.column_stack([g, jac.T]))
                y_g, y_j = both[:, 0], both[:, 1:]
            else:
                assert isinstance(fac, _Factor)
                y_g = fac.solve(g)
            if m:
                assert y_j is not None
                lam_new = _small_solve(jac @ y_j, c - jac @ y_g)
                dx = -(y_g + y_j @ lam_new)
            else:
                lam_new = lam
                dx = -y_g
        except np.linalg.LinAlgError:
            return NewtonResult(x, lam, False, it, None, "singular constraint Jacobian")
        step = float(np.max(np.abs(dx))) if dx.size else 0.0
        if not np.isfinite(step):
            return NewtonResult(x, lam, False, it, None, "non-finite Newton step")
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
            dx *= radius / step
        if step <= options.step_tol:
            if stable_here is None:
                try:
                    stable_here = reduced_negative_count(hband, jac) == 0
                except np.linalg.LinAlgError:
                    stable_here = None
            lam_out = np.asarray(lam_new, dtype=float)
            return NewtonResult(x + dx, lam_out, True, it, stable_here, "converged")
        if step <= options.full_step_below:
            x = x + dx
            lam = lam_new
            continue
        c_norm = float(np.sum(np.abs(c)))
        if m:
            nu = max(nu, 1.2 * float(np.max(np.abs(lam_new))))
        phi = f + nu * c_norm
        slope = float(g @ dx) - nu * c_norm
        alpha = 1.0
        while True:
            x_try = x + alpha * dx
            f_try, c_try = merit(x_try)
            phi_try = f_try + nu * float(np.sum(np.abs(c_try)))
            if np.isfinite(phi_try) and phi_try <= phi + 1e-4 * alpha * min(slope, 0.0):
                break
            if alpha == 1.0 and m and y_j is not None and np.isfinite(phi_try):
                # second-order correction against the Maratos effect: restore c = 0 to
                # second order along the range of Jᵀ with the same factorisation
                x_soc = x_try - y_j @ _small_solve(jac @ y_j, c_try)
                f_soc, c_soc = merit(x_soc)
                phi_soc = f_soc + nu * float(np.sum(np.abs(c_soc)))
                if np.isfinite(phi_soc) and phi_soc <= phi + 1e-4 * min(slope, 0.0):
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
        elif alpha < 1.0:
            radius = max(options.max_step, 0.5 * radius)
        x = x_try
        lam = lam + alpha * (lam_new - lam)
    return NewtonResult(x, lam, False, options.max_iter, None, "iteration limit")

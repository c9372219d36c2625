"""The KKT solve of a banded Hessian by LAPACK: the generic :data:`~geometry.newton.SolveKKT`.

``H`` lower-banded ``(bw+1, n)`` is factored by Cholesky (``pbtrf``) when positive
definite, else by LU (``gbtrf``); its inertia comes from the LDLᵀ pivots of a generated
function (Sylvester), and the reduced Hessian's from

    neg(Zᵀ H Z) = neg(H) + pos(J H⁻¹ Jᵀ) − m     (H non-singular, J full rank).

Used without inertia control, for the hanging rod (no constraints) and to test a solution
of IPOPT; the segments' default is one compiled call per step (:mod:`geometry.banded_step`).
"""

from __future__ import annotations

import math
from functools import lru_cache, partial

import casadi as ca
import numpy as np
from scipy.linalg import lapack

from geometry.compiled import CompiledFunction
from geometry.newton import (
    DEFAULT_NEWTON,
    Evaluate,
    KKTStep,
    NewtonOptions,
    SolveKKT,
    l1_norm,
    small_solve,
)
from geometry.rotations import Array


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
    return neg_h + positive_count(jac @ fac.solve(jac.T)) - jac.shape[0]


def _reduced_negative_count(fac: _Factor, jac: Array) -> tuple[int, Array | None]:
    m = jac.shape[0]
    neg_h = fac.negative_count()
    if neg_h > m:
        return neg_h - m, None
    if m == 0:
        return neg_h, None
    y = fac.solve(jac.T)
    return neg_h + positive_count(jac @ y) - m, y


def _finite(*arrays: Array) -> bool:
    """All entries finite (a NaN or ±inf anywhere makes the sum non-finite)."""
    return all(math.isfinite(float(a.sum())) for a in arrays)


def positive_count(s: Array) -> int:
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


def banded_kkt(evaluate: Evaluate, options: NewtonOptions = DEFAULT_NEWTON) -> SolveKKT:
    """The KKT solve of a banded ``H`` by LAPACK (Cholesky, else LU with the inertia by
    LDLᵀ pivots) and the Schur complement; see :class:`KKTStep` (no ``trial``). The
    messages: non-finite energy or derivatives, inertia correction failed, singular
    constraint Jacobian, non-finite Newton step."""

    def solve(x: Array, lam: Array, radius: float) -> KKTStep | str:
        f, g, hband, c, jac = evaluate(x, lam)
        if not (np.isfinite(f) and _finite(g, hband)):
            return "non-finite energy or derivatives"
        factored = _factor_with_inertia(hband, jac, options)
        if factored is None:
            return "inertia correction failed"
        fac, y_j, shift = factored
        stable: bool | None = shift == 0.0
        if not options.inertia_control and not fac.positive_definite:
            stable = None
        m = c.size
        schur = None
        try:
            if m and y_j is None:
                both = fac.solve(np.column_stack([g, jac.T]))
                y_g, y_j = both[:, 0], both[:, 1:]
            else:
                y_g = fac.solve(g)
            if m:
                assert y_j is not None
                schur = jac @ y_j
                lam_new = small_solve(schur, c - jac @ y_g)
                dx = -(y_g + y_j @ lam_new)
            else:
                lam_new = lam
                dx = -y_g
        except np.linalg.LinAlgError:
            return "singular constraint Jacobian"
        size = float(np.max(np.abs(dx))) if dx.size else 0.0
        if not np.isfinite(size):
            return "non-finite Newton step"
        check = None
        if stable is None:

            def check() -> bool | None:
                try:
                    return reduced_negative_count(hband, jac) == 0
                except np.linalg.LinAlgError:
                    return None

        return KKTStep(
            float(f),
            c,
            l1_norm(c),
            dx,
            size,
            float(g @ dx),
            lam_new,
            float(np.abs(lam_new).max()) if m else 0.0,
            y_j,
            schur,
            shift,
            stable,
            check,
        )

    return solve

"""One compiled call per Newton step of a tridiagonal KKT system (the planar segment).

For the planar rod the Hessian is tridiagonal and there are two constraints: the LDLᵀ
factors of ``H + δI`` (no pivoting: their signs are the inertia, Sylvester) and the solves
``(H + δI)⁻¹ [g, Jᵀ]`` come from one generated function, compiled when a C compiler is
available (:mod:`geometry.compiled`), instead of a dozen LAPACK and numpy calls.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache, partial

import casadi as ca
import numpy as np

from geometry.compiled import CompiledFunction
from geometry.rotations import Array


def _positive_count2(s: Array) -> int:
    """Positive eigenvalues of a symmetric 2 × 2 matrix."""
    det = s[0, 0] * s[1, 1] - s[0, 1] * s[1, 0]
    if det < 0:
        return 1
    return 2 if s[0, 0] + s[1, 1] > 0 else 0


@lru_cache(maxsize=32)
def _tridiagonal_function(n: int) -> CompiledFunction:
    """``(band (2, n), J (2, n), g (n), δ) -> (y (n, 3), d (n))``: the LDLᵀ factors of the
    tridiagonal ``H + δI`` (no pivoting; ``d`` its pivots, whose signs are its inertia) and
    ``y = (H + δI)⁻¹ [g, Jᵀ]``, in one call (compiled when possible)."""
    return CompiledFunction("tridiagonal_kkt", (n,), partial(_tridiagonal_graph, n))


def _tridiagonal_graph(n: int) -> ca.Function:
    band, jac = ca.SX.sym("band", 2 * n), ca.SX.sym("jac", 2, n)
    g, shift = ca.SX.sym("g", n), ca.SX.sym("shift")
    diag = [band[j] + shift for j in range(n)]
    off = [band[n + j] for j in range(n - 1)]
    piv, low = [diag[0]], []
    for j in range(n - 1):
        low.append(off[j] / piv[j])
        piv.append(diag[j + 1] - low[j] * off[j])
    cols = []
    for rhs in ([g[j] for j in range(n)], [jac[0, j] for j in range(n)],
                [jac[1, j] for j in range(n)]):  # fmt: skip
        z = [rhs[0]]
        for j in range(1, n):
            z.append(rhs[j] - low[j - 1] * z[j - 1])
        y = [z[j] / piv[j] for j in range(n)]
        for j in range(n - 2, -1, -1):
            y[j] = y[j] - low[j] * y[j + 1]
        cols.append(ca.vertcat(*y))
    return ca.Function("tridiagonal_kkt", [band, jac, g, shift],
                       [ca.horzcat(*cols), ca.vertcat(*piv)])  # fmt: skip


@dataclass(frozen=True, slots=True)
class Solved:
    """Stands for a factorisation whose solves are already done (tridiagonal path)."""

    positive_definite: bool


def tridiagonal_with_inertia(
    hband: Array, jac: Array, g: Array, first_shift: float, inertia_control: bool = True
) -> tuple[Solved, Array, float, Array] | None:
    """The smallest tried shift ``δ >= 0`` making the reduced Hessian of a tridiagonal
    lower-banded ``H`` ``(2, n)`` with ``J`` ``(2, n)`` positive definite (first
    ``first_shift`` times the diagonal's scale, then ×8, at most 40 tries), as
    ``(factor, y_j = (H+δI)⁻¹Jᵀ (n, 2), δ, y_g = (H+δI)⁻¹g (n,))``, or None when no shift
    works. Inertia by ``neg(ZᵀHZ) = neg(H) + pos(JH⁻¹Jᵀ) − 2`` with ``neg(H)`` from the
    pivots; a pivot below 1e-13 of the scale counts as singular (the shift is raised).
    Without ``inertia_control`` the unshifted factor is taken as it is."""
    n = hband.shape[1]
    fun = _tridiagonal_function(n)
    flat = hband.reshape(-1)
    scale = max(1.0, float(np.max(np.abs(hband[0]))))
    shift = 0.0
    for _ in range(40):
        y, piv = fun(flat, jac, g, np.full(1, shift))
        neg_h = int(np.count_nonzero(piv < 0.0))
        if np.isfinite(y).all() and float(np.min(np.abs(piv))) > 1e-13 * scale:
            y_g, y_j = y[:, 0], y[:, 1:]
            if neg_h == 0 or not inertia_control:
                return Solved(neg_h == 0), y_j, shift, y_g
            if neg_h <= 2 and neg_h + _positive_count2(jac @ y_j) == 2:
                return Solved(False), y_j, shift, y_g
        shift = first_shift * scale if shift == 0.0 else 8.0 * shift
    return None

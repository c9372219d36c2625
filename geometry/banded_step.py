"""One compiled call per Newton step of a banded KKT system (the planar and 3D segments).

A generated function (compiled when a C compiler is available, :mod:`geometry.compiled`)
evaluates the energy and its derivatives at an iterate *and* solves the KKT system for a
given shift ``δ``: the banded LDLᵀ factors of ``H + δI`` without pivoting (the signs of
the pivots are its inertia, Sylvester), ``Y = (H + δI)⁻¹ [g, Jᵀ]``, the Schur complement
``S = J Y_J``, the multipliers ``λ = S⁻¹ (c − J y_g)`` and the step ``dx = −(y_g + Y_J λ)``
(``S⁻¹`` by its adjugate: ``m`` is 2 or 3), and the energy and constraints at the full step
capped at the trust radius. Python sees a few scalars and three arrays per step instead of
the dozen LAPACK and numpy calls of the generic path
(:func:`geometry.banded_lapack.banded_kkt`), whose arithmetic it repeats.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import casadi as ca

from geometry.banded_lapack import positive_count
from geometry.compiled import CompiledFunction
from geometry.newton import KKTStep, SolveKKT
from geometry.rotations import Array

Merit = Callable[[ca.SX], tuple[ca.SX, list[ca.SX]]]
"""Symbolic ``x (n) -> (f, [c_i])``: the energy and constraints at a point."""

_HEAD = 10
"""Leading scalars of the output: ``f``, ``Σg``, ``Σ band``, ``Σ Y``, number of negative
pivots, smallest ``|pivot|``, scale ``max(1, max|diag H|)``, ``det S``, ``max|dx|``,
``g·dx``; then ``c`` (m), ``λ`` (m), ``S`` (m², row-major), at the trial point ``f`` and
``c`` (m), and ``‖c‖₁``, ``max|λ|``, ``‖c_try‖₁``."""


def scalar_count(m: int) -> int:
    """Entries of the scalar output of :func:`kkt_outputs` for ``m`` constraints."""
    return _HEAD + 3 * m + m * m + 4


def _l1(v: list[ca.SX]) -> ca.SX:
    """``Σ|v_i|`` in the order of :func:`geometry.newton.l1_norm`."""
    acc = ca.fabs(v[0])
    for item in v[1:]:
        acc = acc + ca.fabs(item)
    return acc


def _ldl(band: list[list[ca.SX]], shift: ca.SX) -> tuple[list[ca.SX], dict[tuple[int, int], ca.SX]]:
    """Pivots ``d`` and unit lower factor ``l[i, j]`` of ``LDLᵀ = H + δI`` for the lower
    band ``band[r][j] = H[j + r, j]`` (no pivoting). With ``w[i, j] = (LD)[i, j]`` the
    pivots are ``d_j = H_jj + δ − Σ_k l_jk w_jk`` (for a tridiagonal ``H``:
    ``d_{j+1} = H + δ − l_j·H_{j+1,j}``)."""
    bw = len(band) - 1
    n = len(band[0])
    piv: list[ca.SX] = []
    low: dict[tuple[int, int], ca.SX] = {}
    wide: dict[tuple[int, int], ca.SX] = {}
    for j in range(n):
        dj = band[0][j] + shift
        for k in range(max(0, j - bw), j):
            dj = dj - low[j, k] * wide[j, k]
        piv.append(dj)
        for i in range(j + 1, min(n, j + bw + 1)):
            acc = band[i - j][j]
            for k in range(max(0, i - bw), j):
                acc = acc - low[i, k] * wide[j, k]
            wide[i, j] = acc
            low[i, j] = acc / dj
    return piv, low


def _solve(piv: list[ca.SX], low: dict[tuple[int, int], ca.SX], bw: int, rhs: list[ca.SX]) -> ca.SX:
    """``(LDLᵀ)⁻¹ rhs`` by forward and back substitution."""
    n = len(piv)
    z: list[ca.SX] = []
    for i in range(n):
        acc = rhs[i]
        for k in range(max(0, i - bw), i):
            acc = acc - low[i, k] * z[k]
        z.append(acc)
    y = [z[j] / piv[j] for j in range(n)]
    for j in range(n - 2, -1, -1):
        for i in range(j + 1, min(n, j + bw + 1)):
            y[j] = y[j] - low[i, j] * y[i]
    return ca.vertcat(*y)


def _adjugate(s: list[list[ca.SX]]) -> tuple[list[list[ca.SX]], ca.SX]:
    """The adjugate and determinant of a symbolic 2 × 2 or 3 × 3 matrix."""
    if len(s) == 2:
        return [[s[1][1], -s[0][1]], [-s[1][0], s[0][0]]], s[0][0] * s[1][1] - s[0][1] * s[1][0]
    cof = [
        [
            s[(i + 1) % 3][(j + 1) % 3] * s[(i + 2) % 3][(j + 2) % 3]
            - s[(i + 1) % 3][(j + 2) % 3] * s[(i + 2) % 3][(j + 1) % 3]
            for j in range(3)
        ]
        for i in range(3)
    ]
    det = s[0][0] * cof[0][0] + s[0][1] * cof[0][1] + s[0][2] * cof[0][2]
    return [[cof[j][i] for j in range(3)] for i in range(3)], det


def kkt_outputs(
    x: ca.SX,
    f: ca.SX,
    c: list[ca.SX],
    merit: Merit,
    g: list[ca.SX],
    band: list[list[ca.SX]],
    jac: list[list[ca.SX]],
    shift: ca.SX,
    radius: ca.SX,
) -> list[ca.SX]:
    """Symbolic outputs ``[scalars (scalar_count(m),), dx (n,), Y_J (n, m), x_try (n,)]`` of
    one shifted KKT solve at ``x`` (energy ``f``, constraints ``c`` (m)), for the lower band
    ``band[r][j] = H[j + r, j]`` of ``H``, the gradient ``g`` (n) and the rows of ``J``
    (m × n); ``x_try`` is the full step capped at ``radius`` (max-norm), where ``merit`` is
    evaluated. ``m`` is 2 or 3."""
    m = len(c)
    bw = len(band) - 1
    piv, low = _ldl(band, shift)
    y_g = _solve(piv, low, bw, g)
    y_j = [_solve(piv, low, bw, row) for row in jac]
    rows = [ca.vertcat(*row) for row in jac]
    schur = [[ca.dot(rows[a], y_j[b]) for b in range(m)] for a in range(m)]
    resid = [c[a] - ca.dot(rows[a], y_g) for a in range(m)]
    adj, det = _adjugate(schur)
    lam = []
    for a in range(m):
        acc = adj[a][0] / det * resid[0]
        for b in range(1, m):
            acc = acc + adj[a][b] / det * resid[b]
        lam.append(acc)
    combo = y_j[0] * lam[0]
    for b in range(1, m):
        combo = combo + y_j[b] * lam[b]
    dx = -(y_g + combo)
    gv = ca.vertcat(*g)
    diag = ca.vertcat(*band[0])
    size = ca.mmax(ca.fabs(dx))
    x_try = x + ca.if_else(size > radius, dx * (radius / size), dx)
    f_try, c_try = merit(x_try)
    y_sum = ca.sum1(y_g)
    for col in y_j:
        y_sum = y_sum + ca.sum1(col)
    scalars = [
        f,
        ca.sum1(gv),
        sum((ca.sum1(ca.vertcat(*r)) for r in band[1:]), ca.sum1(diag)),
        y_sum,
        sum(ca.if_else(p < 0, 1, 0) for p in piv),
        ca.mmin(ca.fabs(ca.vertcat(*piv))),
        ca.fmax(1, ca.mmax(ca.fabs(diag))),
        det,
        size,
        ca.dot(gv, dx),
    ]
    scalars += [*c, *lam, *(schur[a][b] for a in range(m) for b in range(m)), f_try, *c_try]
    scalars += [_l1(c), ca.mmax(ca.fabs(ca.vertcat(*lam))), _l1(c_try)]
    assert len(scalars) == scalar_count(m)
    return [ca.vertcat(*scalars), dx, ca.horzcat(*y_j), x_try]


def _positive_count2(s00: float, s01: float, s10: float, s11: float) -> int:
    """Positive eigenvalues of a symmetric 2 × 2 matrix."""
    if s00 * s11 - s01 * s10 < 0:
        return 1
    return 2 if s00 + s11 > 0 else 0


def banded_step_kkt(step: CompiledFunction, par: Array, m: int, first_shift: float) -> SolveKKT:
    """The KKT solve by ``step`` ``(x, λ, par, δ, radius) ->`` :func:`kkt_outputs` with
    ``m`` constraints, with the smallest tried shift ``δ >= 0`` making the reduced Hessian
    positive definite (first ``first_shift`` times the diagonal's scale, then ×8, at most
    40 tries). Inertia by ``neg(ZᵀHZ) = neg(H) + pos(S) − m`` with ``neg(H)`` from the
    pivots; a pivot below 1e-13 of the scale counts as singular (the shift is raised).
    Fails (a message) as :func:`geometry.banded_lapack.banded_kkt`."""
    at_c, at_lam, at_s = _HEAD, _HEAD + m, _HEAD + 2 * m
    at_trial = at_s + m * m
    at_norms = at_trial + 1 + m

    def solve(x: Array, lam: Array, radius: float) -> KKTStep | str:
        shift = 0.0
        for attempt in range(40):
            out, dx, y_j, x_try = step(x, lam, par, shift, radius)
            values = out.tolist()
            f, g_sum, band_sum, y_sum, neg, smallest, scale, det, size, slope = values[:_HEAD]
            if attempt == 0 and not math.isfinite(f + g_sum + band_sum):
                return "non-finite energy or derivatives"
            if math.isfinite(y_sum) and smallest > 1e-13 * scale:
                if neg == 0:
                    break
                if neg <= m:
                    if m == 2:
                        pos = _positive_count2(*values[at_s:at_trial])
                    else:
                        pos = positive_count(out[at_s:at_trial].reshape(m, m))
                    if neg + pos == m:
                        break
            shift = first_shift * scale if shift == 0.0 else 8.0 * shift
        else:
            return "inertia correction failed"
        if not det or not math.isfinite(det):
            return "singular constraint Jacobian"
        if not math.isfinite(size):
            return "non-finite Newton step"
        f_try = values[at_trial]
        c_norm, lam_max, c_try_norm = values[at_norms : at_norms + 3]
        return KKTStep(
            f,
            out[at_c:at_lam],
            c_norm,
            dx,
            size,
            slope,
            out[at_lam:at_s],
            lam_max,
            y_j,
            out[at_s:at_trial].reshape(m, m),
            shift,
            shift == 0.0,
            None,
            (x_try, f_try, out[at_trial + 1 : at_norms], c_try_norm),
        )

    return solve

"""Out-of-plane stability of a planar equilibrium (issue 21, item 2).

The planar path (:mod:`geometry.planar`) finds an equilibrium and its in-plane stability.
The 3D problem with planar boundary conditions is symmetric under the reflection
``y → −y`` of the canonical plane, so at a planar state the Hessian of the 3D Lagrangian is
block diagonal: in-plane (symmetric) perturbations, and out-of-plane (antisymmetric) ones,
which rotate the node frames about the two axes in the plane, the tangent ``t_i`` (twist,
``a_i``) and the in-plane normal ``b_i = ŷ × t_i`` (tilt out of the plane, ``c_i``). The
end-position constraint splits the same way (its y-row is the only one that sees ``c``;
its multiplier is 0 by symmetry). So the planar equilibrium is a strict minimum in 3D iff
it is one in-plane (the planar Newton's inertia) and the out-of-plane reduced Hessian

    Zᵀ H_⊥ Z,  H_⊥ = ∂²/∂(a, c)² [E₃ + λ_x c_x + λ_z c_z],  Z = null(∂c_y/∂(a, c))

is positive definite. ``E₃`` is the 3D discrete energy of :mod:`geometry.rod3d` (quaternion
bending and twist elements, trapezoidal gravity) on the planar mesh, with the perturbed
frames ``[1, ω_i/2] ⊗ q_i`` (``ω_i = a_i t_i + c_i b_i``); its element Hessians are generated
with CasADi (once), the band is assembled in numpy and its inertia computed by LAPACK
(:func:`geometry.banded_lapack.reduced_negative_count`): about as much work as one planar
Newton step. A hanging rod is the same without the constraint and with the free end node.
"""

from __future__ import annotations

import logging
import math
from functools import lru_cache, partial
from typing import Any

import casadi as ca
import numpy as np

from geometry.banded_lapack import reduced_negative_count
from geometry.compiled import CompiledFunction
from geometry.mesh import Mesh, make_mesh
from geometry.newton import NewtonOptions
from geometry.planar import solve_planar_segment
from geometry.rod3d import qmul
from geometry.rotations import Array

log = logging.getLogger(__name__)


def _perturbed(theta: Any, a: Any, c: Any) -> list[Any]:
    """``[1, ω/2] ⊗ q(θ)``: the planar frame of tangent angle θ (``R_y(π/2 − θ)``, tangent
    ``(cos θ, 0, sin θ)``) turned by ``ω = a t + c b``."""
    half = 0.5 * (0.5 * np.pi - theta)
    q = [ca.cos(half), 0, ca.sin(half), 0]
    cos, sin = ca.cos(theta), ca.sin(theta)
    w = [a * cos - c * sin, 0, a * sin + c * cos]  # a t + c b, b = (−sin θ, 0, cos θ)
    return qmul([1, 0.5 * w[0], 0.5 * w[1], 0.5 * w[2]], q)


@lru_cache(maxsize=1)
def _element() -> ca.Function:
    """``(θ_k, θ_{k+1}, 1/h, γ) ->`` Hessian ``(4, 4)`` at 0 of one bending element in
    ``(a_k, c_k, a_{k+1}, c_{k+1})``."""
    z = ca.SX.sym("z", 4)
    th0, th1, inv_h, gamma = ca.SX.sym("th0"), ca.SX.sym("th1"), ca.SX.sym("ih"), ca.SX.sym("g")
    p0, p1 = _perturbed(th0, z[0], z[1]), _perturbed(th1, z[2], z[3])
    r = qmul([p0[0], -p0[1], -p0[2], -p0[3]], p1)
    n0 = sum(v * v for v in p0)
    n1 = sum(v * v for v in p1)
    energy = 2.0 * inv_h * (r[1] * r[1] + r[2] * r[2] + gamma * r[3] * r[3]) / (n0 * n1)
    hess = ca.substitute(ca.hessian(energy, z)[0], z, ca.DM.zeros(4))
    return ca.Function("oop_element", [th0, th1, inv_h, gamma], [ca.cse(hess)])


@lru_cache(maxsize=8)
def _mapped_element(n_segments: int) -> CompiledFunction:
    """The element Hessians of all ``n_segments`` elements in one (compiled) call."""
    return CompiledFunction("oop_element", (n_segments,), partial(_map_element, n_segments))


def _map_element(n_segments: int) -> ca.Function:
    # named as the CompiledFunction: a cache entry is loaded by its function's name
    return _element().map("oop_element", "serial", n_segments, [], [])


_PAIRS = [(i, j) for i in range(4) for j in range(i + 1)]


def out_of_plane_band(
    theta: Array, lam: Array, pi_g: float, gamma: float, mesh: Mesh, free_end: bool = False
) -> tuple[Array, Array]:
    """The lower band ``(4, n)`` of ``H_⊥`` and the Jacobian ``(1, n)`` of ``c_y`` (``(0, n)``
    when ``free_end``) in the unknowns ``(a_1, c_1, a_2, c_2, …)`` of the free nodes."""
    n_seg = mesh.n_segments
    (hel,) = _mapped_element(n_seg)(theta[:-1], theta[1:], 1.0 / mesh.h, np.full(n_seg, gamma))
    hel = np.asarray(hel).reshape(4, n_seg, 4)  # (row, element, col)
    size = 2 * (n_seg + 1)
    band = np.zeros((4, size))  # band[r, j] = H[j + r, j] over all nodes
    for i, j in _PAIRS:
        band[i - j, j : j + 2 * n_seg : 2] += hel[i, :, j]
    # node terms u·t(ω): ∂²/∂a∂c = ½ u·b, ∂²/∂c² = −u·t, u = (λx b_j, 0, Π g_j + λz b_j)
    ux = lam[0] * mesh.b if lam.size else np.zeros(n_seg + 1)
    uz = pi_g * mesh.gravity + (lam[1] * mesh.b if lam.size else 0.0)
    cos, sin = np.cos(theta), np.sin(theta)
    band[1, 0::2] += 0.5 * (uz * cos - ux * sin)
    band[0, 1::2] -= ux * cos + uz * sin
    stop = size if free_end else size - 2
    n = stop - 2
    sub = band[:, 2:stop].copy()
    for r in range(1, 4):
        sub[r, n - r :] = 0.0
    if free_end:
        return sub, np.zeros((0, n))
    jac = np.zeros((1, n))
    jac[0, 1::2] = mesh.b[1:-1]  # δt_y = c (b × t = ŷ)
    return sub, jac


def out_of_plane_stable(
    theta: Array, lam: Array, pi_g: float, gamma: float, mesh: Mesh, free_end: bool = False
) -> bool | None:
    """Whether the planar equilibrium ``theta`` (with multipliers ``lam``) is a strict
    minimum against out-of-plane perturbations; None when ``H_⊥`` is singular. A segment's
    is one compiled call (:func:`_check_function`), a hanging rod's the numpy band and
    LAPACK."""
    if not free_end:
        (summary,) = _check_function(mesh.n_segments)(
            theta, lam, np.array((pi_g, gamma)), _inverse_h(mesh), mesh.b, mesh.gravity
        )
        return summary_verdict(*summary.tolist())
    band, jac = out_of_plane_band(theta, lam, pi_g, gamma, mesh, free_end)
    try:
        return reduced_negative_count(band, jac) == 0
    except np.linalg.LinAlgError:
        return None


def summary_verdict(negative: float, smallest: float, nans: float, schur: float) -> bool | None:
    """The verdict of :func:`_check_function`'s summary: stable, unstable, or None for a
    singular ``H_⊥``."""
    # a zero pivot (singular), an infinite or a NaN one
    if nans or not 0.0 < smallest < math.inf:
        return None
    # neg(Zᵀ H Z) = neg(H) + pos(J H⁻¹ Jᵀ) − 1 (Sylvester on the LDLᵀ pivots)
    return int(negative) + int(schur > 0) - 1 == 0


@lru_cache(maxsize=64)
def _inverse_h(mesh: Mesh) -> Array:
    """``1/h`` ``(N,)`` of a mesh (meshes are cached and read-only: computed once)."""
    out = 1.0 / mesh.h
    out.setflags(write=False)
    return out


@lru_cache(maxsize=8)
def _check_function(n_segments: int) -> CompiledFunction:
    """``(θ (N+1), λ (2), [Π, γ], 1/h (N), b (N+1), gravity (N+1)) -> summary (4)``: of the
    LDLᵀ pivots (no pivoting) of ``H_⊥`` of a segment the count of negative ones, the least
    absolute value and the count of NaN ones, and ``s = J H_⊥⁻¹ Jᵀ`` (the inertia of the
    reduced Hessian), in one call: the band of :func:`out_of_plane_band`, assembled in the
    loop (:func:`_check_graph`; with ``pivots`` the pivots themselves, for the tests)."""
    return CompiledFunction("oop_check", (n_segments,), partial(_check_graph, n_segments))


def _check_graph(n_seg: int, pivots: bool = False) -> ca.Function:
    """The check as a loop over the free nodes (``mapaccum``), so its generated code is a few
    kB whatever ``n_seg`` (unrolled, it was 250 kB at N = 80: a cold solve spent more time
    fetching it than running it). ``H_⊥`` is block tridiagonal in the nodes' ``(a_k, c_k)``:
    with ``A_k`` the diagonal blocks and ``C_k`` the coupling of node ``k`` to ``k − 1``,
    the Schur blocks ``S_k = A_k − C_k S_{k−1}⁻¹ C_kᵀ`` are what the scalar LDLᵀ without
    pivoting leaves of each node, so their own pivots (``S₀₀``, ``det S / S₀₀``) are its
    pivots, and ``s = Σ y_kᵀ S_k⁻¹ y_k`` with ``y_k = J_k − C_k S_{k−1}⁻¹ y_{k−1}``. Each
    step of the loop computes its element's Hessian (:func:`_node_step`): no array of all
    the elements' Hessians is formed (a cold solve fetches less memory)."""
    theta = ca.MX.sym("theta", n_seg + 1)
    lam, par = ca.MX.sym("lam", 2), ca.MX.sym("par", 2)
    inv_h, b, grav = ca.MX.sym("ih", n_seg), ca.MX.sym("b", n_seg + 1), ca.MX.sym("g", n_seg + 1)
    free = slice(1, n_seg)  # the free nodes 1 … N−1
    # node k's coupling to node k − 1 (element k − 1); none for node 1 (node 0 is clamped)
    first = ca.DM([[0.0] + [1.0] * (n_seg - 2)])
    rows = ca.vertcat(theta[free].T, theta[2:].T, inv_h[free].T, b[free].T, grav[free].T, first)
    # element 0 (nodes 0 and 1): its second node's entries start the loop
    hel0 = ca.reshape(_element()(theta[0], theta[1], inv_h[0], par[1]), 4, 4)
    carry0 = [hel0[i, j] for i, j in _CARRIED]
    state0 = ca.vertcat(1.0, 0.0, 1.0, 0.0, 0.0, 0.0, lam[0], lam[1], par[0], par[1], *carry0)
    inputs = [theta, lam, par, inv_h, b, grav]
    if pivots:
        states, piv_rows = _node_step(False).mapaccum("oop_fold", n_seg - 1)(state0, rows)
        piv = ca.reshape(piv_rows, 2 * (n_seg - 1), 1)
        return ca.Function("oop_pivots", inputs, [piv, states[5, n_seg - 2]])
    # the loop keeps what the verdict needs (numpy reductions of the pivots would cost
    # more calls than the arithmetic): negative pivots, min |pivot|, NaN pivots
    final = _node_step(True).fold(n_seg - 1)(ca.vertcat(state0, 0.0, ca.inf, 0.0), rows)
    summary = ca.vertcat(final[_SUMMARY], final[_SUMMARY + 1], final[_SUMMARY + 2], final[5])
    return ca.Function("oop_check", inputs, [summary])


_CARRIED = ((2, 2), (3, 2), (3, 3), (2, 0), (2, 1), (3, 0), (3, 1))
"""Entries ``H[i, j]`` of an element's Hessian its next node needs: its diagonal block's
share and its coupling ``C[r, c] = H[2 + r, c]``."""


_SUMMARY = 10 + len(_CARRIED)
"""Where the loop's state keeps the count of negative pivots, min |pivot| and the count of
NaN pivots (:func:`_node_step` with ``summary``)."""


@lru_cache(maxsize=2)
def _node_step(summary: bool) -> ca.Function:
    """One free node ``k`` of :func:`_check_graph`'s loop: ``(state, row) -> (state',
    pivots (2))``, ``state`` = (:func:`_schur_step`'s six, λ (2), Π, γ, the
    :data:`_CARRIED` entries of element ``k − 1``), ``row`` = (θ_k, θ_{k+1}, 1/h_k, b_k,
    gravity_k, 1 but 0 at node 1); element ``k``'s Hessian is computed here. With
    ``summary`` the state also keeps the pivots' reductions (at :data:`_SUMMARY`) and the
    function returns the state only (a ``fold``)."""
    size = _SUMMARY + (3 if summary else 0)
    state, row = ca.SX.sym("state", size), ca.SX.sym("row", 6)
    lam0, lam1, pi_g, gamma = (state[6 + i] for i in range(4))
    prev = {ij: state[10 + n] for n, ij in enumerate(_CARRIED)}
    theta, theta_next, inv_h, b, grav, first = (row[i] for i in range(6))
    hel = _element()(theta, theta_next, inv_h, gamma)
    # node k's block: the second node of element k − 1, the first of element k, and the
    # node terms u·t(ω) of out_of_plane_band
    ux = lam0 * b
    uz = pi_g * grav + lam1 * b
    cos, sin = ca.cos(theta), ca.sin(theta)
    a_aa = prev[2, 2] + hel[0, 0]
    a_ca = prev[3, 2] + hel[1, 0] + 0.5 * (uz * cos - ux * sin)
    a_cc = prev[3, 3] + hel[1, 1] - (ux * cos + uz * sin)
    coupling = [first * prev[2 + r, c] for r in range(2) for c in range(2)]
    schur, pivots = _schur_step()(state[:6], ca.vertcat(a_aa, a_ca, a_cc, *coupling, b))
    carried = [hel[i, j] for i, j in _CARRIED]
    out = ca.vertcat(schur, lam0, lam1, pi_g, gamma, *carried)
    if not summary:
        return ca.Function("oop_node", [state, row], [out, pivots])
    negative, smallest, nans = (state[_SUMMARY + i] for i in range(3))
    for d in (pivots[0], pivots[1]):
        negative = negative + ca.if_else(d < 0, 1, 0)
        smallest = ca.fmin(smallest, ca.fabs(d))
        nans = nans + ca.if_else(d <= ca.inf, 0, 1)  # NaN (d == d would simplify to 1)
    return ca.Function(
        "oop_node_summary", [state, row], [ca.vertcat(out, negative, smallest, nans)]
    )


@lru_cache(maxsize=1)
def _schur_step() -> ca.Function:
    """One node of :func:`_check_graph`'s loop: ``(state, row) -> (state', pivots (2))``,
    ``state`` = (S₀₀, S₁₀, S₁₁, y_a, y_c, s) of the previous node, ``row`` = (A₀₀, A₁₀, A₁₁,
    C₀₀, C₀₁, C₁₀, C₁₁, b_k) of this one (``J_k`` = (0, b_k): ``δt_y = c``)."""
    state, row = ca.SX.sym("state", 6), ca.SX.sym("row", 8)
    p00, p10, p11, ya, yc, acc = (state[i] for i in range(6))
    c00, c01, c10, c11 = (row[3 + i] for i in range(4))
    det = p00 * p11 - p10 * p10
    # W = C S⁻¹ (S symmetric): S⁻¹ = [[p11, −p10], [−p10, p00]] / det
    w00, w01 = (c00 * p11 - c01 * p10) / det, (c01 * p00 - c00 * p10) / det
    w10, w11 = (c10 * p11 - c11 * p10) / det, (c11 * p00 - c10 * p10) / det
    s00 = row[0] - (w00 * c00 + w01 * c01)
    s10 = row[1] - (w10 * c00 + w11 * c01)
    s11 = row[2] - (w10 * c10 + w11 * c11)
    y0 = -(w00 * ya + w01 * yc)
    y1 = row[7] - (w10 * ya + w11 * yc)
    d0 = s00
    l10 = s10 / d0
    d1 = s11 - l10 * s10
    # yᵀ S⁻¹ y by the node's own LDLᵀ: z = L⁻¹ y, Σ z²/d
    z1 = y1 - l10 * y0
    acc_next = acc + y0 * y0 / d0 + z1 * z1 / d1
    return ca.Function(
        "oop_step", [state, row], [ca.vertcat(s00, s10, s11, y0, y1, acc_next), ca.vertcat(d0, d1)]
    )


def _mass_scaled(
    theta: Array, lam: Array, pi_g: float, gamma: float, mesh: Mesh, free_end: bool
) -> tuple[Array, Array]:
    """``D^-½ H_⊥ D^-½`` (lower band) and ``J D^-½``, ``D`` the lumped mass of the unknowns
    (node weights ``b_i``): eigenvalues of the reduced matrix are curvatures per unit
    ``∫ (a² + c²) ds``, which converge with the mesh (the plain ones scale with ``h``)."""
    band, jac = out_of_plane_band(theta, lam, pi_g, gamma, mesh, free_end)
    n = band.shape[1]
    weight = 1.0 / np.sqrt(np.repeat(mesh.b[1 : 1 + (n + 1) // 2], 2)[:n])
    scaled = band.copy()
    for r in range(band.shape[0]):
        scaled[r, : n - r] *= weight[r:] * weight[: n - r]
    return scaled, jac * weight[None, :]


def least_out_of_plane_curvature(
    theta: Array,
    lam: Array,
    pi_g: float,
    gamma: float,
    mesh: Mesh,
    free_end: bool = False,
    tol: float = 1e-6,
) -> float:
    """The least curvature of the energy along out-of-plane modes (per unit mass, see
    :func:`_mass_scaled`; units EI/L³), to ``tol``: bisection on the shift ``σ`` from the
    Gershgorin bounds with the inertia of the reduced ``H̃ − σI`` (banded, ~0.1 ms a
    count; ~35 counts)."""
    band, jac = _mass_scaled(theta, lam, pi_g, gamma, mesh, free_end)
    radius = np.abs(band[1:]).sum(axis=0)
    radius[1:] += np.abs(band[1, :-1])
    radius[2:] += np.abs(band[2, :-2])
    radius[3:] += np.abs(band[3, :-3])
    lo, hi = float(np.min(band[0] - radius)), float(np.max(band[0] + radius))
    scale = max(abs(lo), abs(hi))
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        shifted = band.copy()
        shifted[0] -= mid
        try:
            below = reduced_negative_count(shifted, jac) > 0
        except np.linalg.LinAlgError:  # mid is an eigenvalue of H̃: nudge it
            shifted[0] -= 1e-9 * scale
            below = reduced_negative_count(shifted, jac) > 0
        lo, hi = (lo, mid) if below else (mid, hi)
    return 0.5 * (lo + hi)


def stable_out_of_plane(
    theta: Array,
    lam: Array,
    chord: Array,
    pi_g: float,
    gamma: float,
    mesh: Mesh,
    grading: float,
    newton: NewtonOptions,
) -> bool | None:
    """Whether the planar segment equilibrium ``theta`` (multipliers ``lam``, in-plane
    ``chord`` ``(2,)``) is stable out of its plane: the inertia of
    :func:`out_of_plane_stable`, and where it finds a negative curvature, the least
    curvature (:func:`least_out_of_plane_curvature`) extrapolated from ``mesh`` and the mesh
    of half its segments (Richardson, error ``O(h²)``) must be negative too. A soft mode (a
    bulge turning about its chord, whose curvature is ±Π·height) can have a discrete
    curvature below 0 by the discretisation error where the rod's is above."""
    stable = out_of_plane_stable(theta, lam, pi_g, gamma, mesh)
    n = mesh.n_segments
    if stable is not False or n % 2 or n < 16:
        return stable
    coarse = make_mesh(n // 2, grading)  # the same grading: its nodes are every other one
    half = solve_planar_segment(theta[::2].copy(), chord, pi_g, coarse, lam, newton)
    if not half.result.converged or np.max(np.abs(half.theta - theta[::2])) > 0.1:
        return False  # not the same equilibrium on the coarse mesh: keep the verdict
    fine = least_out_of_plane_curvature(theta, lam, pi_g, gamma, mesh)
    crude = least_out_of_plane_curvature(half.theta, half.lam, pi_g, gamma, coarse)
    extrapolated = fine + (fine - crude) / 3.0
    log.debug("out-of-plane curvature %.3g (N=%d), %.3g (N=%d): %.3g", fine, n, crude, n // 2,
              extrapolated)  # fmt: skip
    return extrapolated > 0.0

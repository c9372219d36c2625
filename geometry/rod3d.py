"""The 3D discrete Kirchhoff rod: quaternion frames at nodes, energy NLP, Newton and IPOPT.

Non-dimensional (L = 1, EI = 1; Π = wL³/EI, γ = GJ/EI). The unknowns are unnormalised
quaternions ``p_i`` (4 each) of the material frames at the interior nodes; the clamped
frames at ``s = 0`` and ``s = 1`` are parameters, so the boundary conditions hold exactly at
nodes. With ``r_k = conj(p_k) ⊗ p_{k+1} / (|p_k| |p_{k+1}|)`` and ``v_k`` its vector part,
``2 v_k / h_k`` is the Darboux vector at the midpoint (curvature components 1, 2 and twist
component 3 in the material frame), and the energy of docs/format.md is

    E = Σ_k (2/h_k) (v₁² + v₂² + γ v₃²) + Π Σ_j γ_j t_z,j + (μ/2) Σ_i (|p_i|² − 1)²,

``t = R(p) e₃ / |p|²`` the tangent. The positions follow by the trapezoidal rule, so the end
position is the constraint ``Σ_j b_j t_j = Δ`` (3 equations) and the height is linear in the
tangents: positions never appear as unknowns. The penalty fixes the (otherwise free) norm of
each ``p_i`` without touching the physics. Quaternions avoid the Euler-angle singularity of
the paper's eq. (11) at vertical tangents.

The NLP's functions are generated with CasADi once per number of segments (lazily, the
mesh weights are parameters), compiled to native code and cached per machine
(:mod:`geometry.compiled`).
"""

from __future__ import annotations

import logging
import threading
from dataclasses import dataclass
from functools import lru_cache, partial
from typing import Any

import casadi as ca
import numpy as np

from geometry.banded_lapack import banded_kkt, reduced_negative_count
from geometry.banded_step import banded_step_kkt, kkt_outputs
from geometry.compiled import CompiledFunction
from geometry.mesh import Mesh, make_mesh
from geometry.newton import DEFAULT_NEWTON, NewtonOptions, NewtonResult, newton_kkt
from geometry.rotations import Array

log = logging.getLogger(__name__)

_N_PAR = 14
"""Scalar parameters: q0 (4), q1 (4), chord (3), Π, γ, μ; then the mesh: 1/h (N), b (N+1),
gravity weights (N+1)."""


@lru_cache(maxsize=64)
def mesh_parameters(mesh: Mesh) -> Array:
    """The mesh part ``(3N+2,)`` of the NLP parameter vector (cached per mesh, read-only)."""
    out = np.concatenate([1.0 / mesh.h, mesh.b, mesh.gravity])
    out.setflags(write=False)
    return out


def qmul(p: Any, q: Any) -> list[Any]:
    """The Hamilton product ``p ⊗ q`` of two quaternions ``[w, x, y, z]`` of symbols or numbers."""
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return [
        pw * qw - px * qx - py * qy - pz * qz,
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
    ]


def _tangent(p: Any) -> list[Any]:
    w, x, y, z = p
    n2 = w * w + x * x + y * y + z * z
    return [
        2 * (x * z + w * y) / n2,
        2 * (y * z - w * x) / n2,
        (w * w - x * x - y * y + z * z) / n2,
    ]


def _element_derivatives() -> ca.Function:
    """Gradient (8) and lower-triangular Hessian (8 × 8) of one bending element.

    Uses ``r₁² + r₂² = |p_a|²|p_b|² − r₀² − r₃²`` (the norm of a quaternion product), so the
    element is a function of four quadratic forms instead of three squared vector parts:
    about two thirds of the operations of differentiating the plain form, same values.
    """
    pa, pb = ca.SX.sym("pa", 4), ca.SX.sym("pb", 4)
    inv_h, gamma = ca.SX.sym("inv_h"), ca.SX.sym("gamma")
    w0, x0, y0, z0 = (pa[i] for i in range(4))
    w1, x1, y1, z1 = (pb[i] for i in range(4))
    r0 = w0 * w1 + x0 * x1 + y0 * y1 + z0 * z1
    r3 = w0 * z1 - z0 * w1 - x0 * y1 + y0 * x1
    energy = -2.0 * inv_h * (r0 * r0 - (gamma - 1.0) * r3 * r3) / (ca.dot(pa, pa) * ca.dot(pb, pb))
    hess, grad = ca.hessian(energy, ca.vertcat(pa, pb))
    return ca.Function("rod_element", [pa, pb, inv_h, gamma], ca.cse([grad, hess]))


def _tangent_form(u: Any) -> Any:
    """Symmetric ``A(u)`` ``(4, 4)`` with ``u · R(p) e₃ = pᵀ A(u) p`` for quaternions ``p``."""
    ux, uy, uz = u[0], u[1], u[2]
    return ca.blockcat([[uz, -uy, ux, 0], [-uy, -uz, 0, ux], [ux, 0, -uz, uy], [0, ux, uy, uz]])


def _node_derivatives() -> ca.Function:
    """Energy gradient (4) and Lagrangian Hessian (4 × 4) of the node terms: gravity
    ``cg t_z``, end-position constraint ``force · t`` and the norm penalty.

    In closed form: with ``t·u = a/s``, ``a = pᵀA(u)p``, ``s = |p|²``,
    ``∇²(a/s) = 2A/s − 4(Ap pᵀ + p pᵀA)/s² − 2aI/s² + 8a ppᵀ/s³`` (fewer operations than
    differentiating the tangent formula).
    """
    p, force = ca.SX.sym("p", 4), ca.SX.sym("force", 3)
    cg, mu = ca.SX.sym("cg"), ca.SX.sym("mu")
    s = ca.dot(p, p)
    ez = ca.vertcat(p[0], -p[1], -p[2], p[3])
    a_z = ca.dot(p, ez)
    pen = mu * (s - 1.0)
    grad = cg * (2.0 * ez / s - 2.0 * a_z * p / s**2) + 2.0 * pen * p
    u = ca.vertcat(force[0], force[1], force[2] + cg)
    amat = _tangent_form(u)
    ap = amat @ p
    a = ca.dot(p, ap)
    ppt = p @ p.T
    hess = (
        2.0 * amat / s
        - 4.0 * (ap @ p.T + p @ ap.T) / s**2
        + (8.0 * a / s**3 + 4.0 * mu) * ppt
        + (2.0 * pen - 2.0 * a / s**2) * ca.SX.eye(4)
    )
    return ca.Function("rod_node", [p, force, cg, mu], ca.cse([grad, hess]))


def _assembled_derivatives(
    quats: list[list[Any]], lam: Any, inv_h: list[Any], g_w: list[Any], b_w: list[Any], par: Any
) -> tuple[Any, Any]:
    """Energy gradient ``(n,)`` and the lower band ``(8, n)`` of the Lagrangian Hessian
    (row-major, ``band[r, j] = H[j + r, j]``), assembled from element and node terms."""
    n_seg = len(quats) - 1
    n = 4 * (n_seg - 1)
    element, node = _element_derivatives(), _node_derivatives()
    grad: list[Any] = [0] * n
    band: dict[tuple[int, int], Any] = {}

    def add(idx: list[int | None], g: Any, h: Any) -> None:
        for a, ia in enumerate(idx):
            if ia is None:
                continue
            grad[ia] += g[a]
            for b, ib in enumerate(idx):
                if ib is not None and ib <= ia:
                    band[ia - ib, ib] = band.get((ia - ib, ib), 0) + h[a, b]

    def unknowns(i: int) -> list[int | None]:
        return [4 * (i - 1) + k if 1 <= i <= n_seg - 1 else None for k in range(4)]

    gamma, pi_g, mu = par[12], par[11], par[13]
    for k in range(n_seg):
        g, h = element(ca.vertcat(*quats[k]), ca.vertcat(*quats[k + 1]), inv_h[k], gamma)
        add(unknowns(k) + unknowns(k + 1), g, h)
    for i in range(1, n_seg):
        g, h = node(ca.vertcat(*quats[i]), b_w[i] * lam, pi_g * g_w[i], mu)
        add(unknowns(i), g, h)
    flat = [band.get((r, j), 0) if j + r < n else 0 for r in range(8) for j in range(n)]
    return ca.vertcat(*grad), ca.densify(ca.vertcat(*flat))


@lru_cache(maxsize=16)
def rod_graph(n_segments: int) -> dict[str, Any]:
    """The symbolic NLP of the 3D segment on ``n_segments`` elements (built once per N):
    ``x``, ``lam``, ``par`` and the outputs ``f`` (energy), ``grad``, ``band`` (lower band
    of the Lagrangian Hessian, ``(8n,)`` row-major), ``c`` (end constraint), ``jac``."""
    n = 4 * (n_segments - 1)
    x = ca.SX.sym("x", n)
    lam = ca.SX.sym("lam", 3)
    par = ca.SX.sym("par", _N_PAR + 3 * n_segments + 2)
    gamma, pi_g, mu = par[12], par[11], par[13]
    inv_h = [par[_N_PAR + k] for k in range(n_segments)]
    b_w = [par[_N_PAR + n_segments + j] for j in range(n_segments + 1)]
    g_w = [par[_N_PAR + 2 * n_segments + 1 + j] for j in range(n_segments + 1)]
    quats = [[par[k] for k in range(4)]]
    quats += [[x[4 * i + k] for k in range(4)] for i in range(n_segments - 1)]
    quats.append([par[4 + k] for k in range(4)])
    norms2 = [sum(c * c for c in q) for q in quats]
    tangents = [_tangent(q) for q in quats]
    energy: Any = 0
    for k in range(n_segments):
        conj = [quats[k][0], -quats[k][1], -quats[k][2], -quats[k][3]]
        r = qmul(conj, quats[k + 1])
        scale = 2.0 * inv_h[k] / (norms2[k] * norms2[k + 1])
        energy += scale * (r[1] * r[1] + r[2] * r[2] + gamma * r[3] * r[3])
    energy += pi_g * sum(g_w[j] * tangents[j][2] for j in range(n_segments + 1))
    energy += 0.5 * mu * sum((norms2[i] - 1) ** 2 for i in range(1, n_segments))
    chord = [
        sum(b_w[j] * tangents[j][d] for j in range(n_segments + 1)) - par[8 + d] for d in range(3)
    ]
    c = ca.vertcat(*chord)
    grad, band = _assembled_derivatives(quats, lam, inv_h, g_w, b_w, par)
    jac = ca.densify(ca.jacobian(c, x))
    f, grad, band, c, jac = ca.cse([energy, grad, band, c, jac])
    return {"x": x, "lam": lam, "par": par, "f": f, "grad": grad, "band": band, "c": c,
            "jac": jac}  # fmt: skip


def _full_function(n_segments: int) -> ca.Function:
    g = rod_graph(n_segments)
    outs = [g["f"], g["grad"], g["band"], g["c"], g["jac"]]
    return ca.Function("rod_full", [g["x"], g["lam"], g["par"]], outs)


def _merit_function(n_segments: int) -> ca.Function:
    g = rod_graph(n_segments)
    return ca.Function("rod_merit", [g["x"], g["par"]], [g["f"], g["c"]])


def _step_function(n_segments: int) -> ca.Function:
    """The fused Newton step ``(x, λ, par, δ, radius) ->``
    :func:`geometry.banded_step.kkt_outputs` of the segment NLP."""
    g = rod_graph(n_segments)
    x, par, band, jac, grad, c = g["x"], g["par"], g["band"], g["jac"], g["grad"], g["c"]
    n = x.numel()
    merit_fn = _merit_function(n_segments)

    def merit(y: ca.SX) -> tuple[ca.SX, list[ca.SX]]:
        f_y, c_y = merit_fn(y, par)
        return f_y, [c_y[i] for i in range(3)]

    shift, radius = ca.SX.sym("shift"), ca.SX.sym("radius")
    outs = kkt_outputs(
        x,
        g["f"],
        [c[i] for i in range(3)],
        merit,
        [grad[i] for i in range(n)],
        [[band[r * n + j] for j in range(n - r)] for r in range(8)],
        [[jac[a, j] for j in range(n)] for a in range(3)],
        shift,
        radius,
    )
    return ca.Function("rod_step", [x, g["lam"], par, shift, radius], outs)


@dataclass(frozen=True, slots=True, eq=False)
class RodFunctions:
    """Numeric functions of the segment NLP on one mesh (see module docstring), compiled
    when a C compiler is available (:mod:`geometry.compiled`)."""

    n_segments: int
    n: int
    full: CompiledFunction
    merit: CompiledFunction
    step: CompiledFunction
    _ipopt: list[Any]
    _lock: threading.Lock

    @property
    def nlp(self) -> dict[str, Any]:
        """The symbolic NLP ``{x, p, f, g}`` (built on first use, once per mesh)."""
        g = rod_graph(self.n_segments)
        return {"x": g["x"], "p": g["par"], "f": g["f"], "g": g["c"]}

    def ipopt(self) -> Any:
        """The IPOPT solver of the same NLP, built on first use."""
        with self._lock:
            if not self._ipopt:
                opts: dict[str, Any] = {
                    "ipopt.print_level": 0,
                    "print_time": False,
                    "ipopt.sb": "yes",
                    # a failure is reported in the result: no CasADi warnings on stderr
                    "show_eval_warnings": False,
                    "calc_lam_p": False,
                    "ipopt.tol": 1e-10,
                    "ipopt.max_iter": 300,
                }
                self._ipopt.append(ca.nlpsol("rod_ipopt", "ipopt", self.nlp, opts))
            return self._ipopt[0]


@lru_cache(maxsize=16)
def rod_functions(n_segments: int) -> RodFunctions:
    """The numeric functions of the 3D segment (once per ``n_segments``; nothing is built
    until first called, and nothing symbolic when the compiled ones are cached)."""
    n = 4 * (n_segments - 1)
    full = CompiledFunction("rod_full", (n_segments,), partial(_full_function, n_segments))
    merit = CompiledFunction("rod_merit", (n_segments,), partial(_merit_function, n_segments))
    step = CompiledFunction("rod_step", (n_segments,), partial(_step_function, n_segments))
    return RodFunctions(n_segments, n, full, merit, step, [], threading.Lock())


@dataclass(frozen=True, slots=True)
class RodSolution:
    """Node quaternions ``quats`` ``(N+1, 4)`` (unit), end force ``lam`` ``(3,)``,
    non-dimensional ``energy`` and the Newton (or IPOPT) record."""

    quats: Array
    lam: Array
    energy: float
    result: NewtonResult


def _unit_chain(quats: Array) -> Array:
    """Unit quaternions ``(N+1, 4)`` with the signs chosen so neighbours have dot >= 0."""
    out = quats / np.sqrt(np.einsum("ij,ij->i", quats, quats))[:, None]
    flips = np.einsum("ij,ij->i", out[1:], out[:-1]) < 0
    if np.any(flips):
        sign = np.where(np.cumsum(flips) % 2 == 1, -1.0, 1.0)
        out[1:] *= sign[:, None]
    return out


def solve_rod_segment(
    quats: Array,
    chord: Array,
    pi_g: float,
    gamma: float,
    grading: float,
    lam: Array | None = None,
    options: NewtonOptions = DEFAULT_NEWTON,
    ipopt_fallback: bool = True,
) -> RodSolution:
    """Clamped–clamped 3D segment from initial node quaternions ``quats`` ``(N+1, 4)``.

    The first and last rows are the clamped frames; ``chord`` ``(3,)`` is the end position
    relative to the start in units of L. Newton's method first; if it fails, IPOPT on the
    same NLP from the same start. Failure is reported in ``result``.
    """
    n_seg = quats.shape[0] - 1
    fns = rod_functions(n_seg)
    mesh = make_mesh(n_seg, grading)
    quats = _unit_chain(np.asarray(quats, dtype=float))
    mu = 1.0 / float(np.min(mesh.h))
    par = np.concatenate([quats[0], quats[-1], chord, [pi_g, gamma, mu], mesh_parameters(mesh)])
    n = fns.n

    def evaluate(x: Array, lm: Array) -> tuple[float, Array, Array, Array, Array]:
        f, g, band, c, jac = fns.full(x, lm, par)
        return float(f[0]), g, band.reshape(8, n), c, jac

    def merit(x: Array) -> tuple[float, Array]:
        f, c = fns.merit(x, par)
        return float(f[0]), c

    x0 = quats[1:-1].ravel()
    lam0 = np.zeros(3) if lam is None else np.asarray(lam, dtype=float)
    if options.inertia_control:
        solve_kkt = banded_step_kkt(fns.step, par, 3, options.first_shift)
    else:
        solve_kkt = banded_kkt(evaluate, options)
    res = newton_kkt(solve_kkt, merit, x0, lam0, options)
    if not res.converged and ipopt_fallback:
        log.debug("rod Newton failed (%s); trying IPOPT", res.message)
        res = _ipopt(fns, evaluate, x0, lam0, par, res.iterations)
    out = quats.copy()
    out[1:-1] = res.x.reshape(-1, 4)
    out = _unit_chain(out)
    f, _ = merit(out[1:-1].ravel())
    return RodSolution(out, res.lam, f, res)


def _ipopt(
    fns: RodFunctions, evaluate: Any, x0: Array, lam0: Array, par: Array, newton_iter: int
) -> NewtonResult:
    solver = fns.ipopt()
    # the end position is three equality constraints c(x) = 0: without lbg/ubg CasADi
    # takes them as unbounded (−∞ ≤ c ≤ ∞) and IPOPT minimises without them (issue 21)
    sol = solver(x0=x0, p=par, lam_g0=lam0, lbg=0.0, ubg=0.0)
    stats = solver.stats()
    x = np.asarray(sol["x"]).ravel()
    lam = np.asarray(sol["lam_g"]).ravel()
    iters = newton_iter + int(stats.get("iter_count", 0))
    if not stats.get("success", False):
        return NewtonResult(x, lam, False, iters, None, f"IPOPT: {stats.get('return_status')}")
    _, _, band, _, jac = evaluate(x, lam)
    try:
        stable = reduced_negative_count(band, jac) == 0
    except np.linalg.LinAlgError:
        stable = None
    return NewtonResult(x, lam, True, iters, stable, "converged (IPOPT)")

"""The planar discrete heavy elastica: exact fast path for BCs in one vertical plane.

Non-dimensional (L = 1, EI = 1, gravity number Π = wL³/EI). The unknowns are the tangent
angles ``θ_i`` at the mesh nodes (from the in-plane horizontal towards +z). The energy of
docs/format.md restricted to a plane with zero twist is discretised as

    E = Σ_k (θ_{k+1} − θ_k)² / (2 h_k) + Π Σ_j γ_j sin θ_j,

the bending term by the midpoint rule and the height by the trapezoidal rule on positions
``x_{k+1} = x_k + h_k (t_k + t_{k+1}) / 2``, so the clamped end angles are imposed exactly at
nodes (no half-cell offset: second-order accurate). A segment adds the end-position
constraint ``Σ_j b_j (cos θ_j, sin θ_j) = Δ``. This is the direct (first-discretise) form of
the paper's optimal-control problem eq. (11) in 2D; its Pontryagin form, eq. (12), is in
:mod:`geometry.pontryagin` as a reference.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache, partial

import casadi as ca
import numpy as np

from geometry.banded_lapack import banded_kkt
from geometry.banded_step import banded_step_kkt
from geometry.compiled import CompiledFunction
from geometry.mesh import Mesh
from geometry.newton import DEFAULT_NEWTON, NewtonOptions, NewtonResult, newton_kkt
from geometry.planar_newton import plain_iterations
from geometry.planar_step import step_graph
from geometry.rotations import Array


@dataclass(frozen=True, slots=True)
class PlanarSolution:
    """Node angles ``theta`` ``(N+1,)`` [rad], multipliers ``lam`` (the end force, ``(2,)``
    for a segment, empty for a hanging rod, non-dimensional), non-dimensional ``energy``, and
    the Newton record."""

    theta: Array
    lam: Array
    energy: float
    result: NewtonResult


def _energy(theta: Array, mesh: Mesh, pi_g: float) -> float:
    d = np.diff(theta)
    return float(0.5 * np.sum(d * d / mesh.h) + pi_g * (mesh.gravity @ np.sin(theta)))


def _band(theta: Array, mesh: Mesh, diag_extra: Array, free_end: bool) -> Array:
    """Lower-banded Hessian ``(2, n)`` of the bending term plus ``diag_extra`` ``(N+1,)``."""
    inv_h = 1.0 / mesh.h
    diag = np.zeros(theta.size)
    diag[:-1] += inv_h
    diag[1:] += inv_h
    diag += diag_extra
    stop = None if free_end else -1
    band = np.zeros((2, theta.size - 1 if free_end else theta.size - 2))
    band[0] = diag[1:stop]
    band[1, :-1] = -inv_h[1:stop][: band.shape[1] - 1]
    return band


def _gradient(theta: Array, mesh: Mesh, pi_g: float) -> Array:
    d = np.diff(theta) / mesh.h
    grad = pi_g * mesh.gravity * np.cos(theta)
    grad[:-1] -= d
    grad[1:] += d
    return grad


@lru_cache(maxsize=64)
@lru_cache(maxsize=64)
def _segment_parameters(mesh: Mesh) -> Array:
    """The mesh part ``(3N+2,)`` of the parameter vector: 1/h, b, gravity weights (meshes
    are cached and read-only: computed once a mesh, for the planar step and the cold heavy
    call alike)."""
    out = np.concatenate([1.0 / mesh.h, mesh.b, mesh.gravity])
    out.setflags(write=False)
    return out


def _segment_graph(n_segments: int, kind: str) -> ca.Function:
    """The planar segment's ``(x, λ, par) -> (f, g, band (2, n), c, J)`` (``kind`` 'full')
    or for the line search ``(x, par) -> (f, c)`` ('merit'); ``par`` =
    (Δx, Δz, Π, θ₀, θ_N, 1/h, b, gravity). The fused Newton step is
    :func:`geometry.planar_step.step_graph`."""
    n = n_segments - 1
    x, lam = ca.SX.sym("x", n), ca.SX.sym("lam", 2)
    par = ca.SX.sym("par", 5 + 3 * n_segments + 2)
    inv_h = par[5 : 5 + n_segments]
    b = par[5 + n_segments : 6 + 2 * n_segments]
    weight = par[2] * par[6 + 2 * n_segments :]

    theta = ca.vertcat(par[3], x, par[4])
    cos, sin = ca.cos(theta), ca.sin(theta)
    d = theta[1:] - theta[:-1]
    dh = d * inv_h
    f = 0.5 * ca.dot(d, dh) + ca.dot(weight, sin)
    c = ca.vertcat(ca.dot(b, cos) - par[0], ca.dot(b, sin) - par[1])
    if kind == "merit":
        return ca.Function("planar_merit", [x, par], [f, c])
    w_in, b_in, cos_in, sin_in = weight[1:-1], b[1:-1], cos[1:-1], sin[1:-1]
    g = w_in * cos_in + dh[:-1] - dh[1:]
    diag = inv_h[:-1] + inv_h[1:] - ((w_in + lam[1] * b_in) * sin_in + lam[0] * b_in * cos_in)
    j0, j1 = -b_in * sin_in, b_in * cos_in
    band = ca.densify(ca.vertcat(diag, ca.vertcat(-inv_h[1:-1], 0)))
    jac = ca.densify(ca.horzcat(j0, j1).T)
    return ca.Function("planar_full", [x, lam, par], [f, g, band, c, jac])


@lru_cache(maxsize=16)
def planar_functions(n_segments: int) -> tuple[CompiledFunction, CompiledFunction]:
    """The compiled (when possible) full and merit functions of the planar segment."""
    return (
        CompiledFunction("planar_full", (n_segments,), partial(_segment_graph, n_segments, "full")),
        CompiledFunction(
            "planar_merit", (n_segments,), partial(_segment_graph, n_segments, "merit")
        ),
    )


@lru_cache(maxsize=16)
def planar_step_function(n_segments: int) -> CompiledFunction:
    """The compiled (when possible) fused Newton step of the planar segment (loops:
    :mod:`geometry.planar_step`)."""
    build = partial(step_graph, n_segments)
    return CompiledFunction("planar_step", (n_segments,), build)


def solve_planar_segment(
    theta: Array,
    chord: Array,
    pi_g: float,
    mesh: Mesh,
    lam: Array | None = None,
    options: NewtonOptions = DEFAULT_NEWTON,
) -> PlanarSolution:
    """Clamped–clamped planar segment.

    ``theta`` ``(N+1,)`` initial node angles whose first and last entries are the clamped end
    angles (kept fixed); ``chord`` ``(2,)`` the end position relative to the start, in units of
    L, in the (horizontal, z) coordinates of the plane; ``lam`` an initial multiplier guess.
    With inertia control (the default) a Newton step is one compiled call per tried shift
    (:mod:`geometry.banded_step`), else the banded LAPACK path.
    """
    theta = np.array(theta, dtype=float)
    full_fn, merit_fn = planar_functions(mesh.n_segments)
    chord2 = np.asarray(chord, dtype=float)
    par = np.concatenate([chord2, [pi_g, theta[0], theta[-1]], _segment_parameters(mesh)])
    n = theta.size - 2

    def evaluate(x: Array, lm: Array) -> tuple[float, Array, Array, Array, Array]:
        f, g, band, c, jac = full_fn(x, lm, par)
        return float(f[0]), g, band.reshape(2, n), c, jac

    def merit(x: Array) -> tuple[float, Array]:
        f, c = merit_fn(x, par)
        return float(f[0]), c

    plain = None
    if options.inertia_control:
        step = planar_step_function(mesh.n_segments)
        solve_kkt = banded_step_kkt(step, par, 2, options.first_shift)
        plain = plain_iterations(mesh.n_segments, par, options)
    else:
        solve_kkt = banded_kkt(evaluate, options)
    lam0 = np.zeros(2) if lam is None else np.asarray(lam, dtype=float)
    res = newton_kkt(solve_kkt, merit, theta[1:-1].copy(), lam0, options, plain)
    theta[1:-1] = res.x
    energy = _energy(theta, mesh, pi_g) if res.energy is None else res.energy
    return PlanarSolution(theta, res.lam, energy, res)


def solve_planar_hanging(
    theta: Array,
    pi_g: float,
    mesh: Mesh,
    options: NewtonOptions = DEFAULT_NEWTON,
) -> PlanarSolution:
    """Clamped–free planar rod: ``theta`` ``(N+1,)`` initial angles, ``theta[0]`` clamped."""
    theta = np.array(theta, dtype=float)
    no_c = np.zeros(0)
    no_j = np.zeros((0, theta.size - 1))

    def full(x: Array) -> Array:
        theta[1:] = x
        return theta

    def evaluate(x: Array, lm: Array) -> tuple[float, Array, Array, Array, Array]:
        th = full(x)
        extra = -pi_g * mesh.gravity * np.sin(th)
        band = _band(th, mesh, extra, free_end=True)
        grad = _gradient(th, mesh, pi_g)[1:]
        return _energy(th, mesh, pi_g), grad, band, no_c, no_j

    def merit(x: Array) -> tuple[float, Array]:
        return _energy(full(x), mesh, pi_g), no_c

    res = newton_kkt(banded_kkt(evaluate, options), merit, theta[1:].copy(), no_c, options)
    out = full(res.x).copy()
    return PlanarSolution(out, res.lam, _energy(out, mesh, pi_g), res)


def planar_positions(theta: Array, mesh: Mesh) -> Array:
    """In-plane node positions ``(N+1, 2)`` (horizontal, z) in units of L from the start."""
    t = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    return mesh.cumulative @ t

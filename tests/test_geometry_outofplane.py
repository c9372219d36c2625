"""Out-of-plane stability of planar shapes, on by default (issue 21, item 2): the mass-weighted
curvature and its extrapolation, a bulge that turns over about its chord, a 3D branch of planar
boundary conditions that comes back to the plane."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sl

from geometry import Pose, RodParams, SolverOptions, solve_hanging, solve_segment
from geometry.canonical import canonicalize
from geometry.canonical_solve import (
    _checked_out_of_plane,
    _planar_segment,
    _stable_out_of_plane,
)
from geometry.mesh import Mesh, make_mesh
from geometry.newton import NewtonOptions
from geometry.outofplane import (
    least_out_of_plane_curvature,
    out_of_plane_band,
    out_of_plane_stable,
)
from geometry.transfer import planar_data

OPTS = SolverOptions()
# a light rod compressed to 0.8 of its length between level clamps along the chord: it
# buckles into a bulge, up or down; turning the bulge about the chord costs no elastic energy
LIGHT = RodParams(1.0, 1.0, 0.8, 0.05)  # w L³/EI = 0.05, GJ/EI = 0.8
LEVEL = (Pose([0, 0, 1], [1, 0, 0]), Pose([0.8, 0, 1], [1, 0, 0]))
PRECISE = NewtonOptions(max_iter=60, step_tol=1e-11)


def test_the_out_of_plane_check_is_on_by_default() -> None:
    assert SolverOptions().out_of_plane is True


def _bulge(sign: float, n: int) -> tuple:
    can = canonicalize(*LEVEL, LIGHT)
    angles = planar_data(can)
    assert angles is not None
    mesh = make_mesh(n, 0.0)
    start = (sign * np.sin(2 * np.pi * mesh.s), None)
    sol = _planar_segment(can, start, False, mesh, angles, PRECISE)
    assert sol.converged and sol.stable
    z = mesh.cumulative @ np.sin(sol.theta)
    assert sign * z[n // 2] > 0.2  # bulging up (sign 1) or down (sign -1)
    return can, angles, mesh, sol


def _dense_least_curvature(sol, can, mesh) -> float:  # type: ignore[no-untyped-def]
    """Independent: the least generalised eigenvalue of the dense reduced H_⊥ against the
    lumped node masses (scipy's dense symmetric solver)."""
    band, jac = out_of_plane_band(sol.theta, sol.lam, can.pi_g, can.gamma, mesh)
    n = band.shape[1]
    dense = np.zeros((n, n))
    for r in range(band.shape[0]):
        for j in range(n - r):
            dense[j + r, j] = dense[j, j + r] = band[r, j]
    basis = sl.null_space(jac)
    mass = np.diag(np.repeat(mesh.b[1:-1], 2))
    return float(sl.eigh(basis.T @ dense @ basis, basis.T @ mass @ basis, eigvals_only=True)[0])


@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["up", "down"])
def test_the_least_curvature_is_the_dense_generalised_eigenvalue(sign: float) -> None:
    can, _, mesh, sol = _bulge(sign, 40)
    banded = least_out_of_plane_curvature(sol.theta, sol.lam, can.pi_g, can.gamma, mesh)
    assert banded == pytest.approx(_dense_least_curvature(sol, can, mesh), abs=1e-5)


def test_the_bulge_turning_over_is_unstable_up_and_stable_down() -> None:
    # physics: turning the bulge by φ about the chord changes only its height, E(φ) = E_el
    # + G cos φ, so the curvature along that mode is −G up and +G down, G > 0 (the rod's,
    # mesh-converged); the discrete curvature carries an O(h²) error that at N = 80 makes
    # the down bulge's negative too, which the extrapolation from N = 40 removes
    curv = {}
    for sign in (1.0, -1.0):
        for n in (40, 80, 160):
            can, _, mesh, sol = _bulge(sign, n)
            curv[sign, n] = least_out_of_plane_curvature(
                sol.theta, sol.lam, can.pi_g, can.gamma, mesh
            )
    for sign in (1.0, -1.0):  # second order: halving h cuts the change about 4x
        assert abs(curv[sign, 160] - curv[sign, 80]) <= 0.5 * abs(curv[sign, 80] - curv[sign, 40])
    up = curv[1.0, 80] + (curv[1.0, 80] - curv[1.0, 40]) / 3
    down = curv[-1.0, 80] + (curv[-1.0, 80] - curv[-1.0, 40]) / 3
    assert up < 0 < down
    assert abs(up + down) <= 0.1 * abs(up - down)  # ±G
    assert curv[-1.0, 80] < 0  # the raw inertia would call the down bulge unstable
    for sign, stable in ((1.0, False), (-1.0, True)):
        can, _, mesh, sol = _bulge(sign, 80)
        assert out_of_plane_stable(sol.theta, sol.lam, can.pi_g, can.gamma, mesh) is False
        assert _stable_out_of_plane(can, sol, mesh, OPTS) is stable


def test_an_upward_bulge_turns_over_into_its_mirror_image() -> None:
    can, angles, mesh, up = _bulge(1.0, OPTS.planar_segments)
    down = _checked_out_of_plane(can, up, mesh, angles, OPTS)
    # the mirror image θ → −θ meets the same BCs with the same bending energy and the
    # opposite height: to first order in Π it is the downward equilibrium and
    # E_up − E_down = 2 Π Σ g_j sin θ_j
    assert down.converged and down.stable and down.planar
    assert down.theta is not None
    assert np.max(np.abs(down.theta + up.theta)) < 10 * can.pi_g**2
    gravity = can.pi_g * float(mesh.gravity @ np.sin(up.theta))
    assert up.energy - down.energy == pytest.approx(2 * gravity, rel=can.pi_g)
    # and it is the planar equilibrium the planar Newton finds from that mirror image
    _, _, _, mirror = _bulge(-1.0, OPTS.planar_segments)
    assert np.max(np.abs(down.theta - mirror.theta)) < 1e-6


def test_a_3d_branch_of_planar_bcs_comes_back_to_the_planar_path() -> None:
    rod = RodParams(2.0, 0.4, 0.3, 0.6)
    start, end = Pose([0, 0, 1], [1, 0, 0]), Pose([1.3, 0, 0.7], [1, 0, 0])
    moved = Pose([1.31, 0, 0.7], [1, 0, 0])
    three_d = solve_segment(start, end, rod, options=SolverOptions(planar=False))
    assert three_d.success and three_d.stable and not three_d.planar
    warm = solve_segment(start, moved, rod, three_d)
    cold = solve_segment(start, moved, rod)
    assert warm.success and warm.stable and warm.planar and cold.planar
    s = np.linspace(0, rod.length, 41)
    assert np.max(np.abs(warm.points(s) - cold.points(s))) < 1e-6 * rod.length
    # without the check the solve stays on the 3D path, as before
    off = solve_segment(start, moved, rod, three_d, options=SolverOptions(out_of_plane=False))
    assert off.success and not off.planar
    assert np.max(np.abs(off.points(s) - cold.points(s))) < 5e-3 * rod.length


def test_stability_out_of_the_plane_is_tested_on_the_default_path() -> None:
    # issue 21's light tilted case: stable in its plane, unstable out of it; by default the
    # solve returns the 3D equilibrium it descends to, of lower energy
    rod = RodParams(2.0, 0.5, 0.375, 8.0 * 0.5 / 8.0)
    th0, th1, ratio, phi = 0.576, -1.663, 0.542, 0.512
    start = Pose([0, 0, 0], [math.cos(th0), 0, math.sin(th0)])
    chord = [ratio * 2 * math.cos(phi), 0, ratio * 2 * math.sin(phi)]
    end = Pose(chord, [math.cos(th1), 0, math.sin(th1)], math.pi)
    planar = solve_segment(start, end, rod, options=SolverOptions(out_of_plane=False))
    shape = solve_segment(start, end, rod)
    assert planar.success and planar.stable and planar.planar
    assert shape.success and shape.stable and not shape.planar
    assert shape.energy < planar.energy


def _hanging_band_args(start: Pose, rod: RodParams, n: int) -> tuple[np.ndarray, float, Mesh]:
    """The planar angles of the hanging equilibrium from ``start`` on ``n`` segments, its
    w L³/EI and its mesh."""
    opts = SolverOptions(planar_segments=n)
    shape = solve_hanging(start, rod, options=opts)
    assert shape.success and shape.stable
    sol = shape._canonical[0]
    mesh = make_mesh(n, opts.grading_for(rod.gravity_number), clamped_end=False)
    assert np.array_equal(mesh.s, sol.s)
    return sol.theta, rod.gravity_number, mesh


def test_hanging_ends_off_the_vertical_are_stable_out_of_their_plane() -> None:
    # solve_hanging checks stability in its plane only: it is the 3D verdict too, because a
    # hanging end clamped off the vertical has no out-of-plane mode of negative curvature
    # (391 of 391 random cases measured, w L3/EI 0.1-5000, docs/shape-model.md)
    rng = np.random.default_rng(4)
    for _ in range(24):
        th = rng.uniform(-0.5 * math.pi, 0.5 * math.pi - 0.1)
        ei = 10 ** rng.uniform(-1.5, 0.5)
        rod = RodParams(rng.uniform(0.5, 5.0), ei, 0.75 * ei, 10 ** rng.uniform(-1.0, 1.0))
        if rod.gravity_number > 5e3:
            continue
        theta, pi_g, mesh = _hanging_band_args(Pose([0, 0, 2], [math.cos(th), 0, math.sin(th)]),
                                               rod, OPTS.planar_segments)  # fmt: skip
        assert out_of_plane_stable(theta, np.zeros(0), pi_g, 0.75, mesh, free_end=True)


def test_a_hanging_end_clamped_upright_turns_freely_about_the_vertical() -> None:
    # clamped pointing straight up, a heavy end droops to one side; turning the whole shape
    # about the vertical clamp axis costs no energy (gravity is symmetric about it, and an
    # isotropic rod's frame follows without twist), so the least out-of-plane curvature is
    # zero: the discrete one is negative by a discretisation error that falls as N^-2
    rod = RodParams(2.0, 0.1, 0.075, 665.0 * 0.1 / 8.0)
    up = Pose([0, 0, 2], [0, 0, 1])
    curvature = []
    for n in (80, 160):
        theta, pi_g, mesh = _hanging_band_args(up, rod, n)
        curvature.append(least_out_of_plane_curvature(theta, np.zeros(0), pi_g, 0.75, mesh, True))
    coarse, fine = curvature
    assert coarse < 0.0 and fine < 0.0
    assert 3.5 < coarse / fine < 4.5  # second order: the continuum's value is 0
    assert abs(fine) < 1e-4 * rod.gravity_number


def test_a_compressed_s_leaves_the_plane_within_one_solves_iterations() -> None:
    # an S between level clamps (seen in the smoke suite's bay-1-k2): stable in its plane,
    # not out of it; the 3D descent from the first kick converges within the iterations
    # of one solve (it took ~100 before the trust radius shrank after a backtracked step)
    rod = RodParams(1.0, 1.0, 0.8, 0.279)
    start, end = Pose([0, 0, 1], [1, 0, 0]), Pose([0.8046, 0, 1.2559], [1, 0, 0])
    planar = solve_segment(start, end, rod, options=SolverOptions(out_of_plane=False))
    shape = solve_segment(start, end, rod)
    assert planar.success and planar.stable and planar.planar
    assert shape.success and shape.stable and not shape.planar
    assert shape.energy < planar.energy
    assert np.max(np.abs(shape.node_positions[:, 1])) > 0.1 * rod.length  # out of the plane
    assert shape.iterations <= OPTS.max_iter


def test_the_fused_check_counts_as_the_lapack_inertia() -> None:
    # the one compiled call (band, LDLᵀ pivots, Schur complement) against the numpy band and
    # LAPACK's factorisation, on random states (not equilibria: both signs occur)
    from geometry.banded_lapack import reduced_negative_count

    rng = np.random.default_rng(0)
    mesh = make_mesh(24, 0.3)
    verdicts = []
    for _ in range(60):
        theta = rng.normal(0, 0.3) + rng.normal(0, 0.3) * np.sin(np.pi * mesh.s * rng.uniform(1, 3))
        lam = rng.normal(0, 30, 2)
        pi_g, gamma = 10 ** rng.uniform(-2, 2), rng.uniform(0.3, 1.5)
        band, jac = out_of_plane_band(theta, lam, pi_g, gamma, mesh)
        reference = reduced_negative_count(band, jac) == 0
        assert out_of_plane_stable(theta, lam, pi_g, gamma, mesh) is reference
        verdicts.append(reference)
    assert 5 <= sum(verdicts) <= 55


def test_the_looped_check_has_the_pivots_of_the_dense_ldl() -> None:
    # the compiled check is a loop over 2 × 2 Schur blocks of the nodes: its pivots are those
    # of the scalar LDLᵀ without pivoting of the dense H_⊥, and s = J H_⊥⁻¹ Jᵀ
    from geometry.fastcall import BufferedFunction
    from geometry.outofplane import _check_function, _check_graph

    rng = np.random.default_rng(1)
    mesh = make_mesh(24, 0.3)
    with_pivots = BufferedFunction(_check_graph(24, pivots=True))
    for _ in range(20):
        theta = rng.normal(0, 0.3) + rng.normal(0, 0.3) * np.sin(np.pi * mesh.s * rng.uniform(1, 3))
        lam = rng.normal(0, 30, 2)
        pi_g, gamma = 10 ** rng.uniform(-2, 2), rng.uniform(0.3, 1.5)
        args = (theta, lam, np.array([pi_g, gamma]), 1.0 / mesh.h, mesh.b, mesh.gravity)
        pivots, schur = with_pivots(*args)
        (summary,) = _check_function(24)(*args)
        band, jac = out_of_plane_band(theta, lam, pi_g, gamma, mesh)
        n = band.shape[1]
        dense = np.zeros((n, n))
        for r in range(band.shape[0]):
            for j in range(n - r):
                dense[j + r, j] = dense[j, j + r] = band[r, j]
        reference = []
        work = dense.copy()
        for j in range(n):
            reference.append(work[j, j])
            work[j + 1 :, j + 1 :] -= np.outer(work[j + 1 :, j], work[j, j + 1 :]) / work[j, j]
        assert pivots == pytest.approx(reference, rel=1e-8, abs=1e-10 * np.abs(reference).max())
        exact = float((jac @ np.linalg.solve(dense, jac.T)).item())
        assert float(schur[0]) == pytest.approx(exact, rel=1e-8, abs=1e-12)
        # the summary the verdict reads (the loop's own reductions): the pivots', exactly
        negative, smallest, nans, s = summary.tolist()
        assert negative == np.count_nonzero(pivots < 0) and nans == 0
        assert smallest == np.abs(pivots).min() and s == schur[0]
    # a NaN pivot is counted (the verdict is then None, as for a zero pivot)
    theta[5] = np.nan
    (summary,) = _check_function(24)(theta, *args[1:])
    assert summary[2] > 0
    assert out_of_plane_stable(theta, lam, pi_g, gamma, mesh) is None


def test_the_compiled_check_is_a_loop_not_unrolled() -> None:
    # its generated C grows with the element count only through the loop bounds (32 kB at
    # N = 80); the unrolled LDLᵀ it replaced was 487 kB of C at N = 80 and 242 kB at N = 40
    # (250 kB compiled: a cold solve spent more time fetching it than running it)
    import casadi as ca

    from geometry.outofplane import _check_graph

    sizes = []
    for n in (40, 80):
        gen = ca.CodeGenerator("oop_check_size")
        gen.add(_check_graph(n))
        sizes.append(len(gen.dump()))
    assert sizes[1] < 1.2 * sizes[0] and sizes[1] < 100_000

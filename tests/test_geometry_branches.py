"""Which equilibrium a solve returns: out-of-plane stability of planar shapes and the twist
branch of a cold 3D solve (issue 21, items 2 and 3)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from geometry import Pose, RodParams, SolverOptions, solve_segment
from geometry.banded_lapack import reduced_negative_count
from geometry.canonical import canonicalize, total_twist
from geometry.canonical_solve import (
    _newton_options,
    _planar_segment,
    _planar_start,
    planar_quats,
)
from geometry.mesh import make_mesh
from geometry.outofplane import out_of_plane_stable
from geometry.rod3d import mesh_parameters, rod_functions, solve_rod_segment
from geometry.transfer import planar_data


def planar_pose(position: list[float], theta: float) -> Pose:
    tangent = [math.cos(theta), 0.0, math.sin(theta)]
    return Pose(position, tangent, 0.0 if math.cos(theta) > 0 else math.pi)


def planar_solution(start: Pose, end: Pose, rod: RodParams, opts: SolverOptions) -> tuple:
    """The planar path's own equilibrium (before any out-of-plane check) and its problem."""
    can = canonicalize(start, end, rod)
    mesh = make_mesh(opts.planar_segments, opts.grading_for(can.pi_g))
    angles = planar_data(can)
    assert angles is not None
    start = _planar_start(can, None, mesh, angles)
    sol = _planar_segment(can, start, True, mesh, angles, _newton_options(opts, True))
    return can, mesh, sol


def test_out_of_plane_check_agrees_with_the_3d_hessian() -> None:
    # independent computation: the reduced Hessian of the 3D quaternion rod (rod3d, its own
    # assembled Hessian) at the planar state has no negative eigenvalue iff the planar
    # out-of-plane check says stable (its in-plane block is positive definite here)
    n = 24
    opts = SolverOptions(planar_segments=n, out_of_plane=True)
    rng = np.random.default_rng(3)
    checked = {True: 0, False: 0}
    for _ in range(14):
        length, ei, pi_g = (
            rng.uniform(1, 4),
            10 ** rng.uniform(-1.3, 0.3),
            10 ** rng.uniform(0, 1.5),
        )
        rod = RodParams(length, ei, rng.uniform(0.3, 1.5) * ei, pi_g * ei / length**3)
        ratio, phi = rng.uniform(0.05, 0.9), rng.uniform(-1.5, 1.5)
        start = planar_pose([0, 0, 0], rng.uniform(-math.pi, math.pi))
        chord = ratio * length * np.array([math.cos(phi), 0, math.sin(phi)])
        end = planar_pose(list(chord), rng.uniform(-math.pi, math.pi))
        can, mesh, sol = planar_solution(start, end, rod, opts)
        if not (sol.converged and sol.stable):
            continue
        oop = out_of_plane_stable(sol.theta, sol.lam, can.pi_g, can.gamma, mesh)
        quats = planar_quats(sol.theta, can.q0)
        mu = 1.0 / float(np.min(mesh.h))
        par = np.concatenate(
            [quats[0], quats[-1], can.chord, [can.pi_g, can.gamma, mu], mesh_parameters(mesh)]
        )
        lam3 = np.array([sol.lam[0], 0.0, sol.lam[1]])
        _, _, band, _, jac = rod_functions(n).full(quats[1:-1].ravel(), lam3, par)
        negative = reduced_negative_count(band.reshape(8, -1), jac)
        assert oop == (negative == 0)
        checked[bool(oop)] += 1
    assert checked[True] >= 3 and checked[False] >= 3


ROD_8 = RodParams(2.0, 0.5, 0.375, 8.0 * 0.5 / 8.0)  # w L³/EI = 8
ROD_2 = RodParams(2.0, 0.5, 0.375, 2.0 * 0.5 / 8.0)  # w L³/EI = 2
TILTED = (
    planar_pose([0, 0, 0], 0.576),
    planar_pose([0.542 * 2 * math.cos(0.512), 0, 0.542 * 2 * math.sin(0.512)], -1.663),
)
STEEP = (
    planar_pose([0, 0, 0], -0.440),
    planar_pose([0.342 * 2 * math.cos(-1.458), 0, 0.342 * 2 * math.sin(-1.458)], -2.214),
)


@pytest.mark.parametrize(("rod", "bcs"), [(ROD_8, TILTED), (ROD_2, STEEP)], ids=["light", "steep"])
def test_a_planar_shape_unstable_out_of_plane_leaves_the_plane(
    rod: RodParams, bcs: tuple[Pose, Pose]
) -> None:
    start, end = bcs
    opts = SolverOptions(out_of_plane=True)
    can, mesh, planar = planar_solution(start, end, rod, opts)
    assert planar.converged and planar.stable  # stable in its plane ...
    assert out_of_plane_stable(planar.theta, planar.lam, can.pi_g, can.gamma, mesh) is False
    # ... and not in 3D: a random out-of-plane kick of it, solved by the 3D rod, descends
    m3 = make_mesh(opts.segments, opts.grading_for(can.pi_g))
    quats = planar_quats(np.interp(m3.s, mesh.s, planar.theta), can.q0)
    rng = np.random.default_rng(1)
    kicked = quats + 0.02 * rng.standard_normal(quats.shape) * np.sin(np.pi * m3.s)[:, None]
    kicked[0], kicked[-1] = can.q0, can.q1
    grading = opts.grading_for(can.pi_g)
    down = solve_rod_segment(kicked, can.chord, can.pi_g, can.gamma, grading)
    assert down.result.converged and down.energy < 0.95 * planar.energy
    shape = solve_segment(start, end, rod, options=opts)
    assert shape.success and shape.stable
    energy = shape.energy / (rod.bending_stiffness / rod.length)  # canonical, z0 = 0
    assert energy <= 0.95 * planar.energy
    sol = shape._canonical[0]
    if shape.planar:
        # the descent ended in the plane, on another planar equilibrium: stable in 3D too
        assert out_of_plane_stable(sol.theta, sol.lam, can.pi_g, can.gamma, mesh) is True
        sol = solve_segment(start, end, rod, options=replace(opts, planar=False))._canonical[0]
    # the returned shape is a minimum: kicked, the 3D rod comes back to the same energy
    energy = sol.energy
    again = sol.quats + 0.02 * rng.standard_normal(sol.quats.shape) * np.sin(np.pi * m3.s)[:, None]
    again[0], again[-1] = can.q0, can.q1
    back = solve_rod_segment(again, can.chord, can.pi_g, can.gamma, grading)
    assert back.result.converged and abs(back.energy - energy) <= 1e-6 * abs(energy)


# issue 21 item 3: L 2.44 m, w L³/EI 5.1, GJ/EI 0.53, a roll mismatch near −π/2
ROD_T = RodParams(2.44, 0.5, 0.53 * 0.5, 5.1 * 0.5 / 2.44**3)
T_START = Pose([0, 0, 0], [0.79753444, 0.58216044, 0.15820253], -1.563783342042287)
T_END = Pose(
    [0.77567862, -1.52230404, 0.46686891], [0.2986754, 0.48362036, -0.82274197], -2.6878721936
)


def test_a_cold_solve_keeps_the_lowest_energy_stable_twist_branch() -> None:
    one = solve_segment(T_START, T_END, ROD_T, options=SolverOptions(cold_branches=False))
    best = solve_segment(T_START, T_END, ROD_T)
    assert one.success and one.stable and best.success and best.stable
    assert best.energy < one.energy - 0.05 * abs(one.energy)
    twist_one = total_twist(one._canonical[0].quats)
    twist_best = total_twist(best._canonical[0].quats)
    assert abs(twist_one - twist_best) > math.pi  # another twist branch
    # with history the solve follows its branch: a small motion from the other shape
    moved = Pose(T_END.position + [0.01, 0, 0], T_END.tangent, T_END.roll)
    warm = solve_segment(T_START, moved, ROD_T, one)
    assert warm.success and abs(total_twist(warm._canonical[0].quats) - twist_one) < 0.5


def test_a_slow_planar_descent_is_continued_not_wound_into_a_kink() -> None:
    # issue 21 (found by the suite count, families/chain-102): a light, nearly taut piece
    # (chord 0.95 L, w L³/EI 0.03) whose cold planar Newton needs 34 iterations; stopped at
    # 30, the other winding of the end angle converged onto a kink (one element-sized loop,
    # the end angle wound by 2π, 190× the energy) that the out-of-plane test then rejected
    start = Pose([0.3775, 0, 1.0585], [1, 0, 0], 0.0)
    end = Pose([0.76359091, 0, 0.89759911], [0.99298534, 0, -0.11823751], 0.0)
    rod = RodParams(0.4395, 3.821, 3.0568, 1.2)
    shape = solve_segment(start, end, rod)
    assert shape.success and shape.stable and shape.planar
    full = solve_segment(start, end, rod, options=SolverOptions(planar=False))
    assert full.success and full.stable
    assert shape.energy == pytest.approx(full.energy, rel=1e-2)  # the 3D rod's equilibrium
    tangents = shape.tangents(np.linspace(0, rod.length, 400))
    angles = np.unwrap(np.arctan2(tangents[:, 2], tangents[:, 0]))
    assert np.ptp(angles) < 1.0  # no loop

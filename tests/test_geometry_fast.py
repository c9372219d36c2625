"""The solver's fast paths give the same values as the plain computations they replace."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from geometry import Pose, RodParams, Shape, SolverOptions, solve_segment
from geometry.canonical import canonicalize, quats_rotate_z
from geometry.canonical_solve import planar_quats as _planar_quats
from geometry.mesh import make_mesh
from geometry.rod3d import _unit_chain, mesh_parameters, rod_functions
from geometry.rotations import (
    frame_from_tangent_roll,
    frames_from_tangent_roll,
    quat_from_frame,
    quat_multiply,
    quats_from_frames,
)
from geometry.transfer import guess_theta, planar_angles, unwrapped_theta

ROD = RodParams(2.0, 0.3, 0.2, 1.5)


def _planar_and_3d() -> list[Shape]:
    a = Pose([0.1, -0.2, 0.3], [np.cos(0.4), np.sin(0.4), 0.2])
    b = Pose([0.9, 0.4, 0.1], [0.0, 1.0, -0.5], 0.7)
    level_a, level_b = Pose([0, 0, 0], [1, 0, 0]), Pose([1.2, 0, -0.2], [1, 0, 0.3])
    return [solve_segment(a, b, ROD), solve_segment(level_a, level_b, ROD)]


@pytest.mark.parametrize("index", [0, 1])
def test_lazy_shape_equals_eager_shape(index: int) -> None:
    lazy = _planar_and_3d()[index]
    assert lazy.success and lazy.planar == (index == 1)
    eager = Shape(
        lazy.rod,
        lazy.start,
        lazy.end,
        lazy.nodes.copy(),
        lazy.node_positions.copy(),
        lazy.node_quaternions.copy(),
        True,
        energy=lazy.energy,
    )
    s = np.linspace(0.0, ROD.length, 37)
    assert np.array_equal(eager.points(s), lazy.points(s))
    assert np.array_equal(eager.frames(s), lazy.frames(s))
    assert np.array_equal(eager.node_tangents, lazy.node_tangents)
    assert np.allclose(lazy.points(0.0)[0], lazy.start.position, atol=1e-12)
    assert np.allclose(lazy.points(ROD.length)[0], lazy.end.position, atol=1e-9)
    assert lazy.pose(0.7).position == pytest.approx(eager.pose(0.7).position)


def test_shape_is_immutable_and_replaced_shares_arrays() -> None:
    shape = _planar_and_3d()[0]
    with pytest.raises(AttributeError):
        shape.energy = 0.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        shape.node_positions[0, 0] = 1.0
    other = shape.replaced(warm=True, solve_time_s=1.0)
    assert other.warm and other.solve_time_s == 1.0 and not shape.warm
    assert other.node_positions is shape.node_positions
    with pytest.raises(TypeError):
        shape.replaced(nodes=shape.nodes)


def test_assembled_rod_derivatives_equal_automatic_ones() -> None:
    n_seg = 6
    fns = rod_functions(n_seg)
    x, p = ca.SX.sym("x", fns.n), ca.SX.sym("p", fns.nlp["p"].numel())
    lam = ca.SX.sym("lam", 3)
    f, c = ca.Function("e", [fns.nlp["x"], fns.nlp["p"]], [fns.nlp["f"], fns.nlp["g"]])(x, p)
    hess = ca.densify(ca.hessian(f + ca.dot(lam, c), x)[0])
    plain = ca.Function("plain", [x, lam, p], [ca.gradient(f, x), hess])
    rng = np.random.default_rng(3)
    for _ in range(3):
        q0, q1 = rng.normal(size=4), rng.normal(size=4)
        head = [q0 / np.linalg.norm(q0), q1 / np.linalg.norm(q1), rng.normal(size=3), [4, 0.7, 9]]
        par = np.concatenate([*head, mesh_parameters(make_mesh(n_seg, 0.5))])
        xv, lv = rng.normal(size=fns.n), rng.normal(size=3)
        _, g, band, _, _ = fns.full(xv, lv, par)
        g_ref, h_ref = (np.asarray(v) for v in plain(xv, lv, par))
        band = band.reshape(8, fns.n)
        full = np.zeros((fns.n, fns.n))
        for r in range(8):
            idx = np.arange(fns.n - r)
            full[idx + r, idx] = band[r, : fns.n - r]
        assert np.allclose(g, g_ref.ravel(), rtol=1e-12, atol=1e-10)
        assert np.allclose(np.tril(full), np.tril(h_ref), rtol=1e-12, atol=1e-10)


def test_unit_chain_flips_signs_like_the_sequential_rule() -> None:
    q = np.random.default_rng(5).normal(size=(30, 4))
    expected = q / np.linalg.norm(q, axis=1, keepdims=True)
    for i in range(1, expected.shape[0]):
        if expected[i] @ expected[i - 1] < 0:
            expected[i] = -expected[i]
    assert np.allclose(_unit_chain(q), expected, rtol=0.0, atol=1e-15)


@pytest.mark.parametrize("heading", [0.3, 0.3 + np.pi, 1.0])
def test_planar_guess_angles_equal_the_frame_route(heading: float) -> None:
    e = np.array([np.cos(0.3), np.sin(0.3), 0.0])
    guess = solve_segment(Pose([0, 0, 0], e), Pose(0.8 * e + [0, 0, -0.3], e + [0, 0, 0.4]), ROD)
    mesh = make_mesh(80, SolverOptions().grading_for(ROD.gravity_number))
    own = guess._canonical
    assert guess.planar and isinstance(own, tuple) and own[0].s is mesh.s
    chord = [np.cos(heading), np.sin(heading), 0.0]
    can = canonicalize(
        Pose([0.5, 0, 0.1], [1, 0, 0]), Pose([0.5, 0, 0.1] + np.array(chord), chord), ROD
    )
    fast = guess_theta(guess, can, mesh)
    slow = unwrapped_theta(quats_rotate_z(guess.node_quaternions, -can.angle))
    assert np.allclose(fast - fast[0], slow - slow[0], atol=1e-12)


def test_scalar_pose_frames_equal_the_array_functions() -> None:
    rng = np.random.default_rng(7)
    tangents = [rng.normal(size=3) for _ in range(200)] + [np.array([0.0, 0.0, -1.0])]
    for t in tangents:
        t = t / np.linalg.norm(t)
        roll = float(rng.uniform(-4.0, 4.0))
        frame = frames_from_tangent_roll(t, roll)
        assert np.allclose(frame_from_tangent_roll(t, roll), frame, rtol=0.0, atol=1e-15)
        assert np.allclose(quat_from_frame(frame), quats_from_frames(frame), rtol=0.0, atol=1e-15)
        pose = Pose([0, 0, 0], t, roll)
        assert np.allclose(pose.frame, frame, rtol=0.0, atol=1e-14)  # tangent renormalised


def test_scalar_planar_angles_equal_the_frame_formula() -> None:
    rng = np.random.default_rng(8)
    for theta, phi in rng.uniform(-3.0, 3.0, (50, 2)):
        t = np.array([np.cos(theta), 0.0, np.sin(theta)])
        b = np.array([t[2], 0.0, -t[0]])
        d1 = np.cos(phi) * b + np.sin(phi) * np.array([0.0, 1.0, 0.0])
        frame = np.stack([d1, np.cross(t, d1), t], axis=1)
        angles = planar_angles(quats_from_frames(frame))
        assert angles is not None
        assert angles == pytest.approx((theta, phi), abs=1e-12)
    assert planar_angles(quats_from_frames(frames_from_tangent_roll([0, 0.6, 0.8], 0.0))) is None


def test_planar_frames_equal_the_quaternion_product_and_meet_both_clamps() -> None:
    theta = np.random.default_rng(9).uniform(-2.0, 2.0, 81)
    q0 = np.array([0.5, -0.5, 0.5, 0.5])
    half = -0.5 * (theta - theta[0])
    zero = np.zeros_like(half)
    about_y = np.stack([np.cos(half), zero, np.sin(half), zero], axis=1)
    assert np.allclose(_planar_quats(theta, q0), quat_multiply(about_y, np.tile(q0, (81, 1))))
    shape = _planar_and_3d()[1]
    end = shape.node_quaternions[-1]
    assert abs(abs(end @ shape.end.quaternion) - 1.0) < 1e-9
    assert np.allclose(shape.node_positions[-1], shape.end.position, atol=1e-9)
    assert np.allclose(shape.node_positions[0], shape.start.position, atol=1e-12)

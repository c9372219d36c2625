"""Shape solver against closed forms, symmetries and independent computations (issue 3)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from geometry import Pose, RodParams, ShapeCache, SolverOptions, solve_hanging, solve_segment
from geometry.banded_lapack import reduced_negative_count
from geometry.mesh import make_mesh
from geometry.newton import NewtonOptions
from geometry.planar import solve_planar_hanging
from geometry.pontryagin import solve_eq12

FIG2_ROD = RodParams(5.0, 0.2, 0.15, 1.0)
FIG2_A = Pose([0.2, 0.0, 0.3], [1, 0, 0])
FIG2_B = Pose([2.7, 0.0, 1.3], [1, 0, 0])


def rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@pytest.fixture(scope="module")
def fig2_reference() -> object:
    """The paper's Fig. 2 case by its own eq. (12), solved by solve_bvp to 1e-8."""
    guess = solve_segment(FIG2_A, FIG2_B, FIG2_ROD)
    s = np.linspace(0.0, 1.0, 201)
    pts = guess.points(5.0 * s)
    tan = guess.tangents(5.0 * s)
    init = np.vstack([pts[:, 0], pts[:, 2], np.unwrap(np.arctan2(tan[:, 2], tan[:, 0]))])
    k1 = FIG2_ROD.bending_stiffness * FIG2_ROD.length / 2
    ref = solve_eq12(
        np.array([0.2, 0.3]), 0.0, np.array([2.7, 1.3]), 0.0, 5.0, k1, 1.0, init, 201, 1e-8
    )
    assert ref.success, ref.message
    return ref


# --- arguments --------------------------------------------------------------------------


def test_pose_normalises_and_names_bad_fields() -> None:
    p = Pose([1, 2, 3], [0, 0, 2.0])
    assert np.allclose(p.tangent, [0, 0, 1])
    with pytest.raises(ValueError, match="tangent"):
        Pose([0, 0, 0], [0, 0, 0])
    with pytest.raises(ValueError, match="position"):
        Pose([0, float("nan"), 0], [1, 0, 0])
    with pytest.raises(ValueError, match="tangent"):
        Pose([0, 0, 0], [1, float("nan"), 0])
    with pytest.raises(ValueError, match="roll"):
        Pose([0, 0, 0], [1, 0, 0], float("inf"))


def test_roll_convention_and_reversed() -> None:
    horizontal = Pose([0, 0, 0], [1, 0, 0])
    assert np.allclose(horizontal.frame[:, 0], [0, 0, 1])  # d1 = projection of +z
    quarter = Pose([0, 0, 0], [1, 0, 0], math.pi / 2)
    assert np.allclose(quarter.frame[:, 0], np.cross([1, 0, 0], [0, 0, 1]))
    vertical = Pose([0, 0, 0], [0, 0, -1])
    assert np.allclose(vertical.frame[:, 0], [1, 0, 0])  # from +x when t is vertical
    p = Pose([1, 2, 3], [1, 1, 0.5], 0.7)
    r = p.reversed()
    assert np.allclose(r.position, p.position)
    assert np.allclose(r.tangent, -p.tangent)
    assert np.allclose(r.frame[:, 0], p.frame[:, 0])
    assert np.allclose(r.reversed().frame, p.frame)


@pytest.mark.parametrize(
    ("field", "args"),
    [
        ("length", (0.0, 1.0, 1.0, 1.0)),
        ("bending_stiffness", (1.0, -1.0, 1.0, 1.0)),
        ("torsional_stiffness", (1.0, 1.0, 0.0, 1.0)),
        ("weight", (1.0, 1.0, 1.0, -0.1)),
        ("length", (float("nan"), 1.0, 1.0, 1.0)),
    ],
)
def test_rod_params_validation(field: str, args: tuple[float, ...]) -> None:
    with pytest.raises(ValueError, match=field):
        RodParams(*args)


def test_solver_bad_arguments_raise_value_error() -> None:
    with pytest.raises(ValueError, match="start"):
        solve_segment([0, 0, 0], FIG2_B, FIG2_ROD)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="end"):
        solve_segment(FIG2_A, None, FIG2_ROD)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="rod"):
        solve_hanging(FIG2_A, 5.0)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="guess"):
        solve_segment(FIG2_A, FIG2_B, FIG2_ROD, guess=3)  # type: ignore[arg-type]
    shape = solve_segment(FIG2_A, FIG2_B, FIG2_ROD)
    with pytest.raises(ValueError, match="s must lie"):
        shape.points(5.5)


def test_taut_request_is_a_result_not_an_exception() -> None:
    far = Pose([5.2, 0.0, 0.3], [1, 0, 0])
    shape = solve_segment(FIG2_A, far, FIG2_ROD)
    assert not shape.success and shape.reason == "taut"
    exact = Pose([5.2, 0.0, 0.3], [0, 1, 0])
    assert solve_segment(Pose([0.2, 0, 0.3], [1, 0, 0]), exact, FIG2_ROD).reason == "taut"


# --- closed forms -----------------------------------------------------------------------


def test_small_deflection_cantilever_tip() -> None:
    rod = RodParams(1.0, 1.0, 0.75, 0.01)
    shape = solve_hanging(Pose([0, 0, 0], [1, 0, 0]), rod)
    assert shape.success and shape.stable and shape.planar
    tip = -shape.points(1.0)[0, 2]
    expected = rod.weight * rod.length**4 / (8 * rod.bending_stiffness)
    assert tip == pytest.approx(expected, rel=2e-3)


def _catenary(span: float, length: float) -> tuple[float, float]:
    """Parameter ``a`` and end slope angle of the level catenary of ``span`` and ``length``."""
    a = brentq(lambda a: 2 * a * math.sinh(span / (2 * a)) - length, 0.1, 1e3)
    return a, math.atan(math.sinh(span / (2 * a)))


def test_soft_heavy_cable_approaches_catenary() -> None:
    span, length = 3.0, 4.0
    a, slope = _catenary(span, length)
    errors = []
    for ei in (1e-2, 1e-3):
        rod = RodParams(length, ei, 0.75 * ei, 2.0)
        start = Pose([0, 0, 0], [math.cos(slope), 0, -math.sin(slope)])
        end = Pose([span, 0, 0], [math.cos(slope), 0, math.sin(slope)])
        shape = solve_segment(start, end, rod, options=SolverOptions(planar_segments=200))
        assert shape.success and shape.stable
        pts = shape.points(np.linspace(0, length, 401))
        cat_z = a * np.cosh((pts[:, 0] - span / 2) / a) - a * math.cosh(span / (2 * a))
        errors.append(float(np.max(np.abs(pts[:, 2] - cat_z))))
    assert errors[1] < 5e-3 * length
    assert errors[1] < 0.5 * errors[0]  # converges as EI -> 0


def test_level_sag_is_mirror_symmetric() -> None:
    rod = RodParams(3.0, 0.3, 0.2, 1.5)
    shape = solve_segment(Pose([0, 0, 1], [1, 0, 0]), Pose([2, 0, 1], [1, 0, 0]), rod)
    s = np.linspace(0, 3.0, 31)
    p, q = shape.points(s), shape.points(3.0 - s)
    assert np.allclose(p[:, 2], q[:, 2], atol=1e-8)
    assert np.allclose(p[:, 0], 2.0 - q[:, 0], atol=1e-8)


def test_level_sag_end_forces_carry_the_weight() -> None:
    rod = RodParams(3.0, 0.3, 0.2, 1.5)
    shape = solve_segment(Pose([0, 0, 1], [1, 0, 0]), Pose([2, 0, 1], [1, 0, 0]), rod)
    assert shape.end_force[2] == pytest.approx(-rod.weight * rod.length / 2, rel=1e-6)
    tight = solve_segment(Pose([0, 0, 1], [1, 0, 0]), Pose([2.9, 0, 1], [1, 0, 0]), rod)
    assert tight.end_force[0] < 0  # a nearly taut cable pulls its end support inwards


def test_paper_fig2_case_against_eq12_reference(fig2_reference: object) -> None:
    shape = solve_segment(FIG2_A, FIG2_B, FIG2_ROD)
    assert shape.success and shape.planar and shape.stable
    s = np.linspace(0, 1, 1001)
    ref = fig2_reference.points(s)  # type: ignore[attr-defined]
    mine = shape.points(5.0 * s)[:, [0, 2]]
    assert np.max(np.linalg.norm(mine - ref, axis=1)) < 3e-3
    assert ref[:, 1].min() == pytest.approx(-1.116, abs=2e-3)
    assert np.allclose(shape.points(5.0)[0], [2.7, 0, 1.3], atol=1e-9)


def test_discretisation_converges_at_second_order(fig2_reference: object) -> None:
    s = np.linspace(0, 1, 501)
    ref = fig2_reference.points(s)  # type: ignore[attr-defined]
    err = []
    for n in (40, 80):
        shape = solve_segment(FIG2_A, FIG2_B, FIG2_ROD, options=SolverOptions(planar_segments=n))
        err.append(np.max(np.linalg.norm(shape.points(5.0 * s)[:, [0, 2]] - ref, axis=1)))
    assert 3.0 < err[0] / err[1] < 5.0


def _fig2_error_3d(reference: object, segments: int) -> float:
    s = np.linspace(0, 1, 1001)
    ref = reference.points(s)  # type: ignore[attr-defined]
    opts = SolverOptions(planar=False, segments=segments)
    shape = solve_segment(FIG2_A, FIG2_B, FIG2_ROD, options=opts)
    assert shape.success and not shape.planar
    return float(np.max(np.linalg.norm(shape.points(5.0 * s)[:, [0, 2]] - ref, axis=1)))


def test_the_3d_path_meets_its_stated_resolution(fig2_reference: object) -> None:
    # docs/shape-model.md, "Resolution of the 3D path": at the default N the 3D path is
    # within 0.1 % of L of eq. (12) on the Fig. 2 geometry (0.076 % measured at w L³/EI 625)
    assert SolverOptions().segments == 48
    assert _fig2_error_3d(fig2_reference, 48) <= 1e-3 * FIG2_ROD.length


@pytest.mark.slow
def test_the_3d_path_error_falls_as_n_squared(fig2_reference: object) -> None:
    # the rule of docs/shape-model.md: error ≈ 0.084 % L · (48/N)² (the worst of w L³/EI
    # 25–2500), so N = 64 meets 0.05 % of L
    err48, err64 = _fig2_error_3d(fig2_reference, 48), _fig2_error_3d(fig2_reference, 64)
    assert err64 <= 5e-4 * FIG2_ROD.length
    assert 0.8 * (64 / 48) ** 2 <= err48 / err64 <= 1.2 * (64 / 48) ** 2


# --- symmetries and paths ---------------------------------------------------------------


def _random_3d_case(seed: int) -> tuple[Pose, Pose, RodParams]:
    rng = np.random.default_rng(seed)
    t0, t1 = rng.normal(size=3), rng.normal(size=3)
    chord = rng.normal(size=3)
    chord *= 0.6 * 3.0 / np.linalg.norm(chord)
    start = Pose(rng.normal(size=3), t0, 0.4)
    end = Pose(start.position + chord, t1, -1.1)
    return start, end, RodParams(3.0, 0.4, 0.3, 1.2)


def test_invariance_under_rotation_about_z_and_translation() -> None:
    start, end, rod = _random_3d_case(3)
    base = solve_segment(start, end, rod)
    assert base.success and not base.planar and base.stable
    rot, shift = rot_z(1.1), np.array([3.0, -2.0, 0.5])

    def moved(p: Pose) -> Pose:
        return Pose(rot @ p.position + shift, rot @ p.tangent, p.roll)

    other = solve_segment(moved(start), moved(end), rod)
    s = np.linspace(0, rod.length, 50)
    assert np.allclose(other.points(s), base.points(s) @ rot.T + shift, atol=1e-7)
    assert other.energy == pytest.approx(base.energy + rod.weight * rod.length * 0.5, rel=1e-9)


def test_planar_path_equals_3d_path_on_planar_data() -> None:
    opts_3d = SolverOptions(planar=False, segments=80)
    planar = solve_segment(FIG2_A, FIG2_B, FIG2_ROD)
    full = solve_segment(FIG2_A, FIG2_B, FIG2_ROD, options=opts_3d)
    assert planar.planar and not full.planar and full.success
    s = np.linspace(0, 5.0, 101)
    assert np.max(np.abs(full.points(s) - planar.points(s))) < 1e-3
    assert np.max(np.abs(full.points(s)[:, 1])) < 1e-9
    assert full.energy == pytest.approx(planar.energy, abs=2e-3)


def test_3d_solution_is_in_equilibrium_and_meets_both_clamps() -> None:
    start, end, rod = _random_3d_case(11)
    shape = solve_segment(start, end, rod)
    assert shape.success
    assert np.allclose(shape.points(rod.length)[0], end.position, atol=1e-9)
    assert np.allclose(shape.frames(0.0)[0], start.frame, atol=1e-9)
    assert np.allclose(shape.frames(rod.length)[0], end.frame, atol=1e-9)
    t = shape.tangents(np.linspace(0, rod.length, 40))
    assert np.allclose(np.linalg.norm(t, axis=1), 1.0)


def test_interior_pose_splits_a_segment_consistently() -> None:
    """Grasping at pose(s) and solving both parts reproduces the shape (domain's grasp)."""
    start, end, rod = _random_3d_case(5)
    whole = solve_segment(start, end, rod)
    s_mid = 1.2
    mid = whole.pose(s_mid)
    assert np.allclose(mid.frame, whole.frames(s_mid)[0], atol=1e-12)
    left = solve_segment(start, mid, RodParams(s_mid, 0.4, 0.3, 1.2))
    right = solve_segment(mid, end, RodParams(rod.length - s_mid, 0.4, 0.3, 1.2))
    s_l, s_r = np.linspace(0, s_mid, 20), np.linspace(0, rod.length - s_mid, 30)
    assert np.max(np.abs(left.points(s_l) - whole.points(s_l))) < 1e-2
    assert np.max(np.abs(right.points(s_r) - whole.points(s_mid + s_r))) < 1e-2


def test_warm_resolve_follows_the_branch() -> None:
    start, end, rod = _random_3d_case(7)
    cold = solve_segment(start, end, rod)
    moved = Pose(end.position + [0.03, -0.02, 0.02], end.tangent, end.roll + 0.02)
    warm = solve_segment(start, moved, rod, guess=cold)
    ref = solve_segment(start, moved, rod)
    assert warm.success and warm.warm and not ref.warm
    assert warm.iterations < ref.iterations
    s = np.linspace(0, rod.length, 30)
    assert np.max(np.abs(warm.points(s) - ref.points(s))) < 1e-6


def test_planar_warm_resolve_meets_the_moved_clamp() -> None:
    cold = solve_segment(FIG2_A, FIG2_B, FIG2_ROD)
    turned = Pose([2.75, 0.0, 1.28], [math.cos(0.05), 0, math.sin(0.05)])
    warm = solve_segment(FIG2_A, turned, FIG2_ROD, guess=cold)
    ref = solve_segment(FIG2_A, turned, FIG2_ROD)
    assert warm.planar and warm.warm and warm.success
    assert np.allclose(warm.tangents(5.0)[0], turned.tangent, atol=1e-12)
    s = np.linspace(0, 5.0, 40)
    assert np.max(np.abs(warm.points(s) - ref.points(s))) < 1e-7


def test_very_short_stiff_segment() -> None:
    rod = RodParams(0.08, 1.5, 1.1, 0.5)
    start = Pose([0, 0, 1], [1, 0, 0])
    end = Pose([0.075, 0.01, 1.005], [1, 0.2, 0.1], 0.1)
    shape = solve_segment(start, end, rod)
    assert shape.success and shape.stable
    assert np.allclose(shape.points(0.08)[0], end.position, atol=1e-10)


def test_near_taut_segment_solves() -> None:
    rod = RodParams(2.0, 0.1, 0.08, 1.0)
    shape = solve_segment(Pose([0, 0, 0], [1, 0, 0]), Pose([1.96, 0.0, 0.0], [1, 0, 0]), rod)
    assert shape.success and shape.stable
    skew = Pose([1.5, 1.2, 0.3], [0, 1, 0], 1.0)
    shape = solve_segment(Pose([0, 0, 0], [1, 0, 0]), skew, rod)
    assert shape.success


# --- hanging ends and stability ---------------------------------------------------------


def test_hanging_vertical_and_buckled_column() -> None:
    down = solve_hanging(Pose([0, 0, 2], [0, 0, -1]), RodParams(1.5, 0.3, 0.2, 1.0))
    assert np.allclose(down.points(1.5)[0], [0, 0, 0.5], atol=1e-9)
    # a heavy column buckles above w L^3 / EI = 7.837 (Greenhill); below it stands up
    light = solve_hanging(Pose([0, 0, 0], [0, 0, 1]), RodParams(1.0, 1.0, 1.0, 7.0))
    heavy = solve_hanging(Pose([0, 0, 0], [0, 0, 1]), RodParams(1.0, 1.0, 1.0, 8.5))
    assert light.stable and np.allclose(light.points(1.0)[0], [0, 0, 1], atol=1e-6)
    assert heavy.stable and heavy.points(1.0)[0, 0] > 0.1


def test_hanging_from_reversed_pose_hangs_the_other_way() -> None:
    bc = Pose([0, 0, 1], [1, 0, 0])
    rod = RodParams(1.0, 0.2, 0.15, 1.0)
    before = solve_hanging(bc.reversed(), rod)
    after = solve_hanging(bc, rod)
    assert before.points(1.0)[0, 0] < 0 < after.points(1.0)[0, 0]
    assert before.end_force.tolist() == [0.0, 0.0, 0.0]
    assert np.allclose(before.frames(0.0)[0][:, 0], bc.frame[:, 0])


@pytest.mark.parametrize(("pi_g", "stable"), [(7.7, True), (8.0, False)])
def test_stability_flag_matches_greenhill_critical_load(pi_g: float, stable: bool) -> None:
    """The straight standing column is an equilibrium; it is stable iff wL³/EI < 7.837."""
    mesh = make_mesh(80, 0.0, clamped_end=False)
    straight = np.full(mesh.s.size, np.pi / 2)
    sol = solve_planar_hanging(straight, pi_g, mesh, NewtonOptions(inertia_control=False))
    assert sol.result.converged and np.allclose(sol.theta, np.pi / 2)
    assert sol.result.stable is stable


def test_reduced_hessian_inertia_identity() -> None:
    rng = np.random.default_rng(0)
    n, m = 12, 2
    dense = np.diag(rng.uniform(-1, 3, n))
    dense += np.diag(rng.normal(size=n - 1), 1) + np.diag(rng.normal(size=n - 1), -1)
    jac = rng.normal(size=(m, n))
    band = np.zeros((2, n))
    band[0], band[1, :-1] = np.diag(dense), np.diag(dense, -1)
    null = np.linalg.svd(jac)[2][m:].T
    expected = int(np.sum(np.linalg.eigvalsh(null.T @ dense @ null) < 0))
    assert reduced_negative_count(band, jac) == expected


# --- the cache ------------------------------------------------------------------------


def test_cache_hits_across_translation_rotation_and_scale() -> None:
    cache = ShapeCache()
    start, end, rod = _random_3d_case(2)
    first = solve_segment(start, end, rod, cache=cache)
    assert cache.stats()["solves"] == 1 and cache.misses == 1
    rot, shift, k = rot_z(-0.7), np.array([1.0, 2.0, 3.0]), 1.7
    scaled = RodParams(k * rod.length, k**3 * rod.bending_stiffness, k**3 * 0.3, rod.weight)

    def moved(p: Pose) -> Pose:
        return Pose(k * rot @ p.position + shift, rot @ p.tangent, p.roll)

    again = solve_segment(moved(start), moved(end), scaled, cache=cache)
    assert cache.hits == 1 and cache.solves == 1
    s = np.linspace(0, 1, 25)
    expected = k * first.points(rod.length * s) @ rot.T + shift
    assert np.allclose(again.points(scaled.length * s), expected, atol=1e-9)
    nearby = Pose(end.position + [0.01, 0, 0], end.tangent, end.roll)
    warm = solve_segment(start, nearby, rod, cache=cache)
    assert warm.success and warm.warm and cache.warm_starts == 1 and cache.solves == 2

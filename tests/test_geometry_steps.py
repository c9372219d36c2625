"""The fused Newton steps and the compiled cold-start curve give the values of the plain
LAPACK and numpy computations they replace (issue "Speed at scale")."""

from __future__ import annotations

import numpy as np
import pytest

from geometry import compiled, guess
from geometry.banded_lapack import banded_kkt
from geometry.banded_step import banded_step_kkt
from geometry.fastcall import BufferedFunction
from geometry.mesh import make_mesh
from geometry.newton import KKTStep, NewtonOptions, newton_kkt
from geometry.planar import (
    _energy,
    _segment_parameters,
    planar_functions,
    planar_step_function,
    solve_planar_segment,
)
from geometry.planar_step import BLOCK, step_graph
from geometry.rod3d import _unit_chain, mesh_parameters, rod_functions

OPTIONS = NewtonOptions()


def _planar_problem(
    seed: int, n_segments: int = 80, interpreted: bool = False
) -> tuple[object, object, np.ndarray, np.ndarray]:
    """The two KKT solvers of one planar segment and a random iterate and multiplier (the
    fused one compiled when it is, or with ``interpreted`` the graph in CasADi's VM)."""
    n = n_segments
    mesh = make_mesh(n, 0.3)
    rng = np.random.default_rng(seed)
    theta0, theta1 = rng.uniform(-2.0, 2.0, 2)
    chord = rng.uniform(-0.5, 0.5, 2)
    pi_g = 10 ** rng.uniform(-1, 3)
    par = np.concatenate([chord, [pi_g, theta0, theta1], _segment_parameters(mesh)])
    full, _ = planar_functions(n)

    def evaluate(x: np.ndarray, lam: np.ndarray) -> tuple:
        f, g, band, c, jac = full(x, lam, par)
        return float(f[0]), g, band.reshape(2, -1), c, jac

    x = np.linspace(theta0, theta1, n + 1)[1:-1] + rng.normal(0.0, 0.5, n - 1)
    lam = rng.normal(0.0, 3.0, 2)
    step = BufferedFunction(step_graph(n)) if interpreted else planar_step_function(n)
    fused = banded_step_kkt(step, par, 2, OPTIONS.first_shift)
    return fused, banded_kkt(evaluate, OPTIONS), x, lam


def _rod_problem(seed: int) -> tuple[object, object, np.ndarray, np.ndarray]:
    """The two KKT solvers of one 3D segment (N = 8) and a random iterate."""
    fns = rod_functions(8)
    rng = np.random.default_rng(seed)
    quats = _unit_chain(np.tile([1.0, 0.0, 0.0, 0.0], (9, 1)) + rng.normal(0.0, 0.3, (9, 4)))
    chord = rng.uniform(-0.4, 0.4, 3)
    mesh = make_mesh(8, 0.0)
    par = np.concatenate(
        [quats[0], quats[-1], chord, [10 ** rng.uniform(-1, 2), 0.75, 8.0], mesh_parameters(mesh)]
    )

    def evaluate(x: np.ndarray, lam: np.ndarray) -> tuple:
        f, g, band, c, jac = fns.full(x, lam, par)
        return float(f[0]), g, band.reshape(8, -1), c, jac

    lam = rng.normal(0.0, 2.0, 3)
    fused = banded_step_kkt(fns.step, par, 3, OPTIONS.first_shift)
    return fused, banded_kkt(evaluate, OPTIONS), quats[1:-1].ravel(), lam


def _looped_planar_problem(seed: int) -> tuple[object, object, np.ndarray, np.ndarray]:
    """A planar problem on meshes whose free nodes fill the looped step's blocks exactly
    (N − 1 a multiple of ``BLOCK``), need padding, or fill less than one block."""
    sizes = (BLOCK + 1, BLOCK + 4, 2 * BLOCK + 1, 3, 23)
    return _planar_problem(seed, sizes[seed % len(sizes)], interpreted=True)


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("problem", [_planar_problem, _rod_problem, _looped_planar_problem])
def test_fused_step_equals_the_lapack_step(problem, seed: int) -> None:  # type: ignore[no-untyped-def]
    fused_solve, lapack_solve, x, lam = problem(seed)
    fused, plain = fused_solve(x, lam, 0.6), lapack_solve(x, lam, 0.6)
    assert isinstance(fused, KKTStep) and isinstance(plain, KKTStep)
    assert fused.shift == plain.shift and fused.stable == plain.stable
    scale = max(1.0, float(np.max(np.abs(plain.dx))))
    assert np.allclose(fused.dx, plain.dx, rtol=0.0, atol=1e-8 * scale)
    assert np.allclose(fused.lam_new, plain.lam_new, rtol=1e-8, atol=1e-8)
    assert fused.f == pytest.approx(plain.f, rel=1e-12)
    assert np.allclose(fused.c, plain.c, atol=1e-14)
    assert fused.c_norm == pytest.approx(plain.c_norm, rel=1e-12, abs=1e-15)
    assert fused.slope == pytest.approx(plain.slope, rel=1e-8, abs=1e-10)
    assert fused.trial is not None and plain.trial is None
    x_try, f_try, c_try, c_try_norm = fused.trial
    step = np.max(np.abs(fused.dx))
    assert np.allclose(x_try, x + fused.dx * min(1.0, 0.6 / step), atol=1e-14)
    assert c_try_norm == pytest.approx(float(np.abs(c_try).sum()), rel=1e-14)


def test_fused_and_lapack_newton_reach_the_same_equilibrium() -> None:
    mesh = make_mesh(80, 0.0)
    theta = np.linspace(0.3, -0.4, 81) + 0.8 * np.sin(np.pi * mesh.s)
    fast = solve_planar_segment(theta, np.array([0.55, -0.1]), 40.0, mesh)
    plain_options = NewtonOptions(inertia_control=False)
    plain = solve_planar_segment(theta, np.array([0.55, -0.1]), 40.0, mesh, None, plain_options)
    assert fast.result.converged and plain.result.converged
    assert np.max(np.abs(fast.theta - plain.theta)) < 1e-8
    # the fused path reports the energy it evaluated at the returned iterate
    assert fast.result.energy is not None and plain.result.energy is None
    assert fast.energy == pytest.approx(_energy(fast.theta, mesh, 40.0), rel=1e-13)


def test_newton_uses_the_trial_point_instead_of_a_merit_call() -> None:
    fused, _, x, lam = _planar_problem(3)
    merit_calls = []

    def merit(y: np.ndarray) -> tuple[float, np.ndarray]:
        merit_calls.append(y)
        raise AssertionError("a full step is judged on the solver's trial point")

    def accept_everything(y: np.ndarray, lm: np.ndarray, radius: float) -> KKTStep | str:
        out = fused(y, lm, radius)
        assert isinstance(out, KKTStep) and out.trial is not None
        # a trial that always passes the Armijo test
        return out._replace(trial=(out.trial[0], -1e300, out.trial[2] * 0.0, 0.0))

    res = newton_kkt(accept_everything, merit, x, lam, NewtonOptions(max_iter=3))
    assert not merit_calls and res.iterations == 3


def _curve_cases() -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(7)
    cases = []
    for k in range(300):
        t0, t1 = (v / np.linalg.norm(v) for v in rng.normal(size=(2, 3)))
        chord = rng.normal(size=3)
        chord *= rng.uniform(0.0, 0.999) / np.linalg.norm(chord)
        if k % 3 == 0:  # in the xz-plane, as the planar path asks
            t0, t1, chord = (v * [1, 0, 1] for v in (t0, t1, chord))
            t0, t1 = t0 / np.linalg.norm(t0), t1 / np.linalg.norm(t1)
        cases.append((t0, t1, chord))
    down = np.array([0.0, 0.0, -1.0])
    cases += [
        (down, down, 0.5 * down),
        (down, -down, np.zeros(3)),
        (np.eye(3)[0], down, 0.9 * down),
    ]
    return cases


def test_compiled_guess_curve_equals_the_numpy_iteration() -> None:
    for t0, t1, chord in _curve_cases():
        arc, deriv, excess = guess._curve_function()(t0, t1, chord)
        ref_arc, ref_deriv = guess._curve_numpy(t0, t1, chord)
        assert abs(excess[0]) <= 1e-11  # no fallback needed for any of them
        assert np.allclose(arc, ref_arc, rtol=0.0, atol=1e-10)
        assert np.allclose(deriv, ref_deriv, rtol=0.0, atol=1e-10)


def test_guess_curve_falls_back_to_numpy_where_the_compiled_steps_fall_short() -> None:
    # a chord of length 1 (taut: outside the guess's domain) leaves the fixed number of
    # Newton steps short of unit length; the numpy iteration answers instead
    t0, t1, chord = np.eye(3)[0], np.array([0.0, 0.0, -1.0]), np.array([0.0, 0.0, -1.0])
    _, _, excess = guess._curve_function()(t0, t1, chord)
    assert abs(excess[0]) > 1e-11
    arc, deriv = guess._curve(t0, t1, chord)
    ref_arc, ref_deriv = guess._curve_numpy(t0, t1, chord)
    assert np.array_equal(arc, ref_arc) and np.array_equal(deriv, ref_deriv)


def test_guess_tangents_have_unit_length_and_the_clamped_ends() -> None:
    mesh = make_mesh(48, 0.4)
    for t0, t1, chord in _curve_cases()[:60]:
        tang = guess.guess_tangents(t0, t1, chord, mesh)
        assert np.allclose(np.linalg.norm(tang, axis=1), 1.0)
        assert np.array_equal(tang[0], t0) and np.array_equal(tang[-1], t1)
        # the trapezoidal chord of the tangents is close to the requested one
        assert np.linalg.norm(mesh.b @ tang - chord) < 0.05


def test_cache_key_covers_the_modules_a_graph_is_built_from(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import geometry.planar as planar

    sources = compiled._module_sources("geometry.planar")
    assert any(s.endswith("banded_step.py") for s in sources)
    assert any(s.endswith("planar.py") for s in sources)
    fun = planar.planar_step_function(80)
    before = compiled.entry_key(fun.name, fun.parts, fun._build)
    real = compiled._source_digest

    def edited(path: str) -> bytes:
        return real(path) + (b"# edited" if path.endswith("banded_step.py") else b"")

    monkeypatch.setattr(compiled, "_source_digest", edited)
    assert compiled.entry_key(fun.name, fun.parts, fun._build) != before


def test_the_planar_step_is_a_loop_not_unrolled() -> None:
    # its generated C grows with the mesh only through loop bounds and index tables; the
    # unrolled step it replaced was 330 kB of machine code at N = 80
    import casadi as ca

    sizes = []
    for n in (40, 80):
        gen = ca.CodeGenerator("planar_step_size")
        gen.add(step_graph(n))
        sizes.append(len(gen.dump()))
    assert sizes[1] < 1.3 * sizes[0] and sizes[1] < 100_000

"""The cold start of heavy planar segments (issue 21, item 5): the layered catenary against its
closed form and the chain's end force, and the equilibria it leads to against those of the
Bézier start."""

from __future__ import annotations

import math

import numpy as np
import pytest

import geometry.catenary as catenary
from geometry import Pose, RodParams, SolverOptions, solve_segment
from geometry.canonical import canonicalize
from geometry.catenary import (
    MAX_LAYER_TURN,
    MIN_SPAN,
    _layers,
    _start_graph,
    catenary_parameter,
    catenary_start,
    layer_angles,
    scalar_catenary_start,
)
from geometry.mesh import make_mesh
from geometry.newton import NewtonOptions
from geometry.planar import solve_planar_segment
from geometry.transfer import planar_data

IN_PLANE = SolverOptions(out_of_plane=False)


@pytest.mark.parametrize(("span", "rise"), [(0.5, 0.1), (0.9, -0.3), (0.25, 0.6), (0.3, -0.9)])
def test_the_catenary_has_unit_length_and_meets_its_chord(span: float, rise: float) -> None:
    a = catenary_parameter(span, rise)
    assert 2 * a * math.sinh(span / (2 * a)) == pytest.approx(math.sqrt(1 - rise**2), abs=1e-12)
    # its tangent angles, integrated by arc length without layers (clamp angles = the chain's)
    s = np.linspace(0.0, 1.0, 20001)
    low = a * math.sinh((0.5 * span - a * math.atanh(rise)) / a)
    theta = np.arctan((s - low) / a)
    found = _layers(float(theta[0]), float(theta[-1]), span, rise, 1e3)
    assert found is not None
    th = layer_angles(s, np.zeros(s.size), found[2])[0]
    assert np.allclose(th, theta, atol=1e-12)  # no layers: the clamps are the chain's
    end = np.trapezoid(np.stack([np.cos(th), np.sin(th)], axis=1), s, axis=0)
    assert end == pytest.approx([span, rise], abs=1e-8)
    # the lowest point is where the tangent is horizontal, and it is the lowest
    z = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(s) * (np.sin(th[1:]) + np.sin(th[:-1])))])
    if 0.0 < low < 1.0:
        assert abs(s[np.argmin(z)] - low) <= 1e-4


def _random_starts(n: int, seed: int) -> list[tuple[float, float, float, float, float]]:
    """``(θ₀, θ₁, span, rise, Π)`` of any clamp angles and chords: the catenary applies to
    about a third of them."""
    rng = np.random.default_rng(seed)
    return [(*rng.uniform(-3.0, 3.0, 2), rng.uniform(0.1, 1.0), rng.uniform(-0.99, 0.99),
             10 ** rng.uniform(1.0, 4.0)) for _ in range(n)]  # fmt: skip


def test_the_compiled_start_is_the_scalar_one() -> None:
    # one compiled call (both root solves, the refit, both evaluations of the angles) gives
    # the scalar definition's start, and the same verdict where the catenary does not apply
    applied = 0
    for grading in (0.0, 0.5, 0.8):
        mesh = make_mesh(80, grading)
        for th0, th1, span, rise, pi_g in _random_starts(200, 11):
            chord = np.array([span, rise])
            fast = catenary_start(th0, th1, chord, pi_g, mesh)
            ref = scalar_catenary_start(th0, th1, chord, pi_g, mesh)
            assert (fast is None) == (ref is None)
            if fast is None or ref is None:
                continue
            applied += 1
            # to round-off: libm's atan and exp against numpy's vector ones, CasADi's hypot
            assert np.max(np.abs(fast[0] - ref[0])) <= 1e-11
            assert np.max(np.abs(fast[1] - ref[1])) <= 1e-11 * max(1.0, np.max(np.abs(ref[1])))
    assert applied >= 100


def test_a_root_the_compiled_start_does_not_converge_falls_back_to_the_scalar_path(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # one Newton step of the root converges nowhere: the flag says so and the start is
    # the scalar one (here built interpreted, not from the compile cache)
    monkeypatch.setattr(catenary, "ROOT_STEPS", 1)
    short = _start_graph(80)
    mesh = make_mesh(80, 0.5)
    th0, th1, span, rise, pi_g = 0.3, -0.2, 0.5, 0.1, 300.0
    flags = np.asarray(short(mesh.s, mesh.b, [th0, th1, span, rise, pi_g])[2]).ravel()
    assert flags.tolist() == [1.0, 0.0]  # it applies; its root has not converged

    class Short:
        def __call__(self, *args: object) -> tuple[np.ndarray, ...]:
            return tuple(np.asarray(out).ravel() for out in short(*args))

    monkeypatch.setattr(catenary, "_start_function", lambda n: Short())
    found = catenary_start(th0, th1, np.array([span, rise]), pi_g, mesh)
    ref = scalar_catenary_start(th0, th1, np.array([span, rise]), pi_g, mesh)
    assert found is not None and ref is not None
    assert np.array_equal(found[0], ref[0]) and np.array_equal(found[1], ref[1])


def test_the_catenary_multipliers_are_the_end_force_of_a_heavy_cable() -> None:
    # a very heavy cable between clamps along the chain's own end angles is the chain up to
    # O(Π^-½): the planar equilibrium's end force (its multipliers) is the catenary's
    span, rise, pi_g = 0.6, 0.2, 1e5
    a = catenary_parameter(span, rise)
    low = a * math.sinh((0.5 * span - a * math.atanh(rise)) / a)
    th0, th1 = math.atan(-low / a), math.atan((1 - low) / a)
    mesh = make_mesh(400, 0.8)
    found = catenary_start(th0, th1, np.array([span, rise]), pi_g, mesh)
    assert found is not None
    theta, lam = found
    sol = solve_planar_segment(
        theta, np.array([span, rise]), pi_g, mesh, None, NewtonOptions(step_tol=1e-10)
    )
    assert sol.result.converged and sol.result.stable
    assert sol.lam == pytest.approx(lam, rel=2e-2)
    assert np.max(np.abs(sol.theta - theta)) < 2e-2


def test_the_catenary_is_not_used_where_it_does_not_apply() -> None:
    mesh = make_mesh(80, 0.5)
    # a nearly vertical chord, and a clamp turned back against the chain
    assert catenary_start(0.0, 0.0, np.array([0.5 * MIN_SPAN, -0.9]), 300.0, mesh) is None
    a = catenary_parameter(0.5, 0.0)
    chain0 = math.atan(-0.25 / a)  # the chain's start angle (lowest point at s = ½)
    back = chain0 + 0.9 * math.pi
    assert back - chain0 > MAX_LAYER_TURN
    assert catenary_start(back, -chain0, np.array([0.5, 0.0]), 300.0, mesh) is None
    assert catenary_start(chain0 + 0.5, -chain0, np.array([0.5, 0.0]), 300.0, mesh) is not None
    # a light cable keeps the Bézier start (the catenary is no guess without the weight)
    light = RodParams(1.0, 1.0, 0.8, 50.0)  # w L³/EI = 50
    can = canonicalize(Pose([0, 0, 1], [1, 0, 0]), Pose([0.6, 0, 1], [1, 0, 0]), light)
    angles = planar_data(can)
    assert angles is not None
    assert catenary.heavy_start(can, mesh, angles) is None


def _heavy_cases(n: int, seed: int) -> list[tuple[Pose, Pose, RodParams]]:
    """Planar BCs of heavy cables (w L³/EI 100–1000, as bench/shape.py's heavy row)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        length, ei = rng.uniform(2.0, 6.0), 10 ** rng.uniform(-1.3, -0.3)
        rod = RodParams(length, ei, 0.75 * ei, 10 ** rng.uniform(2, 3) * ei / length**3)
        phi = rng.uniform(-0.6, 0.6)
        chord = rng.uniform(0.3, 0.8) * length * np.array([math.cos(phi), 0.0, math.sin(phi)])
        th0, th1 = rng.uniform(-0.8, 0.8, 2)
        start = Pose([0, 0, 2], [math.cos(th0), 0, math.sin(th0)])
        end = Pose(np.array([0, 0, 2]) + chord, [math.cos(th1), 0, math.sin(th1)])
        out.append((start, end, rod))
    return out


def test_heavy_cold_solves_from_the_catenary_reach_the_bezier_equilibrium(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    cases = _heavy_cases(24, 3)
    new = [solve_segment(*case, options=IN_PLANE) for case in cases]
    monkeypatch.setattr(catenary, "HEAVY_GRAVITY_NUMBER", math.inf)
    old = [solve_segment(*case, options=IN_PLANE) for case in cases]
    same = 0
    for (_, _, rod), a, b in zip(cases, new, old, strict=True):
        assert a.success and a.stable and b.success and b.stable
        s = np.linspace(0.0, rod.length, 101)
        if np.max(np.abs(a.points(s) - b.points(s))) <= 1e-5 * rod.length:
            same += 1
        else:  # another equilibrium (1 of these 24): a lower-energy one
            assert a.energy < b.energy
    assert same >= 0.9 * len(cases)
    assert np.median([a.iterations for a in new]) < np.median([b.iterations for b in old])

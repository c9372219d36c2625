"""The planar segment's plain Newton iterations in one compiled call are the Python loop's
iterations, bit for bit (issue 21, item 5)."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest

from geometry import newton, planar, planar_newton
from geometry.fastcall import BufferedFunction
from geometry.mesh import make_mesh
from geometry.newton import NewtonOptions, NewtonResult
from geometry.planar import PlanarSolution, solve_planar_segment


def _problems(count: int, seed: int, n_segments: int) -> list[tuple]:
    """Random planar segments (Π from 0.1 to 1000, chord up to 0.9 L) and starts: the
    straight interpolation of the end angles, disturbed (a disturbed start needs shifts and
    backtracking: the iterations the fused call hands back)."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        mesh = make_mesh(n_segments, rng.uniform(0.0, 0.5))
        ratio, heading = rng.uniform(0.1, 0.9), rng.uniform(-math.pi, math.pi)
        chord = ratio * np.array([math.cos(heading), math.sin(heading)])
        th0, th1 = rng.uniform(-math.pi, math.pi, 2)
        theta = np.linspace(th0, th1, n_segments + 1)
        theta[1:-1] += rng.normal(0.0, 0.6 if k % 2 else 0.05, n_segments - 1)
        out.append((theta, chord, 10 ** rng.uniform(-1, 3), mesh))
    return out


def _same(a: PlanarSolution, b: PlanarSolution) -> bool:
    ra, rb = a.result, b.result
    # bytes: the sign of a zero counts too
    return (
        a.theta.tobytes() == b.theta.tobytes()
        and a.lam.tobytes() == b.lam.tobytes()
        and np.float64(a.energy).tobytes() == np.float64(b.energy).tobytes()
        and (ra.converged, ra.stable, ra.iterations, ra.message)
        == (rb.converged, rb.stable, rb.iterations, rb.message)
    )


def _python_loop(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(planar, "plain_iterations", lambda *args: None)


def _counting(monkeypatch: pytest.MonkeyPatch, counts: Counter) -> None:
    """Count the fused calls' outcomes and the iterations run in Python."""
    fused = planar_newton.plain_iterations

    def counted(*args):  # type: ignore[no-untyped-def]
        run = fused(*args)

        def call(state, done):  # type: ignore[no-untyped-def]
            out = run(state, done)
            counts["converged" if isinstance(out, NewtonResult) else "handed back"] += 1
            return out

        return call

    python_iteration = newton._iteration

    def iteration(*args, **kwargs):  # type: ignore[no-untyped-def]
        counts["python"] += 1
        return python_iteration(*args, **kwargs)

    monkeypatch.setattr(planar, "plain_iterations", counted)
    monkeypatch.setattr(newton, "_iteration", iteration)


@pytest.mark.parametrize("max_iter", [60, 1, 2, 3, 13])
def test_the_fused_iterations_are_the_python_loop_bit_for_bit(
    monkeypatch: pytest.MonkeyPatch, max_iter: int
) -> None:
    options = NewtonOptions(max_iter=max_iter)
    problems = _problems(40, 21 + max_iter, 80)
    counts: Counter = Counter()
    with monkeypatch.context() as m:
        _counting(m, counts)
        fused = [solve_planar_segment(*p, options=options) for p in problems]
    with monkeypatch.context() as m:
        _python_loop(m)
        loop = [solve_planar_segment(*p, options=options) for p in problems]
    assert all(_same(a, b) for a, b in zip(fused, loop, strict=True))
    results = Counter(s.result.message for s in fused)
    if max_iter == 60:
        # both paths ran: converged inside the call, and iterations handed back to Python
        assert counts["converged"] >= 10 and counts["handed back"] >= 10 and counts["python"] >= 10
        assert results["converged"] >= 12
    else:
        assert results["iteration limit"] >= 10  # the limit inside the call is the loop's


def test_the_interpreted_fused_iterations_are_the_python_loop(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Without a compiler the graph runs in CasADi's VM: the same iterations (its
    ``Switch`` evaluates one branch, as the generated code does)."""
    fused = BufferedFunction(planar_newton.newton_graph(16))
    problems = _problems(12, 5, 16)
    with monkeypatch.context() as m:
        m.setattr(planar_newton, "newton_function", lambda n: fused)
        vm = [solve_planar_segment(*p) for p in problems]
    with monkeypatch.context() as m:
        _python_loop(m)
        loop = [solve_planar_segment(*p) for p in problems]
    assert all(_same(a, b) for a, b in zip(vm, loop, strict=True))
    assert sum(s.result.converged for s in vm) >= 8


@pytest.mark.parametrize("limit", [60, 5])
def test_the_fused_call_stops_at_its_iteration_count_or_the_limit(limit: int) -> None:
    """From an equilibrium with no step final (a step_tol of −1) every step is plain: one
    call runs :data:`ITERATIONS` iterations, or up to the iteration limit, and is still
    RUNNING."""
    mesh = make_mesh(80, 0.0)
    theta = np.linspace(0.3, -0.3, 81)
    sol = solve_planar_segment(theta, np.array([0.7, -0.2]), 5.0, mesh)
    assert sol.result.converged and sol.result.stable
    par = np.concatenate([[0.7, -0.2, 5.0, 0.3, -0.3], planar._segment_parameters(mesh)])
    state = np.concatenate([[0.0, 0.0, 1.0, 0.6, 0.0], sol.lam, sol.theta[1:-1]])
    fused = planar_newton.newton_function(80)
    (out,) = fused(state, par, np.array([limit, -1.0, 1e9]))
    assert out[planar_newton.STATUS] == planar_newton.Status.RUNNING
    assert out[planar_newton.DONE] == min(limit, planar_newton.ITERATIONS)
    assert np.all(np.isfinite(out))

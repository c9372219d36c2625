"""The cold solve of a heavy planar segment in one call is the usual path's, bit for bit
(issue 21, item 5)."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

import geometry.canonical_solve as canonical_solve
from geometry import Pose, RodParams, Shape, SolverOptions, catenary, heavy_cold, solve_segment
from geometry.fastcall import BufferedFunction

IN_PLANE = SolverOptions(out_of_plane=False)


def _cases(n: int, seed: int) -> list[tuple[Pose, Pose, RodParams]]:
    """Planar BCs, w L³/EI log-uniform in 30–3000 (light ones take the Bézier start, some
    heavy ones leave their plane or start where the catenary does not apply), chords of
    0.1–0.9 L in any direction of a vertical plane."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        length, ei = rng.uniform(1.0, 6.0), 10 ** rng.uniform(-1.3, 0.0)
        rod = RodParams(length, ei, 0.75 * ei, 10 ** rng.uniform(1.5, 3.5) * ei / length**3)
        heading, phi = rng.uniform(-math.pi, math.pi), rng.uniform(-1.2, 1.2)
        e = np.array([math.cos(heading), math.sin(heading), 0.0])
        chord = rng.uniform(0.1, 0.9) * length * (math.cos(phi) * e + [0, 0, math.sin(phi)])
        th0, th1 = rng.uniform(-1.2, 1.2, 2)
        p0 = rng.uniform(-2, 2, 3)
        start = Pose(p0, math.cos(th0) * e + [0, 0, math.sin(th0)])
        end = Pose(p0 + chord, math.cos(th1) * e + [0, 0, math.sin(th1)])
        out.append((start, end, rod))
    return out


def _facts(shape: Shape) -> tuple:
    s = np.linspace(0.0, shape.rod.length, 41)
    points = shape.points(s).tobytes() if shape.success else b""
    verdict = (shape.success, shape.stable, shape.planar, shape.iterations, shape.message)
    return verdict, float(shape.energy).hex(), shape.end_force.tobytes(), points


def _counted(monkeypatch: pytest.MonkeyPatch) -> list[bool]:
    """Whether each call of the one-call solve gave the answer (else the usual path ran)."""
    taken: list[bool] = []
    one_call = heavy_cold.cold_heavy

    def counted(*args):  # type: ignore[no-untyped-def]
        out = one_call(*args)
        taken.append(out is not None)
        return out

    monkeypatch.setattr(canonical_solve, "cold_heavy", counted)
    return taken


@pytest.mark.parametrize("options", [SolverOptions(), IN_PLANE], ids=["default", "in-plane"])
def test_the_one_call_cold_heavy_solve_is_the_usual_path_bit_for_bit(
    monkeypatch: pytest.MonkeyPatch, options: SolverOptions
) -> None:
    cases = _cases(60, 4)
    taken = _counted(monkeypatch)
    fast = [solve_segment(*case, options=options) for case in cases]
    monkeypatch.setattr(canonical_solve, "cold_heavy", lambda *args: None)
    usual = [solve_segment(*case, options=options) for case in cases]
    assert [_facts(a) for a in fast] == [_facts(b) for b in usual]
    # both ways ran: the one call, and the usual path after it returned None
    assert sum(taken) >= 20 and len(taken) - sum(taken) >= 10


def test_the_interpreted_one_call_is_the_usual_path(monkeypatch: pytest.MonkeyPatch) -> None:
    """In CasADi's VM (no compiler) on a mesh of 16 segments: the same answers."""
    options = SolverOptions(planar_segments=16)
    vm = BufferedFunction(heavy_cold.cold_graph(16))
    cases = _cases(16, 9)
    with monkeypatch.context() as m:
        m.setattr(heavy_cold, "cold_function", lambda n: vm)
        taken = _counted(m)
        fast = [solve_segment(*case, options=options) for case in cases]
    with monkeypatch.context() as m:
        m.setattr(canonical_solve, "cold_heavy", lambda *args: None)
        usual = [solve_segment(*case, options=options) for case in cases]
    assert [_facts(a) for a in fast] == [_facts(b) for b in usual]
    assert sum(taken) >= 8 and sum(a.success for a in fast) >= 12


def test_the_graph_remainder_is_math_remainder() -> None:
    """``fmod`` and one exact correction give ``math.remainder`` bit for bit; a tie is
    flagged (not decided in the graph)."""
    x = ca.MX.sym("x")
    rem, exact = heavy_cold._remainder(x, 2.0 * math.pi)
    fun = ca.Function("rem", [x], [rem, exact])
    rng = np.random.default_rng(3)
    values = [*rng.uniform(-40.0, 40.0, 2000), *(k * math.pi for k in range(-9, 10)), 0.0, -0.0]
    values += [math.nextafter(math.pi, 0.0), math.nextafter(-math.pi, 0.0), 1e-300]
    for v in values:
        r, ok = (float(out) for out in fun(v))
        if ok:  # as hex: the sign of a zero counts too
            assert r.hex() == math.remainder(v, 2.0 * math.pi).hex(), v
    ties = [math.pi, -math.pi, 3.0 * math.pi]
    assert not any(float(fun(v)[1]) for v in ties if abs(math.fmod(v, 2 * math.pi)) == math.pi)


def test_where_the_catenary_root_has_not_converged_the_usual_path_runs(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A root of one Newton step converges nowhere: the one call gives no answer, and the
    usual path answers, its start from the scalar catenary (both graphs built with that
    root, run in CasADi's VM)."""
    options = SolverOptions(planar_segments=16)
    cases = _cases(8, 12)
    monkeypatch.setattr(catenary, "ROOT_STEPS", 1)
    vm = BufferedFunction(heavy_cold.cold_graph(16))
    start = BufferedFunction(catenary._start_graph(16))
    monkeypatch.setattr(heavy_cold, "cold_function", lambda n: vm)
    monkeypatch.setattr(catenary, "_start_function", lambda n: start)
    scalar = []
    reference = catenary.scalar_catenary_start

    def counted(*args):  # type: ignore[no-untyped-def]
        scalar.append(1)
        return reference(*args)

    monkeypatch.setattr(catenary, "scalar_catenary_start", counted)
    with monkeypatch.context() as m:
        m.setattr(canonical_solve, "cold_heavy", lambda *args: None)
        usual = [solve_segment(*case, options=options) for case in cases]
    from_scalar = len(scalar)
    taken = _counted(monkeypatch)
    fast = [solve_segment(*case, options=options) for case in cases]
    assert taken and not any(taken)
    assert from_scalar >= 3 and len(scalar) == 2 * from_scalar
    assert [_facts(a) for a in fast] == [_facts(b) for b in usual]

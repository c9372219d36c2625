"""Every shape the solvers call a success meets its boundary conditions (issue 21, item 1).

The BCs are checked in the world: the shape's end node and its frame against the requested
end pose, its first node and frame against the start, to ``BC_TOLERANCE`` (units of L and
rad, :mod:`geometry.bcs`), whatever path produced the shape.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import geometry.solve as solve_module
from geometry import (
    Pose,
    RodParams,
    Shape,
    ShapeCache,
    ShapeReason,
    SolverOptions,
    solve_hanging,
    solve_segment,
)
from geometry.bcs import BC_TOLERANCE, frame_angle

WORLD_SLACK = 1e-12
"""Round-off of placing canonical nodes in the world [m per m of coordinate]."""


def bc_errors(shape: Shape, start: Pose, end: Pose | None) -> tuple[float, float]:
    """(position miss / L, frame miss [rad]) of ``shape`` against the requested poses."""
    length = shape.rod.length
    pos = np.linalg.norm(shape.node_positions[0] - start.position)
    frame = frame_angle(shape.node_quaternions[0], start.quaternion)
    if end is not None:
        pos = max(pos, float(np.linalg.norm(shape.node_positions[-1] - end.position)))
        frame = max(frame, frame_angle(shape.node_quaternions[-1], end.quaternion))
    scale = max(1.0, float(np.max(np.abs(start.position))))
    return float(pos) / length - WORLD_SLACK * scale / length, frame


def unit(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def random_bcs(rng: np.random.Generator) -> tuple[Pose, Pose, RodParams]:
    rod = RodParams(rng.uniform(1.0, 5.0), 0.5, 0.4, rng.uniform(0.2, 2.0))
    start = Pose(rng.uniform(-1, 1, 3), unit(rng), rng.uniform(-3, 3))
    chord = rng.uniform(0.2, 0.9) * rod.length * unit(rng)
    return start, Pose(start.position + chord, unit(rng), rng.uniform(-3, 3)), rod


def test_ipopt_fallback_imposes_the_end_position() -> None:
    # max_iter=2: Newton gives up, IPOPT takes over (it used to run without the bounds of
    # the end constraints and report their violation as "converged (IPOPT)")
    opts = SolverOptions(segments=16, max_iter=2, planar=False)
    rng = np.random.default_rng(5)
    for _ in range(4):
        start, end, rod = random_bcs(rng)
        shape = solve_segment(start, end, rod, options=opts)
        assert shape.success, shape.message
        assert "IPOPT" in shape.message
        pos, frame = bc_errors(shape, start, end)
        assert pos <= BC_TOLERANCE and frame <= BC_TOLERANCE


@pytest.mark.slow
def test_ipopt_fallback_meets_the_bcs_on_default_mesh() -> None:
    opts = SolverOptions(max_iter=2, planar=False)
    rng = np.random.default_rng(5)
    for _ in range(12):
        start, end, rod = random_bcs(rng)
        shape = solve_segment(start, end, rod, options=opts)
        if shape.success:
            pos, frame = bc_errors(shape, start, end)
            assert pos <= BC_TOLERANCE and frame <= BC_TOLERANCE
        else:
            assert shape.reason in (ShapeReason.DID_NOT_CONVERGE, ShapeReason.BCS_NOT_MET)


def _shifted(sol: object) -> object:
    """A converged canonical solution that misses its BCs (a broken solver): planar angles
    tilted by up to 0.01 rad, or a 3D end frame replaced by another."""
    assert hasattr(sol, "quats")
    quats, positions = sol.quats.copy(), sol.positions
    if sol.theta is not None:
        return replace(sol, theta=sol.theta + 0.01 * np.linspace(0.0, 1.0, sol.theta.size))
    quats[-1] = [0.5, 0.5, 0.5, 0.5]
    return replace(sol, nodes=lambda: (quats, positions))


def test_a_converged_shape_that_misses_its_bcs_is_a_failure(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    start, end = Pose([0, 0, 0], [1, 0, 0]), Pose([1.0, 0.3, -0.2], [0, 1, 0], 0.4)
    rod = RodParams(2.0, 0.5, 0.4, 1.0)
    good = solve_segment(start, end, rod)
    assert good.success
    real = solve_module._solve_canonical_segment
    broken = lambda *a: _shifted(real(*a))  # noqa: E731
    monkeypatch.setattr(solve_module, "_solve_canonical_segment", broken)
    bad = solve_segment(start, end, rod)
    assert not bad.success and bad.reason is ShapeReason.BCS_NOT_MET
    assert "end frame" in bad.message


def test_a_planar_shape_that_misses_its_end_is_a_failure(monkeypatch: pytest.MonkeyPatch) -> None:
    start, end = Pose([0, 0, 0], [1, 0, 0]), Pose([1.2, 0, -0.3], [1, 0, 0])
    rod = RodParams(2.0, 0.5, 0.4, 1.0)
    real = solve_module._solve_canonical_segment
    monkeypatch.setattr(solve_module, "_solve_canonical_segment", lambda *a: _shifted(real(*a)))
    bad = solve_segment(start, end, rod)
    assert not bad.success and bad.reason is ShapeReason.BCS_NOT_MET


def test_a_cache_hit_is_checked_against_the_request() -> None:
    start, end = Pose([0, 0, 0], [1, 0, 0]), Pose([1.0, 0.3, -0.2], [0, 1, 0], 0.4)
    rod = RodParams(2.0, 0.5, 0.4, 1.0)
    cache = ShapeCache()
    first = solve_segment(start, end, rod, cache=cache)
    assert first.success
    # corrupt the stored solution: the next identical request is a hit on a wrong shape
    (entry_key,) = list(cache._memo)
    entry = cache._memo[entry_key]
    object.__setattr__(entry, "solution", _shifted(entry.solution))
    hit = solve_segment(start, end, rod, cache=cache)
    assert cache.hits == 1
    assert not hit.success and hit.reason is ShapeReason.BCS_NOT_MET


def test_a_hanging_shape_is_checked(monkeypatch: pytest.MonkeyPatch) -> None:
    start, rod = Pose([0, 0, 1], [1, 0, 0]), RodParams(2.0, 0.5, 0.4, 1.0)
    assert solve_hanging(start, rod).success
    real = solve_module._solve_canonical_hanging
    monkeypatch.setattr(solve_module, "_solve_canonical_hanging", lambda *a: _shifted(real(*a)))
    bad = solve_hanging(start, rod)
    assert not bad.success and bad.reason is ShapeReason.BCS_NOT_MET


angles = st.floats(-math.pi, math.pi)
planar_case = st.tuples(
    st.floats(1.0, 6.0),  # L
    st.floats(0.05, 2.0),  # EI
    st.floats(0.1, 3.0),  # w
    st.floats(0.1, 0.95),  # chord / L
    angles,  # heading
    st.floats(-1.5, 1.5),  # chord elevation
    angles,  # start tangent angle in the plane
    angles,  # end tangent angle
)


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(planar_case, st.integers(0, 2**32 - 1), st.booleans())
def test_every_successful_shape_meets_its_bcs(
    case: tuple[float, ...], seed: int, planar: bool
) -> None:
    length, ei, w, ratio, heading, elev, th0, th1 = case
    rod = RodParams(length, ei, 0.75 * ei, w)
    rng = np.random.default_rng(seed)
    e = np.array([math.cos(heading), math.sin(heading), 0.0])
    up = np.array([0.0, 0.0, 1.0])
    if planar:
        chord = ratio * length * (math.cos(elev) * e + math.sin(elev) * up)
        t0, t1 = math.cos(th0) * e + math.sin(th0) * up, math.cos(th1) * e + math.sin(th1) * up
        start = Pose(rng.uniform(-2, 2, 3), t0, 0.0 if math.cos(th0) > 0 else math.pi)
        end = Pose(start.position + chord, t1, 0.0 if math.cos(th1) > 0 else math.pi)
    else:
        start = Pose(rng.uniform(-2, 2, 3), unit(rng), float(rng.uniform(-3, 3)))
        end = Pose(start.position + ratio * length * unit(rng), unit(rng), th1)
    cache = ShapeCache()
    cold = solve_segment(start, end, rod, cache=cache)
    moved = Pose(end.position + 0.01 * length * unit(rng), end.tangent, end.roll)
    shapes = [(cold, end)]
    if np.linalg.norm(moved.position - start.position) < 0.97 * length:
        shapes.append((solve_segment(start, moved, rod, cold if cold.success else None), moved))
    shapes.append((solve_segment(start, end, rod, cache=cache), end))  # a hit
    for shape, target in shapes:
        if shape.success:
            pos, frame = bc_errors(shape, start, target)
            assert pos <= BC_TOLERANCE and frame <= BC_TOLERANCE, shape
        else:
            assert shape.reason is not ShapeReason.NONE
    hanging = solve_hanging(start, rod)
    if hanging.success:
        pos, frame = bc_errors(hanging, start, None)
        assert pos <= BC_TOLERANCE and frame <= BC_TOLERANCE

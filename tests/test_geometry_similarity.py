"""The similarity law of SPEC §1: the corrected one holds, the paper's printed recipe not.

docs/similarity.md has the derivation. The paper's Fig. 2 steps: a cable of L = 5 m and
k1 = 0.5 (eq. 11, so EI = 2 k1 / L = 0.2 N·m² and W_g = w = 1 N/m) between
C(0) = [0.2, 0.3, 0] and C(1) = [2.7, 1.3, 0] is said to equal, scaled by 5 and translated,
the L = 1 m cable with k1' = k1/L³ = 0.004 and the same W_g between [0, 0] and [0.5, 0.2].
"""

from __future__ import annotations

import numpy as np
import pytest

from geometry import Pose, RodParams, SolverOptions, solve_segment
from geometry.pontryagin import solve_eq12

L = 5.0
K1 = 0.5
W_G = 1.0
S = np.linspace(0.0, 1.0, 401)
TIGHT = SolverOptions(tolerance=1e-10)


def _eq12(length: float, k1: float, end: list[float]) -> np.ndarray:
    """Positions (401, 2) of eq. (12) from the origin to ``end`` with horizontal tangents."""
    rod = RodParams(length, 2 * k1 / length, k1 / length, W_G)
    guess_shape = solve_segment(
        Pose([0, 0, 0], [1, 0, 0]), Pose([end[0], 0, end[1]], [1, 0, 0]), rod
    )
    grid = np.linspace(0, 1, 201)
    pts, tan = guess_shape.points(length * grid), guess_shape.tangents(length * grid)
    guess = np.vstack([pts[:, 0], pts[:, 2], np.unwrap(np.arctan2(tan[:, 2], tan[:, 0]))])
    res = solve_eq12(np.zeros(2), 0.0, np.array(end), 0.0, length, k1, W_G, guess, 201, 1e-9)
    assert res.success, res.message
    return res.points(S)


def test_corrected_law_holds_to_solver_precision() -> None:
    """Same Π = wL³/EI and GJ/EI, poses scaled by L: similar shapes (energy model)."""
    big = RodParams(L, 0.2, 0.15, 1.0)
    for k in (0.2, 1.0 / 3.0, 2.5):
        small = RodParams(k * L, 0.2 * k**3, 0.15 * k**3, 1.0)
        assert small.gravity_number == pytest.approx(big.gravity_number)
        a, b = Pose([0.2, 0.0, 0.3], [1, 0, 0]), Pose([2.7, 0.0, 1.3], [1, 0, 0])
        sa = Pose(k * a.position, a.tangent)
        sb = Pose(k * b.position, b.tangent)
        ref = solve_segment(a, b, big, options=TIGHT)
        sim = solve_segment(sa, sb, small, options=TIGHT)
        diff = sim.points(small.length * S) / k - ref.points(L * S)
        assert np.max(np.abs(diff)) < 1e-9
        # energies scale as EI/L with heights from the start
        e_ref = ref.energy - big.weight * big.length * a.position[2]
        e_sim = sim.energy - small.weight * small.length * sa.position[2]
        assert e_sim == pytest.approx(e_ref * k**2, rel=1e-9)


def test_corrected_law_holds_for_eq12_with_invariant_wg_l4_over_k1() -> None:
    """For the paper's eq. (11)/(12) the invariant is W_g·L⁴/k1: k1' = k1·(L'/L)⁴."""
    direct = _eq12(L, K1, [2.5, 1.0])
    scaled = 5.0 * _eq12(1.0, K1 / 5.0**4, [0.5, 0.2])
    assert np.max(np.linalg.norm(scaled - direct, axis=1)) < 1e-5


def test_paper_recipe_k1_over_l_cubed_does_not_hold() -> None:
    """k1' = k1·L'³/L³ = 0.004 with the same W_g (the printed property 3) misses."""
    direct = _eq12(L, K1, [2.5, 1.0])
    recipe = 5.0 * _eq12(1.0, K1 / 5.0**3, [0.5, 0.2])
    miss = np.max(np.linalg.norm(recipe - direct, axis=1))
    assert miss > 0.1  # about 17 cm (SPEC §1)
    assert direct[:, 1].min() + 0.3 == pytest.approx(-1.116, abs=2e-3)

"""The paper's Pontryagin boundary-value problem (its eq. 12): a planar reference solver.

Shah & Shah write the planar shape as the optimal-control problem eq. (11) on ``s ∈ [0, 1]``
with cost ``k1 u²/L² + L W_g y`` and state ``(x, y, θ)``; Pontryagin's principle turns it
into the two-point BVP eq. (12) for ``(x, y, θ, p1, p2, p3)``:

    x' = L cos θ,  y' = L sin θ,  θ' = −L² p3 / (2 k1),
    p1' = 0,       p2' = −L W_g,  p3' = L (p1 sin θ − p2 cos θ).

(The paper's ``y`` is our ``z``.) With ``k1 = EI·L/2`` and ``W_g = w`` this is the physical
energy of docs/format.md. Solved here with ``scipy.integrate.solve_bvp``; used as an independent
reference in tests and as the comparison in ``bench/shape.py``. Not used by the planners.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_bvp

from geometry.rotations import Array


@dataclass(frozen=True, slots=True, eq=False)
class PontryaginResult:
    """``s`` ``(M,)`` on [0, 1]; ``state`` ``(6, M)`` rows x, z, θ, p1, p2, p3;
    ``success``/``message`` from ``solve_bvp``; ``sol`` its continuous interpolant."""

    s: Array
    state: Array
    success: bool
    message: str
    sol: object

    def points(self, s: Array) -> Array:
        """In-plane positions ``(n, 2)`` (horizontal, z) at ``s`` in [0, 1] (fraction of L)."""
        return np.asarray(self.sol(np.asarray(s)))[:2].T  # type: ignore[operator]


def eq12_rhs(length: float, k1: float, w_g: float) -> object:
    """Right-hand side ``f(s, y) -> (6, M)`` of eq. (12)."""

    def rhs(_s: Array, y: Array) -> Array:
        x_, z_, th, p1, p2, p3 = y
        return np.vstack(
            [
                length * np.cos(th),
                length * np.sin(th),
                -(length**2) * p3 / (2.0 * k1),
                np.zeros_like(p1),
                -length * w_g * np.ones_like(p2),
                length * (p1 * np.sin(th) - p2 * np.cos(th)),
            ]
        )

    return rhs


def solve_eq12(
    start: Array,
    theta0: float,
    end: Array,
    theta1: float,
    length: float,
    k1: float,
    w_g: float,
    guess: Array | None = None,
    nodes: int = 101,
    tol: float = 1e-6,
    max_nodes: int = 100_000,
) -> PontryaginResult:
    """Solve eq. (12) between in-plane points ``start``/``end`` ``(2,)`` [m] with tangent
    angles ``theta0``/``theta1`` [rad].

    ``guess`` ``(3, nodes)`` initial ``(x, z, θ)`` on a uniform grid of ``s`` (default: the
    straight chord with linearly varying angle); co-states start at zero. Failure is reported
    in ``success``.
    """
    s = np.linspace(0.0, 1.0, nodes)
    y0 = np.zeros((6, nodes))
    if guess is None:
        y0[0] = start[0] + s * (end[0] - start[0])
        y0[1] = start[1] + s * (end[1] - start[1])
        y0[2] = theta0 + s * (theta1 - theta0)
    else:
        y0[:3] = guess

    def bc(ya: Array, yb: Array) -> Array:
        return np.array(
            [ya[0] - start[0], ya[1] - start[1], ya[2] - theta0,
             yb[0] - end[0], yb[1] - end[1], yb[2] - theta1]
        )  # fmt: skip

    res = solve_bvp(eq12_rhs(length, k1, w_g), bc, s, y0, tol=tol, max_nodes=max_nodes)
    return PontryaginResult(res.x, res.y, bool(res.success), str(res.message), res.sol)

"""The result of a shape solve: an equilibrium cable shape and how it was obtained."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from geometry.pose import Pose, RodParams
from geometry.rotations import Array, frames_from_quats, roll_of_frames, tangents_from_quats

REASONS = ("", "taut", "no equilibrium", "did not converge")


@dataclass(frozen=True, slots=True, eq=False)
class Shape:
    """Equilibrium shape of a cable segment (clamped–clamped) or hanging end (clamped–free).

    The discrete solution lives at nodes ``nodes`` ``(N+1,)`` [m of arc length from
    ``start``], with positions ``node_positions`` ``(N+1, 3)`` [m] and material frames
    ``node_quaternions`` ``(N+1, 4)``. Between nodes, positions are the cubic Hermite
    interpolant of node positions and tangents (C¹), frames the normalised linear
    interpolation of quaternions.

    ``success`` is False with ``reason`` in ``'taut' | 'no equilibrium' | 'did not
    converge'`` and a human ``message`` when there is no usable equilibrium; the arrays then
    hold the last iterate (or a straight line for a taut request). ``energy`` [J] is the
    energy of SPEC §1 with the height measured from z = 0; ``stable`` says whether the
    equilibrium is a strict local minimum (reduced Hessian positive definite; for a planar
    solution, against perturbations in its plane), ``None`` if not determined. ``end`` is the
    requested end pose of a segment, the computed one of a hanging end. ``end_force`` ``(3,)``
    [N] is the force the segment exerts on its end support (the Lagrange multiplier of the
    end position; zero for a hanging end); warm starts reuse it.
    """

    rod: RodParams
    start: Pose
    end: Pose
    nodes: Array
    node_positions: Array
    node_quaternions: Array
    success: bool
    reason: str = ""
    message: str = ""
    energy: float = float("nan")
    stable: bool | None = None
    solve_time_s: float = 0.0
    iterations: int = 0
    warm: bool = False
    planar: bool = False
    hanging: bool = False
    end_force: Array = field(default_factory=lambda: np.zeros(3))
    node_tangents: Array = field(init=False, repr=False)

    def __post_init__(self) -> None:
        for arr in (self.nodes, self.node_positions, self.node_quaternions, self.end_force):
            arr.setflags(write=False)
        tang = tangents_from_quats(self.node_quaternions)
        tang.setflags(write=False)
        object.__setattr__(self, "node_tangents", tang)

    def _locate(self, s: object) -> tuple[Array, Array, Array]:
        arr = np.atleast_1d(np.asarray(s, dtype=float))
        if arr.ndim != 1:
            raise ValueError(f"s must be a scalar or a 1-D array, got shape {arr.shape}")
        length = self.rod.length
        tol = 1e-9 * length
        if not np.all(np.isfinite(arr)) or np.any(arr < -tol) or np.any(arr > length + tol):
            raise ValueError(f"s must lie in [0, {length}], got {arr.min()}..{arr.max()}")
        arr = np.clip(arr, 0.0, length)
        idx = np.clip(np.searchsorted(self.nodes, arr, side="right") - 1, 0, self.nodes.size - 2)
        h = self.nodes[idx + 1] - self.nodes[idx]
        return idx, (arr - self.nodes[idx]) / h, h

    def points(self, s: object) -> Array:
        """Positions ``(n, 3)`` [m] at arc lengths ``s`` (scalar or ``(n,)``) in [0, L]."""
        idx, u, h = self._locate(s)
        u2, u3 = u * u, u * u * u
        h00, h10 = 2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u
        h01, h11 = -2 * u3 + 3 * u2, u3 - u2
        x, t = self.node_positions, self.node_tangents
        return (
            h00[:, None] * x[idx]
            + (h10 * h)[:, None] * t[idx]
            + h01[:, None] * x[idx + 1]
            + (h11 * h)[:, None] * t[idx + 1]
        )

    def quaternions(self, s: object) -> Array:
        """Unit quaternions ``(n, 4)`` of the material frame at arc lengths ``s``."""
        idx, u, _ = self._locate(s)
        q = self.node_quaternions
        out = (1 - u)[:, None] * q[idx] + u[:, None] * q[idx + 1]
        return out / np.linalg.norm(out, axis=1, keepdims=True)

    def tangents(self, s: object) -> Array:
        """Unit tangents ``(n, 3)`` at arc lengths ``s`` (scalar or ``(n,)``) in [0, L]."""
        return tangents_from_quats(self.quaternions(s))

    def frames(self, s: object) -> Array:
        """Material frames ``(n, 3, 3)`` (columns d1, d2, t) at arc lengths ``s``."""
        return frames_from_quats(self.quaternions(s))

    def pose(self, s: float) -> Pose:
        """Pose of the cross-section at arc length ``s`` [m], in the :class:`Pose` convention.

        The roll is the number that reproduces this material frame; it jumps by π where the
        tangent passes through the vertical, because its reference does (SPEC §1)."""
        frame = self.frames(s)[0]
        return Pose(self.points(s)[0], frame[:, 2], float(roll_of_frames(frame)))

    @property
    def max_curvature(self) -> float:
        """Largest node-to-node curvature [1/m] of the discrete solution."""
        dots = np.clip(np.sum(self.node_tangents[1:] * self.node_tangents[:-1], axis=1), -1, 1)
        return float(np.max(np.arccos(dots) / np.diff(self.nodes)))

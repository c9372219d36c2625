"""The result of a shape solve: an equilibrium cable shape and how it was obtained."""

from __future__ import annotations

import enum
from collections.abc import Callable
from typing import Any

import numpy as np
import numpy.typing as npt

from geometry.arguments import numeric_array, real_number
from geometry.pose import Pose, RodParams
from geometry.rotations import Array, frames_from_quats, roll_of_frames, tangents_from_quats


class ShapeReason(enum.StrEnum):
    """Why a solve has no usable equilibrium (``Shape.reason``); ``NONE`` on success.

    ``TAUT`` is a physical verdict (the chord is too long for the arc); ``NO_EQUILIBRIUM``,
    ``DID_NOT_CONVERGE`` and ``BCS_NOT_MET`` are numerical failures (parameters beyond the
    solver's range; Newton and IPOPT gave up; a solver reported convergence to a shape that
    misses its boundary conditions by more than ``geometry.bcs.BC_TOLERANCE``). Branch on
    these members, never on ``Shape.message``.
    """

    NONE = ""
    TAUT = "taut"
    NO_EQUILIBRIUM = "no equilibrium"
    DID_NOT_CONVERGE = "did not converge"
    BCS_NOT_MET = "boundary conditions not met"


NodeSource = Callable[[], tuple[Array, Array]]
"""``() -> (node_positions (N+1, 3), node_quaternions (N+1, 4))``, evaluated on first use."""

_DEFAULTS: dict[str, Any] = {
    "reason": ShapeReason.NONE,
    "message": "",
    "energy": float("nan"),
    "stable": None,
    "solve_time_s": 0.0,
    "iterations": 0,
    "warm": False,
    "planar": False,
    "hanging": False,
}


class Shape:
    """Equilibrium shape of a cable segment (clamped–clamped) or hanging end (clamped–free).

    The discrete solution lives at nodes ``nodes`` ``(N+1,)`` [m of arc length from
    ``start``], with positions ``node_positions`` ``(N+1, 3)`` [m] and material frames
    ``node_quaternions`` ``(N+1, 4)``. Between nodes, positions are the cubic Hermite
    interpolant of node positions and tangents (C¹), frames the normalised linear
    interpolation of quaternions.

    ``success`` is False with ``reason`` a :class:`ShapeReason` (taut, no equilibrium, did
    not converge) and a human ``message`` when there is no usable equilibrium; the arrays then
    hold the last iterate (or a straight line for a taut request). ``energy`` [J] is the
    energy of docs/format.md with the height measured from z = 0; ``stable`` says whether the
    equilibrium is a strict local minimum (reduced Hessian positive definite; in 3D, for a
    planar segment too unless ``SolverOptions(out_of_plane=False)``; a hanging end: in its
    plane), ``None`` if not determined. ``end`` is the
    requested end pose of a segment, the computed one of a hanging end. ``end_force`` ``(3,)``
    [N] is the force the segment exerts on its end support (the Lagrange multiplier of the
    end position; zero for a hanging end); warm starts reuse it.

    Immutable. The node arrays (read-only) are computed on first use: a solve that is only
    asked for ``success`` or ``energy`` does not pay for them. The solver builds shapes with
    a ``source`` callable instead of the arrays; the values are the same either way. A shape
    pickles (with its node arrays and the canonical solution it warm-starts from); shapes
    compare by identity.
    """

    __slots__ = (
        "rod",
        "start",
        "end",
        "nodes",
        "success",
        "reason",
        "message",
        "energy",
        "stable",
        "solve_time_s",
        "iterations",
        "warm",
        "planar",
        "hanging",
        "end_force",
        "_source",
        "_positions",
        "_quats",
        "_tangents",
        "_canonical",
    )

    rod: RodParams
    start: Pose
    end: Pose
    nodes: Array
    success: bool
    reason: ShapeReason
    message: str
    energy: float
    stable: bool | None
    solve_time_s: float
    iterations: int
    warm: bool
    planar: bool
    hanging: bool
    end_force: Array
    _source: NodeSource | None
    _positions: Array | None
    _quats: Array | None
    _tangents: Array | None
    _canonical: object

    def __init__(
        self,
        rod: RodParams,
        start: Pose,
        end: Pose,
        nodes: Array,
        node_positions: Array | None = None,
        node_quaternions: Array | None = None,
        success: bool = False,
        *,
        source: NodeSource | None = None,
        canonical: object = None,
        end_force: Array | None = None,
        **scalars: Any,
    ) -> None:
        if (node_positions is None or node_quaternions is None) and source is None:
            raise ValueError("Shape needs node_positions and node_quaternions, or a source")
        unknown = set(scalars) - set(_DEFAULTS)
        if unknown:
            raise TypeError(f"unexpected Shape arguments: {sorted(unknown)}")
        put = object.__setattr__
        put(self, "rod", rod)
        put(self, "start", start)
        put(self, "end", end)
        put(self, "nodes", _frozen(nodes))
        put(self, "success", success)
        for name, default in _DEFAULTS.items():
            put(self, name, scalars.get(name, default))
        put(self, "reason", ShapeReason(self.reason))
        put(self, "end_force", _frozen(np.zeros(3) if end_force is None else end_force))
        put(self, "_source", source)
        put(self, "_positions", None if node_positions is None else _frozen(node_positions))
        put(self, "_quats", None if node_quaternions is None else _frozen(node_quaternions))
        put(self, "_tangents", None)
        put(self, "_canonical", canonical)

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"Shape is immutable (cannot set {name!r})")

    def __getstate__(self) -> dict[str, Any]:
        # the lazy source is a closure: pickle the node arrays it computes instead
        self._materialise()
        state = {name: getattr(self, name) for name in Shape.__slots__}
        state["_source"] = None
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        for name, value in state.items():
            if isinstance(value, np.ndarray):
                value = _frozen(value)
            object.__setattr__(self, name, value)

    def __repr__(self) -> str:
        state = "ok" if self.success else self.reason
        return (
            f"Shape({state}, L={self.rod.length:.6g}, nodes={self.nodes.size}, "
            f"energy={self.energy:.6g}, stable={self.stable}, planar={self.planar})"
        )

    def replaced(self, **changes: Any) -> Shape:
        """A copy with some scalar attributes changed (``warm``, ``solve_time_s``, …);
        the node arrays (computed or not yet) are shared."""
        out = object.__new__(Shape)
        for name in Shape.__slots__:
            object.__setattr__(out, name, getattr(self, name))
        for name, value in changes.items():
            if name not in _DEFAULTS:
                raise TypeError(f"cannot replace Shape attribute {name!r}")
            object.__setattr__(out, name, value)
        return out

    def _materialise(self) -> None:
        if self._positions is None or self._quats is None:
            assert self._source is not None
            positions, quats = self._source()
            object.__setattr__(self, "_quats", _frozen(quats))
            object.__setattr__(self, "_positions", _frozen(positions))

    @property
    def node_positions(self) -> Array:
        """Node positions ``(N+1, 3)`` [m]."""
        if self._positions is None:
            self._materialise()
        assert self._positions is not None
        return self._positions

    @property
    def node_quaternions(self) -> Array:
        """Unit quaternions ``(N+1, 4)`` of the node material frames."""
        if self._quats is None:
            self._materialise()
        assert self._quats is not None
        return self._quats

    @property
    def node_tangents(self) -> Array:
        """Unit tangents ``(N+1, 3)`` at the nodes."""
        if self._tangents is None:
            object.__setattr__(
                self, "_tangents", _frozen(tangents_from_quats(self.node_quaternions))
            )
        assert self._tangents is not None
        return self._tangents

    def _locate(self, s: object) -> tuple[npt.NDArray[np.intp], Array, Array]:
        raw = numeric_array(s, "s must be a number or a 1-D array of numbers")
        arr = np.atleast_1d(raw.astype(float, copy=False))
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
        """Positions ``(n, 3)`` [m] at arc lengths ``s`` (scalar or ``(n,)``) in [0, L].

        Like every query by arc length: a non-number raises ``ArgumentTypeError`` (a
        ``TypeError``, also a ``ValueError``), another shape or a value outside [0, L]
        ``ValueError``."""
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
        tangent passes through the vertical, because its reference does (docs/format.md)."""
        s = real_number(s, "s")
        frame = self.frames(s)[0]
        return Pose(self.points(s)[0], frame[:, 2], float(roll_of_frames(frame)))

    @property
    def max_curvature(self) -> float:
        """Largest node-to-node curvature [1/m] of the discrete solution."""
        t = self.node_tangents
        dots = np.clip(np.sum(t[1:] * t[:-1], axis=1), -1, 1)
        return float(np.max(np.arccos(dots) / np.diff(self.nodes)))


def _frozen(arr: Array) -> Array:
    arr.setflags(write=False)
    return arr

"""Boundary poses and rod parameters (docs/format.md)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from geometry.arguments import numeric_array, real_number
from geometry.rotations import Array, frame_from_tangent_roll, quat_from_frame

MAX_PARAMETER = 1e6
"""Largest rod parameter (length [m], stiffnesses [N·m²], weight [N/m]): the problem
loader's bound on every number, so that w·L³ and the like stay far from overflow."""

MAX_COORDINATE = 1e9
"""Largest |coordinate| [m] of a :class:`Pose` position. File inputs stay within 1e6 m (the
loader's bound) and every computed cable point within 2e6 m of the origin; 1e9 leaves room
while differences and squared distances stay finite."""

MIN_TANGENT = 1e-12
"""A tangent shorter than this is taken as zero (its direction would be round-off)."""


def _vector(value: object, name: str) -> tuple[float, float, float]:
    """The 3 components of ``value`` (shape ``(3,)``) as finite floats; ArgumentTypeError
    for non-numbers, ValueError for another shape or a non-finite component."""
    raw = numeric_array(value, f"{name} must be 3 numbers")
    if raw.shape != (3,):
        raise ValueError(f"{name} must have shape (3,), got shape {raw.shape}")
    # scalar arithmetic: on 3 numbers it is several times faster than numpy reductions
    x, y, z = (float(v) for v in raw.tolist())
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        raise ValueError(f"{name} must be finite, got {[x, y, z]}")
    return x, y, z


def _unit(x: float, y: float, z: float) -> Array:
    """The unit vector along ``(x, y, z)`` (finite), without overflow: a huge vector is
    scaled down first. ValueError when it is shorter than :data:`MIN_TANGENT`."""
    norm = math.hypot(x, y, z)
    if norm < MIN_TANGENT:
        raise ValueError(f"tangent must be non-zero (length >= {MIN_TANGENT:g}), got {norm:g}")
    if not math.isfinite(norm):  # |t| overflows: scale by the largest component first
        big = max(abs(x), abs(y), abs(z))
        x, y, z = x / big, y / big, z / big
        norm = math.hypot(x, y, z)
    return np.array((x / norm, y / norm, z / norm))


@dataclass(frozen=True, slots=True, eq=False)
class Pose:
    """Position [m] and material frame of a cable cross-section (docs/format.md).

    ``position`` and ``tangent`` are 3 numbers each (any sequence or array of shape
    ``(3,)``); ``tangent`` is normalised on construction and may have any finite length of at
    least :data:`MIN_TANGENT` (``[1e200, 0, 0]`` is +x); ``roll`` [rad] is the angle of the
    director ``d1`` about the tangent, measured from the projection of +z onto the plane
    normal to the tangent (from +x when the tangent is vertical). A non-number raises
    :class:`~geometry.arguments.ArgumentTypeError` (a ``TypeError``, also a ``ValueError``);
    another shape, a zero or non-finite tangent, a position with NaN, ±inf or a coordinate
    beyond :data:`MAX_COORDINATE`, or a non-finite roll raise ``ValueError``; each message
    names the argument. Immutable (the arrays are read-only), hashable, and pickles.
    """

    position: Array
    tangent: Array
    roll: float = 0.0
    _frame: Array = field(init=False, repr=False, compare=False)
    _quat: Array = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        x, y, z = _vector(self.position, "position")
        if max(abs(x), abs(y), abs(z)) > MAX_COORDINATE:
            raise ValueError(f"position must lie within ±{MAX_COORDINATE:g} m, got {[x, y, z]}")
        position = np.array((x, y, z))
        tangent = _unit(*_vector(self.tangent, "tangent"))
        roll = real_number(self.roll, "roll")
        frame = frame_from_tangent_roll(tangent, roll)
        self._set(position, tangent, roll, frame, quat_from_frame(frame))

    def _set(self, position: Array, tangent: Array, roll: float, frame: Array, quat: Array) -> None:
        for name, value in (("position", position), ("tangent", tangent), ("_frame", frame)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        quat.setflags(write=False)
        object.__setattr__(self, "_quat", quat)
        object.__setattr__(self, "roll", roll)

    def __getstate__(self) -> tuple[Array, Array, float, Array, Array]:
        return self.position, self.tangent, self.roll, self._frame, self._quat

    def __setstate__(self, state: tuple[Array, Array, float, Array, Array]) -> None:
        self._set(*state)  # unpickled arrays come writeable: _set freezes them again

    @property
    def frame(self) -> Array:
        """Rotation matrix ``(3, 3)`` with columns ``d1, d2, t``."""
        return self._frame

    @property
    def quaternion(self) -> Array:
        """Unit quaternion ``(4,)`` ``(w, x, y, z)`` of :attr:`frame`."""
        return self._quat

    def reversed(self) -> Pose:
        """The same point and material frame seen with tangent ``-t``.

        The frame ``(d1, d2, t)`` becomes ``(d1, -d2, -t)``: ``d1`` is kept and the roll
        changes sign, since both tangents share one roll reference.
        """
        return Pose(self.position, -self.tangent, -self.roll)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Pose):
            return NotImplemented
        return (
            bool(np.array_equal(self.position, other.position))
            and bool(np.array_equal(self.tangent, other.tangent))
            and self.roll == other.roll
        )

    def __hash__(self) -> int:
        return hash((self.position.tobytes(), self.tangent.tobytes(), self.roll))

    def __repr__(self) -> str:
        p = ", ".join(f"{v:.6g}" for v in self.position)
        t = ", ".join(f"{v:.6g}" for v in self.tangent)
        return f"Pose(position=[{p}], tangent=[{t}], roll={self.roll:.6g})"


@dataclass(frozen=True, slots=True)
class RodParams:
    """Physical constants of a cable (docs/format.md).

    length ``L`` [m], bending stiffness ``EI`` [N·m²] and torsional stiffness ``GJ`` [N·m²]
    in ``(0, MAX_PARAMETER]``, weight per unit length ``w`` [N/m] in ``[0, MAX_PARAMETER]``
    (:data:`MAX_PARAMETER` = 1e6, the problem loader's bound). A bool, string or other
    non-number raises :class:`~geometry.arguments.ArgumentTypeError` (a ``TypeError``, also a
    ``ValueError``), NaN, ±inf or a value out of range ``ValueError``; each names the field.
    A tiny positive stiffness is accepted: the solvers report the resulting Π = w·L³/EI
    beyond their range as a failure (:mod:`geometry.solve`).
    """

    length: float
    bending_stiffness: float
    torsional_stiffness: float
    weight: float

    def __post_init__(self) -> None:
        for name in ("length", "bending_stiffness", "torsional_stiffness", "weight"):
            value = real_number(getattr(self, name), name)
            if name == "weight" and value < 0:
                raise ValueError(f"weight must be >= 0, got {value}")
            if name != "weight" and value <= 0:
                raise ValueError(f"{name} must be > 0, got {value}")
            if value > MAX_PARAMETER:
                raise ValueError(f"{name} must be <= {MAX_PARAMETER:g}, got {value:g}")
            object.__setattr__(self, name, value)

    @property
    def gravity_number(self) -> float:
        """Π = w·L³/EI, the similarity invariant of gravity against bending (docs/format.md); +inf
        when the quotient overflows (a stiffness of a few 1e-324)."""
        return self.weight * self.length**3 / self.bending_stiffness

    @property
    def torsion_ratio(self) -> float:
        """GJ/EI, the similarity invariant of twist against bending (+inf on overflow)."""
        return self.torsional_stiffness / self.bending_stiffness

"""Boundary poses and rod parameters (SPEC §1)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from geometry.rotations import Array, frame_from_tangent_roll, quat_from_frame


def _finite_vector(value: object, name: str) -> Array:
    try:
        arr = np.array(value, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a sequence of 3 numbers, got {value!r}") from exc
    if arr.shape != (3,):
        raise ValueError(f"{name} must have 3 components, got {arr.size}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    return arr


@dataclass(frozen=True, slots=True, eq=False)
class Pose:
    """Position [m] and material frame of a cable cross-section (SPEC §1).

    ``tangent`` is normalised on construction; ``roll`` [rad] is the angle of the director
    ``d1`` about the tangent, measured from the projection of +z onto the plane normal to the
    tangent (from +x when the tangent is vertical). A zero or non-finite tangent, a position
    with NaN or a non-finite roll raise ``ValueError`` naming the argument.
    """

    position: Array
    tangent: Array
    roll: float = 0.0
    _frame: Array = field(init=False, repr=False, compare=False)
    _quat: Array = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        position = _finite_vector(self.position, "position")
        tangent = _finite_vector(self.tangent, "tangent")
        norm = float(np.linalg.norm(tangent))
        if norm < 1e-12:
            raise ValueError("tangent must be non-zero")
        try:
            roll = float(self.roll)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"roll must be a number, got {self.roll!r}") from exc
        if not math.isfinite(roll):
            raise ValueError(f"roll must be finite, got {roll}")
        tangent = tangent / norm
        position.setflags(write=False)
        tangent.setflags(write=False)
        frame = frame_from_tangent_roll(tangent, roll)
        frame.setflags(write=False)
        object.__setattr__(self, "position", position)
        object.__setattr__(self, "tangent", tangent)
        object.__setattr__(self, "roll", roll)
        object.__setattr__(self, "_frame", frame)
        quat = quat_from_frame(frame)
        quat.setflags(write=False)
        object.__setattr__(self, "_quat", quat)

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
    """Physical constants of a cable (SPEC §1).

    length ``L`` [m] > 0, bending stiffness ``EI`` [N·m²] > 0, torsional stiffness ``GJ``
    [N·m²] > 0, weight per unit length ``w`` [N/m] >= 0. Violations raise ``ValueError``
    naming the field.
    """

    length: float
    bending_stiffness: float
    torsional_stiffness: float
    weight: float

    def __post_init__(self) -> None:
        for name in ("length", "bending_stiffness", "torsional_stiffness", "weight"):
            raw = getattr(self, name)
            try:
                value = float(raw)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"{name} must be a number, got {raw!r}") from exc
            if not math.isfinite(value):
                raise ValueError(f"{name} must be finite, got {value}")
            if name == "weight" and value < 0:
                raise ValueError(f"weight must be >= 0, got {value}")
            if name != "weight" and value <= 0:
                raise ValueError(f"{name} must be > 0, got {value}")
            object.__setattr__(self, name, value)

    @property
    def gravity_number(self) -> float:
        """Π = w·L³/EI, the similarity invariant of gravity against bending (SPEC §1)."""
        return self.weight * self.length**3 / self.bending_stiffness

    @property
    def torsion_ratio(self) -> float:
        """GJ/EI, the similarity invariant of twist against bending."""
        return self.torsional_stiffness / self.bending_stiffness

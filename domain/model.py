"""The problem model of docs/format.md (paper §III-A) as frozen, slotted dataclasses.

Every object here is immutable data; nothing in this module computes shapes. Arc lengths are
in metres from the cable's start, stiffnesses in N·m², weights in N/m.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from geometry import Pose, RodParams


@dataclass(frozen=True, slots=True)
class Tolerances:
    """Thresholds of docs/format.md.

    ``taut_ratio``: a segment is taut when chord ≥ taut_ratio · arc length.
    ``interlink_margin``: an interlink is satisfied iff distance < length − margin [m].
    ``grip_to_reference``: the largest |s_grip − s_ref| a clamp action accepts [m].
    """

    taut_ratio: float = 0.98
    interlink_margin: float = 0.0
    grip_to_reference: float = 0.05


@dataclass(frozen=True, slots=True)
class Clamp:
    """A clamping location on the support structure (paper eq. 2)."""

    id: str
    pose: Pose


@dataclass(frozen=True, slots=True)
class GripPoint:
    """A point where a manipulator may grasp the cable (paper eq. 4)."""

    id: str
    s: float


@dataclass(frozen=True, slots=True)
class ReferencePoint:
    """A point of the cable that must be clamped to ``clamp`` (paper eq. 3)."""

    id: str
    s: float
    clamp: str


@dataclass(frozen=True, slots=True)
class Support:
    """A permanent fixture holding the cable at arc length ``s`` from the initial state on."""

    s: float
    pose: Pose


@dataclass(frozen=True, slots=True)
class Cable:
    """A deformable linear object with its grip points, reference points and supports.

    The tuples are sorted by arc length.
    """

    id: str
    length: float
    bending_stiffness: float
    torsional_stiffness: float
    weight: float
    grip_points: tuple[GripPoint, ...]
    reference_points: tuple[ReferencePoint, ...]
    supports: tuple[Support, ...]

    def rod(self, length: float | None = None) -> RodParams:
        """The rod parameters of this cable, for the whole cable or a piece of ``length`` m."""
        return RodParams(
            length=self.length if length is None else length,
            bending_stiffness=self.bending_stiffness,
            torsional_stiffness=self.torsional_stiffness,
            weight=self.weight,
        )

    def grip(self, grip_id: str) -> GripPoint:
        """The grip point with id ``grip_id``; KeyError if the cable has none."""
        for g in self.grip_points:
            if g.id == grip_id:
                return g
        raise KeyError(grip_id)

    def reference(self, ref_id: str) -> ReferencePoint:
        """The reference point with id ``ref_id``; KeyError if the cable has none."""
        for r in self.reference_points:
            if r.id == ref_id:
                return r
        raise KeyError(ref_id)


@dataclass(frozen=True, slots=True)
class Reach:
    """A manipulator's workspace: the ball of ``radius`` m around ``center``."""

    center: tuple[float, float, float]
    radius: float

    def contains(self, position: np.ndarray, tol: float = 1e-9) -> bool:
        """True when ``position`` (3,) lies in the ball."""
        return bool(
            np.linalg.norm(np.asarray(position) - np.asarray(self.center)) <= self.radius + tol
        )


@dataclass(frozen=True, slots=True)
class Manipulator:
    """A robot manipulator (paper eq. 5), free at ``pose`` in the initial state.

    ``reach`` is None for an unlimited workspace.
    """

    id: str
    pose: Pose
    reach: Reach | None = None

    def can_reach(self, position: np.ndarray) -> bool:
        """True when ``position`` (3,) is within the manipulator's workspace."""
        return self.reach is None or self.reach.contains(position)


@dataclass(frozen=True, slots=True)
class InterlinkEnd:
    """One end of an interlink: cable ``cable`` at arc length ``s``."""

    cable: str
    s: float


@dataclass(frozen=True, slots=True)
class Interlink:
    """A fragile, load-free link of ``length`` m between two cable points (paper eq. 6)."""

    id: str
    ends: tuple[InterlinkEnd, InterlinkEnd]
    length: float

    def other(self, cable_id: str) -> InterlinkEnd:
        """The end that is not on ``cable_id`` (the second end if both are)."""
        return self.ends[1] if self.ends[0].cable == cable_id else self.ends[0]

    def end_on(self, cable_id: str) -> InterlinkEnd:
        """The end on ``cable_id`` (the first end if both are)."""
        return self.ends[0] if self.ends[0].cable == cable_id else self.ends[1]


@dataclass(frozen=True, slots=True)
class GoalItem:
    """A reference point that must be clamped at the end of a plan."""

    cable: str
    reference: str


ParameterValue = bool | int | float | str | tuple[float, ...]


@dataclass(frozen=True, slots=True)
class Metadata:
    """Where a problem comes from and what is known about it (the file's ``metadata``).

    ``family`` is the generator family (or a provenance tag), ``seed`` its seed (None when
    hand-made), ``parameters`` the drawn parameters as sorted (name, value) pairs (a list of
    numbers becomes a tuple, so the whole stays hashable), ``expected`` 'feasible',
    'infeasible' or None (unknown) and ``reason`` why. Planners and the validator ignore it.
    """

    family: str
    seed: int | None = None
    parameters: tuple[tuple[str, ParameterValue], ...] = ()
    expected: str | None = None
    reason: str | None = None

    @classmethod
    def from_data(cls, data: Mapping[str, Any]) -> Metadata:
        """The metadata of a plain mapping as the schema checked it (``MetadataIn``
        dumped): ``family``, optional ``seed``, ``parameters``, ``expected``, ``reason``.

        Raises KeyError without ``family``; values are taken as they are.
        """
        params: Mapping[str, Any] = data.get("parameters") or {}
        pairs = tuple(
            sorted(
                (str(k), tuple(v) if isinstance(v, list | tuple) else v) for k, v in params.items()
            )
        )
        seed, expected, reason = data.get("seed"), data.get("expected"), data.get("reason")
        return cls(
            family=str(data["family"]),
            seed=None if seed is None else int(seed),
            parameters=pairs,
            expected=None if expected is None else str(expected),
            reason=None if reason is None else str(reason),
        )

    def parameter(self, name: str) -> ParameterValue:
        """The value of parameter ``name``; KeyError if it was not recorded."""
        for key, value in self.parameters:
            if key == name:
                return value
        raise KeyError(name)

    def to_data(self) -> dict[str, object]:
        """The file form: a mapping with ``parameters`` as a mapping, tuples as lists."""
        return {
            "family": self.family,
            "seed": self.seed,
            "parameters": {k: list(v) if isinstance(v, tuple) else v for k, v in self.parameters},
            "expected": self.expected,
            "reason": self.reason,
        }


@dataclass(frozen=True, slots=True)
class CableUncertainty:
    """Relative tolerances (±, a fraction of the nominal value, in [0, 1)) of a cable's
    ``bending_stiffness``, ``torsional_stiffness`` and ``weight``: the true value lies in
    nominal · (1 ± tolerance)."""

    bending_stiffness: float = 0.0
    torsional_stiffness: float = 0.0
    weight: float = 0.0

    @property
    def nominal(self) -> bool:
        """True when every tolerance is 0."""
        return not (self.bending_stiffness or self.torsional_stiffness or self.weight)


@dataclass(frozen=True, slots=True)
class Uncertainty:
    """What is not known exactly (the file's ``uncertainty`` block, docs/format.md).

    ``cables``: the relative tolerances of every cable; ``per_cable``: (cable id, its own
    tolerances) pairs, in file order, that replace them for that cable. Absolute
    tolerances [m] (±): ``interlink_length`` on every interlink's length,
    ``clamp_position`` on each coordinate of every clamp's position, ``grip_position`` on
    the arc length at which a grip point is taken. Robust validation and planning read it;
    the validator and the planners proper ignore it (a plan is checked at the nominal
    values).
    """

    cables: CableUncertainty = field(default_factory=CableUncertainty)
    per_cable: tuple[tuple[str, CableUncertainty], ...] = ()
    interlink_length: float = 0.0
    clamp_position: float = 0.0
    grip_position: float = 0.0

    def of(self, cable_id: str) -> CableUncertainty:
        """The relative tolerances of cable ``cable_id``."""
        for key, value in self.per_cable:
            if key == cable_id:
                return value
        return self.cables


@dataclass(frozen=True, slots=True)
class Lookup:
    """The id indexes of one :class:`Problem`, built once with it.

    One namespace holds every id of a problem file (docs/format.md); a problem built in code
    may repeat one, and then the first in file order wins, as a scan would find it.
    """

    cables: Mapping[str, Cable]
    clamps: Mapping[str, Clamp]
    manipulators: Mapping[str, Manipulator]
    interlinks: Mapping[str, Interlink]
    references: Mapping[str, tuple[Cable, ReferencePoint]]
    grips: Mapping[str, tuple[Cable, GripPoint]]
    clamp_owners: Mapping[str, tuple[Cable, ReferencePoint]]
    links_of: Mapping[str, tuple[Interlink, ...]]

    @classmethod
    def of(
        cls,
        cables: tuple[Cable, ...],
        clamps: tuple[Clamp, ...],
        manipulators: tuple[Manipulator, ...],
        interlinks: tuple[Interlink, ...],
    ) -> Lookup:
        references: dict[str, tuple[Cable, ReferencePoint]] = {}
        grips: dict[str, tuple[Cable, GripPoint]] = {}
        owners: dict[str, tuple[Cable, ReferencePoint]] = {}
        links: dict[str, list[Interlink]] = {c.id: [] for c in cables}
        for c in cables:
            for r in c.reference_points:
                references.setdefault(r.id, (c, r))
                owners.setdefault(r.clamp, (c, r))
            for g in c.grip_points:
                grips.setdefault(g.id, (c, g))
        for link in interlinks:
            for cable_id in dict.fromkeys(e.cable for e in link.ends):
                links.setdefault(cable_id, []).append(link)
        return cls(
            cables=_first(cables),
            clamps=_first(clamps),
            manipulators=_first(manipulators),
            interlinks=_first(interlinks),
            references=references,
            grips=grips,
            clamp_owners=owners,
            links_of={c: tuple(v) for c, v in links.items()},
        )


def _first(items: tuple[Any, ...]) -> dict[str, Any]:
    """id → the first item with that id."""
    out: dict[str, Any] = {}
    for item in items:
        out.setdefault(item.id, item)
    return out


@dataclass(frozen=True, slots=True)
class Problem:
    """A complete installation problem (docs/format.md).

    ``source`` is the file the problem was read from ('' when built in code); it only serves
    error messages. ``metadata`` is the file's provenance record, None when it has none.
    ``uncertainty`` is the file's :class:`Uncertainty` block, None when it has none
    (nominal values only). ``lookup`` holds the id indexes the accessors answer from
    (:class:`Lookup`), built when the problem is.
    """

    name: str
    tolerances: Tolerances
    clamps: tuple[Clamp, ...]
    cables: tuple[Cable, ...]
    manipulators: tuple[Manipulator, ...]
    interlinks: tuple[Interlink, ...]
    goal: tuple[GoalItem, ...]
    metadata: Metadata | None = None
    source: str = field(default="", compare=False)
    uncertainty: Uncertainty | None = None
    lookup: Lookup = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        index = Lookup.of(self.cables, self.clamps, self.manipulators, self.interlinks)
        object.__setattr__(self, "lookup", index)

    def cable(self, cable_id: str) -> Cable:
        """The cable ``cable_id``; KeyError if absent."""
        return self.lookup.cables[cable_id]

    def clamp(self, clamp_id: str) -> Clamp:
        """The clamp ``clamp_id``; KeyError if absent."""
        return self.lookup.clamps[clamp_id]

    def manipulator(self, manipulator_id: str) -> Manipulator:
        """The manipulator ``manipulator_id``; KeyError if absent."""
        return self.lookup.manipulators[manipulator_id]

    def interlink(self, interlink_id: str) -> Interlink:
        """The interlink ``interlink_id``; KeyError if absent."""
        return self.lookup.interlinks[interlink_id]

    def interlinks_of(self, cable_id: str) -> tuple[Interlink, ...]:
        """The interlinks with at least one end on ``cable_id``, in file order."""
        return self.lookup.links_of.get(cable_id, ())

    def reference_owner(self, ref_id: str) -> tuple[Cable, ReferencePoint]:
        """The cable and reference point with id ``ref_id``; KeyError if absent."""
        return self.lookup.references[ref_id]

    def grip_owner(self, grip_id: str) -> tuple[Cable, GripPoint]:
        """The cable and grip point with id ``grip_id``; KeyError if absent."""
        return self.lookup.grips[grip_id]

    def clamp_owner(self, clamp_id: str) -> tuple[Cable, ReferencePoint]:
        """The cable and the reference point that ``clamp_id`` is meant for; KeyError if none."""
        return self.lookup.clamp_owners[clamp_id]

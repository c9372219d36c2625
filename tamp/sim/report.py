"""What a simulated plan found: statuses, events and the per-set table (docs/simulation.md).

Outcomes carry enums; code branches on them, never on message text. A report pickles and
turns into JSON data with :meth:`SimReport.to_data`.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Any


class SimStatus(enum.StrEnum):
    """The sim's verdict on a plan: by the validator's rules on the simulated cables."""

    VALID = "valid"
    INVALID = "invalid"


class EventKind(enum.StrEnum):
    """Why a set fails in the sim (``SimEvent.kind``).

    ``INTERLINK``: distance ≥ length − margin at some moment; ``TAUT``: a piece's chord ≥
    taut_ratio × arc at some moment; ``SNAP_THROUGH``: a kinetic-energy spike after settling
    began, or a cable midpoint jumping by more than ``SimOptions.snap_fraction`` × L in one
    step; ``UNSETTLED``: kinetic energy still above the threshold after
    ``SimOptions.settle_max`` s; ``DIVERGED``: the integrator produced NaN; ``PLAN``: a
    violation of the plan itself the validator found (precondition, goal, holding, reach:
    none depends on the cables' physics), which no simulation can change, copied so that
    the sim's verdict stands alone.
    """

    INTERLINK = "interlink"
    TAUT = "taut"
    SNAP_THROUGH = "snap_through"
    UNSETTLED = "unsettled"
    DIVERGED = "diverged"
    PLAN = "plan"


GEOMETRIC = frozenset({EventKind.INTERLINK, EventKind.TAUT})
"""The event kinds the validator's geometric violations ('interlink', 'taut') correspond to."""


@dataclass(frozen=True, slots=True)
class SimEvent:
    """One thing that went wrong: ``step`` is the set index (−1 initial, None end of plan),
    ``time`` [s] of simulated time when it was first seen, ``values`` the numbers."""

    kind: EventKind
    step: int | None
    ids: tuple[str, ...]
    message: str
    time: float = 0.0
    values: dict[str, float] = field(default_factory=dict)

    def to_data(self) -> dict[str, Any]:
        return {
            "kind": str(self.kind),
            "step": self.step,
            "ids": list(self.ids),
            "message": self.message,
            "time": round(self.time, 4),
            "values": {k: round(v, 6) for k, v in self.values.items()},
        }


@dataclass(frozen=True, slots=True)
class LinkRow:
    """One interlink in one set: distances over limit (limit = length − margin)."""

    id: str
    limit: float
    max_distance: float
    """the largest distance [m] over the set (motion and settling)"""
    max_time: float
    """when it happened [s of simulated time]"""
    end_distance: float
    """after settling"""
    validator_distance: float
    """the validator's distance at the end of the set"""

    @property
    def max_ratio(self) -> float:
        return self.max_distance / self.limit


@dataclass(frozen=True, slots=True)
class CableRow:
    """One cable in one set: the largest chord/arc of its pieces, and the centreline gap."""

    id: str
    max_chord_ratio: float
    end_chord_ratio: float
    validator_chord_ratio: float
    centreline_diff: float
    """largest |sim − project| [m] over the element centres after settling"""


@dataclass(frozen=True, slots=True)
class SetRow:
    """One action set (index −1: the initial state, settled from the project's shape)."""

    index: int
    label: str
    motion_time: float
    settle_time: float
    settled: bool
    wall_s: float
    cpu_s: float
    """process CPU time of the set [s]: what the set costs whatever the machine's load"""
    links: tuple[LinkRow, ...]
    cables: tuple[CableRow, ...]
    events: tuple[SimEvent, ...]
    validator_ok: bool
    """no geometric violation of the validator in this set"""

    @property
    def ok(self) -> bool:
        return not self.events

    def to_data(self) -> dict[str, Any]:
        return {
            "set": self.index,
            "label": self.label,
            "ok": self.ok,
            "validator_ok": self.validator_ok,
            "motion_time": round(self.motion_time, 4),
            "settle_time": round(self.settle_time, 4),
            "settled": self.settled,
            "wall_s": round(self.wall_s, 3),
            "cpu_s": round(self.cpu_s, 3),
            "interlinks": [
                {
                    "id": r.id,
                    "limit": r.limit,
                    "max_distance": round(r.max_distance, 6),
                    "max_ratio": round(r.max_ratio, 6),
                    "max_time": round(r.max_time, 4),
                    "end_distance": round(r.end_distance, 6),
                    "validator_distance": round(r.validator_distance, 6),
                }
                for r in self.links
            ],
            "cables": [
                {
                    "id": c.id,
                    "max_chord_ratio": round(c.max_chord_ratio, 6),
                    "end_chord_ratio": round(c.end_chord_ratio, 6),
                    "validator_chord_ratio": round(c.validator_chord_ratio, 6),
                    "centreline_diff": round(c.centreline_diff, 6),
                }
                for c in self.cables
            ],
            "events": [e.to_data() for e in self.events],
        }


@dataclass(frozen=True, slots=True)
class Trace:
    """Time series for the plot: ``time`` [s], interlink id → distance / limit."""

    time: tuple[float, ...]
    ratios: dict[str, tuple[float, ...]]
    set_starts: tuple[float, ...]


@dataclass(frozen=True, slots=True)
class SimReport:
    """The sim's verdict on a plan, its per-set table and the validator's verdict beside it."""

    problem: str
    status: SimStatus
    validator_valid: bool
    sets: tuple[SetRow, ...]
    events: tuple[SimEvent, ...]
    trace: Trace = field(repr=False, compare=False)
    settings: dict[str, Any] = field(default_factory=dict)
    wall_s: float = 0.0

    @property
    def valid(self) -> bool:
        return self.status is SimStatus.VALID

    @property
    def agrees(self) -> bool:
        """The sim and the validator give the same verdict."""
        return self.valid == self.validator_valid

    def first_event(self, kind: EventKind) -> SimEvent | None:
        return next((e for e in self.events if e.kind is kind), None)

    def to_data(self) -> dict[str, Any]:
        return {
            "problem": self.problem,
            "status": str(self.status),
            "valid": self.valid,
            "validator_valid": self.validator_valid,
            "agrees": self.agrees,
            "settings": self.settings,
            "wall_s": round(self.wall_s, 3),
            "events": [e.to_data() for e in self.events],
            "sets": [s.to_data() for s in self.sets],
        }

"""Geometric checks of a state after each set (docs/format.md): taut pieces, interlinks, reach."""

from __future__ import annotations

import enum
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from domain.model import Problem
from domain.shapes import Piece
from domain.state import State, interlink_status

INITIAL = -1
"""The ``step`` of a violation found in the initial state."""


class ViolationKind(enum.StrEnum):
    """What rule a :class:`Violation` breaks (a str: it equals its value, and JSON writes it
    as that). TAUT is the physical verdict on a piece (chord >= taut_ratio x arc),
    NO_EQUILIBRIUM the numerical one (the shape solver found none); docs/format.md makes
    both equally wrong."""

    PRECONDITION = "precondition"
    TAUT = "taut"
    NO_EQUILIBRIUM = "no_equilibrium"
    INTERLINK = "interlink"
    REACH = "reach"
    GOAL = "goal"
    HOLDING = "holding"
    UNSTABLE = "unstable"


@dataclass(frozen=True, slots=True)
class Violation:
    """One broken rule.

    ``kind``: a :class:`ViolationKind` (a str of the vocabulary is converted; any other
    raises ValueError). docs/format.md makes a segment without equilibrium as wrong as a
    taut one; 'taut' is the physical verdict (chord ≥ taut_ratio · arc), 'no_equilibrium'
    the numerical one (the shape solver found none: did not converge, or parameters beyond
    its range).
    ``step``: the action-set index (0-based), :data:`INITIAL` (−1) for the initial state, or
    None for the end of the plan. ``ids``: the problem ids involved. ``values``: the numbers
    behind the message.
    """

    kind: ViolationKind
    message: str
    step: int | None = None
    ids: tuple[str, ...] = ()
    values: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "kind", ViolationKind(self.kind))

    def to_data(self) -> dict[str, Any]:
        return {
            "kind": self.kind.value,
            "step": self.step,
            "ids": list(self.ids),
            "message": self.message,
            "values": self.values,
        }

    def __str__(self) -> str:
        where = {None: "end of plan", INITIAL: "initial state"}.get(self.step, f"set {self.step}")
        return f"{where}: {self.message}"


def _piece_violation(cable: str, piece: Piece, step: int | None) -> Violation:
    """The violation of a piece that breaks the taut rule: 'taut' or 'no_equilibrium'."""
    arc = piece.b - piece.a
    values = {"a": piece.a, "b": piece.b, "chord": piece.chord, "arc": arc}
    if piece.end is None:
        span = f"[{piece.a:g}, {piece.b:g}] m"
        msg = f"no equilibrium found for the hanging end of {cable} {span}: {piece.reason}"
    elif piece.no_equilibrium:
        msg = (
            f"no equilibrium found for cable {cable} between s={piece.a:g} and s={piece.b:g} "
            f"(chord {piece.chord:.3f} m, arc {arc:.3f} m): {piece.reason}"
        )
    else:
        msg = (
            f"cable {cable} is taut between s={piece.a:g} and s={piece.b:g}: "
            f"chord {piece.chord:.3f} m, arc {arc:.3f} m ({piece.reason})"
        )
    kind = ViolationKind.NO_EQUILIBRIUM if piece.no_equilibrium else ViolationKind.TAUT
    return Violation(kind, msg, step, (cable,), values)


def state_violations(problem: Problem, state: State, step: int | None = INITIAL) -> list[Violation]:
    """Every unstable, taut or unsolved piece, taut interlink and out-of-reach manipulator
    of ``state``, in that order per cable."""
    out: list[Violation] = []
    for cable in problem.cables:
        for piece in state.shapes[cable.id].pieces:
            if piece.shape is not None and piece.shape.stable is False:
                out.append(
                    Violation(
                        ViolationKind.UNSTABLE,
                        f"cable {cable.id} [{piece.a:g}, {piece.b:g}] "
                        "is at an unstable equilibrium",
                        step,
                        (cable.id,),
                    )
                )
            if piece.taut:
                out.append(_piece_violation(cable.id, piece, step))
    for st in interlink_status(problem, state.shapes):
        if not st.slack:
            link = problem.interlink(st.id)
            a, b = link.ends
            ends = f"{a.cable}@{a.s:g} and {b.cable}@{b.s:g}"
            out.append(
                Violation(
                    ViolationKind.INTERLINK,
                    f"interlink {st.id} ({ends}) is taut: {st.distance:.3f} m >= {st.limit:.3f} m",
                    step,
                    (st.id, link.ends[0].cable, link.ends[1].cable),
                    {"distance": st.distance, "limit": st.limit},
                )
            )
    for m in problem.manipulators:
        pos = state.manipulators[m.id].pose.position
        if not m.can_reach(pos):
            assert m.reach is not None
            d = float(np.linalg.norm(pos - np.asarray(m.reach.center)))
            out.append(
                Violation(
                    ViolationKind.REACH,
                    f"manipulator {m.id} is out of reach: {d:.3f} m > "
                    f"{m.reach.radius:.3f} m from its center",
                    step,
                    (m.id,),
                    {"distance": d, "radius": m.reach.radius},
                )
            )
    return out


def describe(violations: Iterable[Violation], limit: int = 3) -> str:
    """A short human summary of violations: 'l2 taut (0.41 >= 0.40 m); …'."""
    parts = []
    for v in violations:
        if v.kind is ViolationKind.INTERLINK:
            parts.append(
                f"{v.ids[0]} taut ({v.values['distance']:.3f} m >= {v.values['limit']:.3f} m)"
            )
        else:
            parts.append(v.message)
    extra = f" (+{len(parts) - limit} more)" if len(parts) > limit else ""
    return "; ".join(parts[:limit]) + extra

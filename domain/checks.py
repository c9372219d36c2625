"""Geometric checks of a state (SPEC §4, "after each set"): taut pieces, interlinks, reach."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from domain.model import Problem
from domain.state import State, interlink_status

INITIAL = -1
"""The ``step`` of a violation found in the initial state."""


@dataclass(frozen=True, slots=True)
class Violation:
    """One broken rule.

    ``kind``: 'precondition', 'taut', 'interlink', 'reach', 'goal', 'holding', 'unstable'.
    ``step``: the action-set index (0-based), :data:`INITIAL` (−1) for the initial state, or
    None for the end of the plan. ``ids``: the problem ids involved. ``values``: the numbers
    behind the message.
    """

    kind: str
    message: str
    step: int | None = None
    ids: tuple[str, ...] = ()
    values: dict[str, Any] = field(default_factory=dict)

    def to_data(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "step": self.step,
            "ids": list(self.ids),
            "message": self.message,
            "values": self.values,
        }

    def __str__(self) -> str:
        where = {None: "end of plan", INITIAL: "initial state"}.get(self.step, f"set {self.step}")
        return f"{where}: {self.message}"


def state_violations(problem: Problem, state: State, step: int | None = INITIAL) -> list[Violation]:
    """Every taut piece, taut interlink and out-of-reach manipulator of ``state``."""
    out: list[Violation] = []
    for cable in problem.cables:
        for piece in state.shapes[cable.id].pieces:
            if piece.shape is not None and piece.shape.stable is False:
                out.append(
                    Violation(
                        "unstable",
                        f"cable {cable.id} [{piece.a:g}, {piece.b:g}] "
                        "is at an unstable equilibrium",
                        step,
                        (cable.id,),
                    )
                )
            if not piece.taut:
                continue
            arc = piece.b - piece.a
            if piece.end is None:
                span = f"[{piece.a:g}, {piece.b:g}] m"
                msg = f"hanging end of {cable.id} {span} has no shape: {piece.reason}"
            else:
                msg = (
                    f"cable {cable.id} is taut between s={piece.a:g} and s={piece.b:g}: "
                    f"chord {piece.chord:.3f} m, arc {arc:.3f} m ({piece.reason})"
                )
            out.append(
                Violation(
                    "taut",
                    msg,
                    step,
                    (cable.id,),
                    {"a": piece.a, "b": piece.b, "chord": piece.chord, "arc": arc},
                )
            )
    for st in interlink_status(problem, state.shapes):
        if not st.slack:
            link = problem.interlink(st.id)
            a, b = link.ends
            ends = f"{a.cable}@{a.s:g} and {b.cable}@{b.s:g}"
            out.append(
                Violation(
                    "interlink",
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
                    "reach",
                    f"manipulator {m.id} is out of reach: {d:.3f} m > "
                    f"{m.reach.radius:.3f} m from its center",
                    step,
                    (m.id,),
                    {"distance": d, "radius": m.reach.radius},
                )
            )
    return out

"""How close a state runs to the rules of docs/format.md: interlink slack and piece chords.

A valid plan says only that no rule broke. :func:`state_margins` says by how much: the
smallest interlink slack (length − distance of the ends [m]; an interlink is satisfied
while its slack exceeds ``interlink_margin``) and the largest chord / arc ratio of a piece
between two boundary conditions (a piece is taut at ``taut_ratio``). The validator records
one :class:`Margins` per state it checks (:attr:`domain.validate.Report.margins`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from domain.model import Problem
from domain.state import State, interlink_status


@dataclass(frozen=True, slots=True)
class Margins:
    """The margins of one state.

    ``step``: the action set after which the state is taken (−1 for the initial state),
    as :class:`~domain.checks.Violation` numbers them. ``slack``: the smallest interlink
    slack, length − distance [m] (negative when an interlink is stretched beyond its
    length), and ``interlink`` the interlink it belongs to; both None without interlinks.
    ``chord_ratio``: the largest chord / arc of a piece held at both ends (clamps,
    supports, grasps) [dimensionless; the rule is chord < taut_ratio · arc], with ``cable``
    and the piece's arc lengths ``segment`` = (a, b) [m]; None when no piece is held at
    both ends. A piece the solver found no equilibrium for counts with its straight chord.
    """

    step: int
    slack: float | None = None
    interlink: str | None = None
    chord_ratio: float | None = None
    cable: str | None = None
    segment: tuple[float, float] | None = None

    def to_data(self) -> dict[str, Any]:
        return {
            "step": self.step,
            "slack": self.slack,
            "interlink": self.interlink,
            "chord_ratio": self.chord_ratio,
            "cable": self.cable,
            "segment": None if self.segment is None else list(self.segment),
        }


def state_margins(problem: Problem, state: State, step: int) -> Margins:
    """The :class:`Margins` of ``state`` (taken after set ``step``, −1 initially)."""
    slack: float | None = None
    link_id: str | None = None
    for st in interlink_status(problem, state.shapes):
        value = problem.interlink(st.id).length - st.distance
        if slack is None or value < slack:
            slack, link_id = value, st.id
    ratio: float | None = None
    cable_id: str | None = None
    segment: tuple[float, float] | None = None
    for cable in problem.cables:
        for piece in state.shapes[cable.id].pieces:
            arc = piece.b - piece.a
            if piece.end is None or arc <= 0:
                continue  # a hanging end has no chord rule
            value = piece.chord / arc
            if ratio is None or value > ratio:
                ratio, cable_id, segment = value, cable.id, (piece.a, piece.b)
    return Margins(step, slack, link_id, ratio, cable_id, segment)


def worst_slack(margins: tuple[Margins, ...] | list[Margins]) -> Margins | None:
    """The entry of ``margins`` with the smallest slack; None when none has a slack."""
    with_slack = [m for m in margins if m.slack is not None]
    return min(with_slack, key=lambda m: m.slack or 0.0) if with_slack else None

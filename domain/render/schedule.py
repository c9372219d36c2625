"""The schedule of a plan: which manipulator does what in which action set (a Gantt chart).

One row per manipulator, one column per action set. A bar spans the sets in which the
manipulator holds a grip, from its grasp to the clamp or release that frees it. Its colour
is the interlink component (:func:`domain.graph.components`) of the cable it holds, so a
plan merged from independent networks shows them side by side. Each action is marked with
its letter: G grasp, C clamp, R reposition, X release. The chart comes from the plan's
actions alone; nothing is replayed.
"""

from __future__ import annotations

import io
from typing import Any

from domain.graph import components
from domain.model import Problem
from domain.plan import (
    ClampCable,
    GraspCable,
    Plan,
    ReleaseManipulator,
    RepositionManipulator,
    held_spans,
)

LETTERS: dict[type, str] = {
    GraspCable: "G",
    ClampCable: "C",
    RepositionManipulator: "R",
    ReleaseManipulator: "X",
}
"""Action type → the letter marking it in the chart."""

_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2")


def holding_bars(plan: Plan) -> list[tuple[str, int, int, str]]:
    """(manipulator, first set, last set, cable) for every grip held in ``plan``: from the
    set of the grasp to the set of the clamp or release (the last set when neither comes)."""
    last = len(plan.action_sets) - 1
    return [
        (h.manipulator, h.start, last if h.end is None else h.end, h.cable)
        for h in held_spans(plan.action_sets)
    ]


def schedule_png(problem: Problem, plan: Plan, title: str = "") -> bytes:
    """The schedule chart of ``plan`` on ``problem`` as PNG data (matplotlib's Agg backend).

    The width grows with the number of sets (letters are left out past 80 sets); the
    legend names the components with the first cables of each.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    parts = components(problem)
    part_of = {c: i for i, part in enumerate(parts) for c in part}
    rows = {m.id: i for i, m in enumerate(problem.manipulators)}
    n_sets = max(len(plan.action_sets), 1)
    fig = Figure(figsize=(min(4.0 + 0.12 * n_sets, 16.0), 1.2 + 0.45 * len(rows)))
    FigureCanvasAgg(fig)
    ax: Any = fig.add_subplot()
    for m, start, end, cable in holding_bars(plan):
        colour = _COLOURS[part_of.get(cable, 0) % len(_COLOURS)]
        ax.broken_barh([(start - 0.45, end - start + 0.9)], (rows[m] - 0.35, 0.7), color=colour)
    if n_sets <= 80:
        for k, actions in enumerate(plan.action_sets):
            for a in actions:
                ax.text(
                    k,
                    rows[a.manipulator],
                    LETTERS[type(a)],
                    ha="center",
                    va="center",
                    fontsize=7,
                    color="white" if not isinstance(a, ReleaseManipulator) else "black",
                )
    ax.set_yticks(range(len(rows)), list(rows))
    ax.set_ylim(len(rows) - 0.5, -0.5)
    ax.set_xlim(-0.8, n_sets - 0.2)
    ax.set_xlabel("action set")
    ordered = [sorted(part, key=[c.id for c in problem.cables].index) for part in parts]
    handles = [
        Patch(
            color=_COLOURS[i % len(_COLOURS)], label=", ".join(p[:3]) + (" …" if len(p) > 3 else "")
        )
        for i, p in enumerate(ordered)
    ]
    if len(handles) > 1:
        ax.legend(
            handles=handles[:12],
            fontsize=7,
            loc="upper left",
            bbox_to_anchor=(1.0, 1.0),
            title="components",
        )
    ax.set_title(
        title or f"{problem.name}: {len(plan.action_sets)} action sets, {plan.n_actions} actions",
        fontsize=9,
    )
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=100)
    return buffer.getvalue()

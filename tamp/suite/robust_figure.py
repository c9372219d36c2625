"""The report's figure of ``bench --robust``: the worst interlink slack per problem and
planner over each plan's ensemble."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from tamp.suite.figures import COLOURS, _figure, _png
from tamp.suite.rows import Row


def has_robust(rows: Sequence[Row]) -> bool:
    """True when some row was validated on an ensemble (``bench --robust``)."""
    return any(r.robust_share is not None for r in rows)


def worst_slack_figure(rows: Sequence[Row], planners: Sequence[str]) -> bytes:
    """Grouped bars: each problem's worst slack [m] over the ensemble, per planner; a bar
    below 0 is a plan some member tears, no bar a problem without a valid plan (or without
    interlinks). The zero line is the interlinks' limit."""
    problems = list(dict.fromkeys(r.problem for r in rows))
    fig, (ax,) = _figure(max(6.4, 0.35 * len(problems) * max(len(planners), 1) + 2), 4.2)
    width = 0.8 / max(len(planners), 1)
    by_key = {(r.problem, r.planner): r for r in rows}
    for k, planner in enumerate(planners):
        values = []
        for name in problems:
            r = by_key.get((name, planner))
            values.append(np.nan if r is None or r.worst_slack is None else r.worst_slack)
        xs = np.arange(len(problems)) + (k - (len(planners) - 1) / 2) * width
        ax.bar(xs, values, width, label=planner, color=COLOURS[k % len(COLOURS)])
    ax.axhline(0.0, color="#d62728", lw=1.2, label="limit (slack 0)")
    ax.set_xticks(np.arange(len(problems)), problems, rotation=60, ha="right", fontsize=7)
    ax.set_ylabel("worst interlink slack over the ensemble [m]")
    ax.set_title("worst slack per problem and planner (bench --robust)")
    ax.legend(fontsize=8)
    return _png(fig)

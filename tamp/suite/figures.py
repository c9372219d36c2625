"""The figures of a report, drawn with matplotlib (Agg, no display) as PNG bytes, and the
growth-exponent fit behind the time-vs-size figure."""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from tamp.suite.rows import Row, RowStatus

COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b")


@dataclass(frozen=True, slots=True)
class Fit:
    """``t ≈ prefactor · n ** exponent``, the least-squares line of log t on log n over
    ``points`` points."""

    exponent: float
    prefactor: float
    points: int


def fit_exponent(sizes: Sequence[float], times: Sequence[float]) -> Fit | None:
    """The growth exponent of ``times`` [s] against ``sizes`` (least squares of log t on
    log n); None when fewer than two distinct positive sizes with positive times remain."""
    pairs = [(n, t) for n, t in zip(sizes, times, strict=True) if n > 0 and t > 0]
    if len({n for n, _ in pairs}) < 2:
        return None
    x = np.log([n for n, _ in pairs])
    y = np.log([t for _, t in pairs])
    slope, intercept = np.polyfit(x, y, 1)
    with np.errstate(over="ignore"):
        prefactor = float(np.exp(intercept))
    if not (math.isfinite(slope) and 0.0 < prefactor < math.inf):
        return None  # sizes too close for their times: no usable line
    return Fit(float(slope), prefactor, len(pairs))


NOTHING = "no valid plans"
"""What a panel that has nothing to draw says."""


def _nothing(ax: Any, text: str = NOTHING) -> None:
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", color="grey")
    ax.set_xticks([])
    ax.set_yticks([])


def _figure(width: float, height: float, cols: int = 1) -> tuple[Any, list[Any]]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height))
    FigureCanvasAgg(fig)
    return fig, [fig.add_subplot(1, cols, i + 1) for i in range(cols)]


def _png(fig: Any) -> bytes:
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    return buffer.getvalue()


def solved(row: Row) -> bool:
    """A row whose plan the validator accepts."""
    return row.status is RowStatus.SOLVED and row.valid


def coverage_by_family(rows: Sequence[Row], planners: Sequence[str]) -> bytes:
    """Grouped bars: the share of each family's problems each planner solves (valid plan)."""
    families = sorted({r.family or "(none)" for r in rows})
    fig, (ax,) = _figure(max(6.4, 0.9 * len(families) * max(len(planners), 1) + 1.5), 3.8)
    width = 0.8 / max(len(planners), 1)
    for k, planner in enumerate(planners):
        shares = []
        for fam in families:
            mine = [r for r in rows if r.planner == planner and (r.family or "(none)") == fam]
            shares.append(sum(solved(r) for r in mine) / len(mine) if mine else 0.0)
        xs = np.arange(len(families)) + (k - (len(planners) - 1) / 2) * width
        ax.bar(xs, shares, width, label=planner, color=COLOURS[k % len(COLOURS)])
    ax.set_xticks(np.arange(len(families)), families, rotation=20, ha="right")
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("solved with a valid plan (share)")
    ax.set_title("coverage by family")
    ax.legend(fontsize=8)
    return _png(fig)


def time_vs_size(rows: Sequence[Row], planners: Sequence[str]) -> tuple[bytes, dict[str, Fit]]:
    """Log-log scatter of planning time of solved rows against cables and interlinks, with
    each planner's fitted line; also returns the fits, keyed ``planner/cables`` and
    ``planner/interlinks``."""
    fig, axes = _figure(10.0, 4.0, cols=2)
    fits: dict[str, Fit] = {}
    for ax, size in zip(axes, ("cables", "interlinks"), strict=True):
        ax.set_title(f"time vs {size}")
        if not any(solved(r) and r.time_s > 0 for r in rows):
            _nothing(ax)
            continue
        for k, planner in enumerate(planners):
            mine = [r for r in rows if r.planner == planner and solved(r) and r.time_s > 0]
            ns = [float(getattr(r, size)) for r in mine]
            ts = [r.time_s for r in mine]
            colour = COLOURS[k % len(COLOURS)]
            fit = fit_exponent(ns, ts)
            label = planner
            if fit is not None:
                fits[f"{planner}/{size}"] = fit
                grid = np.geomspace(min(n for n in ns if n > 0), max(ns), 20)
                with np.errstate(over="ignore"):
                    line = fit.prefactor * grid**fit.exponent
                keep = np.isfinite(line)
                ax.plot(grid[keep], line[keep], color=colour, linewidth=1)
                label = f"{planner}: t ∝ n^{fit.exponent:.2f}"
            ax.scatter([max(n, 0.5) for n in ns], ts, s=14, color=colour, label=label)
        ax.set_xscale("log")
        ax.set_yscale("log")
        _plain_ticks(ax)
        ax.set_xlabel(f"{size} (log)")
        ax.set_ylabel("planning time [s] (log)")
        ax.legend(fontsize=8)
    return _png(fig), fits


def _plain_ticks(ax: Any) -> None:
    """Log axes labelled 2, 3, 0.5 rather than 2×10⁰."""
    from matplotlib.ticker import FormatStrFormatter

    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_formatter(FormatStrFormatter("%g"))
        axis.set_minor_formatter(FormatStrFormatter("%g"))


def plan_quality(rows: Sequence[Row], planners: Sequence[str], base: str) -> bytes:
    """Scatter of each planner's action sets and actions against ``base``'s on the problems
    both solve, with the diagonal."""
    fig, axes = _figure(10.0, 4.2, cols=2)
    reference = {r.file: r for r in rows if r.planner == base and solved(r)}
    for ax, what in zip(axes, ("action_sets", "actions"), strict=True):
        top = 1
        for k, planner in enumerate(p for p in planners if p != base):
            pairs = [
                (getattr(reference[r.file], what), getattr(r, what))
                for r in rows
                if r.planner == planner and solved(r) and r.file in reference
            ]
            if pairs:
                top = max(top, *(max(a, b) for a, b in pairs))
                ax.scatter(
                    [a for a, _ in pairs],
                    [b for _, b in pairs],
                    s=16,
                    color=COLOURS[(k + 1) % len(COLOURS)],
                    label=f"{planner} ({len(pairs)} problems)",
                )
        ax.set_title(f"{what.replace('_', ' ')}: below the diagonal is shorter")
        if not ax.get_legend_handles_labels()[0]:
            _nothing(ax, f"{NOTHING} of {base} and another planner on one problem")
            continue
        ax.plot([0, top * 1.05], [0, top * 1.05], color="grey", linewidth=0.8, linestyle="--")
        ax.set_xlabel(f"{what.replace('_', ' ')} of {base}")
        ax.set_ylabel(f"{what.replace('_', ' ')} of the other planner")
        ax.legend(fontsize=8)
    return _png(fig)


def effort(rows: Sequence[Row], planners: Sequence[str]) -> bytes:
    """Box plots of shape solves and oracle calls per planner over every row it ran."""
    fig, axes = _figure(10.0, 4.0, cols=2)
    for ax, what in zip(axes, ("shape_solves", "oracle_calls"), strict=True):
        data = [[max(getattr(r, what), 0) + 1 for r in rows if r.planner == p] for p in planners]
        ax.boxplot(data, tick_labels=list(planners))
        ax.set_yscale("log")
        ax.set_ylabel(f"{what.replace('_', ' ')} + 1 (log)")
        ax.set_title(f"{what.replace('_', ' ')} per task")
    return _png(fig)

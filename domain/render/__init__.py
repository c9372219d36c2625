"""Pictures of system states (docs/format.md ``dlotamp render``), in the style of paper Fig. 1.

A state shows its cables (3D curves, a colour each; a piece without equilibrium dashed),
supports ▲, clamps (■ in use, □ free), reference points ×, manipulators (◆ holding, ◇ free)
and interlinks, **red when taut** (paper eq. 7) and below the limit on a scale from orange
(no slack left) to green (:func:`domain.render.scene.slack_color`), with their ids: a 3D
view (z up, equal aspect) beside an x–z side view, where the sag reads best. matplotlib is
used through its object API on an Agg canvas: no pyplot, no display, no global state.

:func:`render`, the command line's entry, writes by the suffix of ``out``: ``.png`` one
state; ``.gif`` a frame per state (:mod:`domain.render.gif`); ``.html`` an interactive view
with a slider over the states (:mod:`domain.render.html`); no suffix: ``out.png``, and with a
plan ``out.gif`` and ``out.html`` too. ``step`` K picks **the state after action set K**,
0-based as the validator numbers sets (``set 1: interlink l1 … is taut`` is the state of
``step=1``); ``step=-1`` is the initial state; no step: the final state of a plan, the
initial state without one. States are numbered as :attr:`domain.validate.Report.states`
(0 initial, K + 1 after set K), and titles say both: ``state 2/2 · after set 1: clamp(m1→k1),
…``. A plan that breaks a rule still renders: a set whose preconditions fail leaves the state
unchanged, and each title says what went wrong. Every file is written atomically
(:mod:`domain.atomic`): a failed write leaves the previous file as it was.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from mpl_toolkits.mplot3d.art3d import Line3D

from domain.atomic import write_bytes_atomic
from domain.errors import InputError
from domain.model import Problem
from domain.plan import Plan
from domain.render.scene import (
    DPI,
    MARKER_STYLES,
    NEAR_COLOR,
    SIZE,
    SLACK_COLOR,
    TAUT_COLOR,
    Bounds,
    Scene,
    cable_color,
    scene_bounds,
    scene_of,
)
from domain.state import State

CROWDED = 24
"""Interlinks beyond which a picture labels only the taut ones (and no clamp)."""


@dataclass(frozen=True, slots=True)
class Drawn:
    """The artists :func:`draw_state` made, by id, for tests and for callers that restyle.

    ``cables``: cable id → its lines, one per piece. ``interlinks``: interlink id → its line.
    ``markers``: marker kind (a key of :data:`MARKER_STYLES`) → its path collection.
    """

    cables: dict[str, tuple[Line2D, ...]]
    interlinks: dict[str, Line2D]
    markers: dict[str, Any]


def draw_state(
    ax: Axes,
    problem: Problem,
    state: State,
    title: str | None = None,
    *,
    bounds: Bounds | None = None,
    labels: bool = True,
    scene: Scene | None = None,
) -> Drawn:
    """Draw ``state`` onto ``ax``: a 3D axes (``projection='3d'``) or a 2D one (x–z view).

    ``bounds`` fixes the axis limits (so that the frames of an animation do not jump); by
    default they fit this state. ``labels=False`` leaves out the ids of cables, clamps and
    manipulators; interlinks keep theirs, with distance / usable length on a 2D axes. In a
    crowded scene (more than :data:`CROWDED` interlinks) only the taut interlinks are
    labelled, and the clamps are not: hundreds of overlapping ids say nothing and cost most
    of the drawing. ``scene`` is the state's :func:`scene_of`, when the caller has it.
    Returns the :class:`Drawn` artists.
    """
    scene = scene if scene is not None else scene_of(problem, state)
    crowded = len(scene.links) > CROWDED
    box = bounds if bounds is not None else scene_bounds([scene])
    is3d = ax.name == "3d"

    def coords(points: np.ndarray) -> tuple[np.ndarray, ...]:
        pts = np.asarray(points, float).reshape(-1, 3)
        return (pts[:, 0], pts[:, 1], pts[:, 2]) if is3d else (pts[:, 0], pts[:, 2])

    def line(xyz: tuple[np.ndarray, ...], **kw: Any) -> Line2D:
        # made and added directly: ``ax.plot`` parses its arguments and grows the data
        # limits line by line, most of the time of a crowded picture, and the limits are set
        # from ``box`` below anyway
        made = Line3D(*xyz, **kw) if is3d else Line2D(*xyz, **kw)
        ax.add_artist(made)
        return made

    def text(at: np.ndarray, label: str, **kw: Any) -> None:
        xyz: Any = ax  # Axes3D.text takes a z before the string
        xyz.text(*(float(c[0]) for c in coords(at)), f" {label}", fontsize=8, **kw)

    cables: dict[str, tuple[Line2D, ...]] = {}
    for cv in scene.cables:
        cables[cv.id] = tuple(
            line(coords(p.points), ls="--" if p.taut else "-", color=cv.color, lw=2.0)
            for p in cv.pieces
        )
        if labels:
            text(cv.label_at, cv.id, color=cv.color, fontweight="bold")
    interlinks: dict[str, Line2D] = {}
    for lv in scene.links:
        interlinks[lv.id] = line(coords(np.stack([lv.a, lv.b])), color=lv.color, lw=2.5)
        # the 3D view is crowded near clamps: distances only in the side view
        if not crowded or not lv.slack:
            text((lv.a + lv.b) / 2, lv.id if is3d else lv.label, color=lv.color, va="top")
    markers: dict[str, Any] = {}
    for kind, style in MARKER_STYLES.items():
        group = [m for m in scene.markers if m.kind == kind]
        if not group:
            continue
        kw: dict[str, Any] = {"marker": style.marker, "s": style.size}
        if style.filled:
            kw["c"] = style.color
        else:
            kw.update(facecolors="none", edgecolors=style.color)
        if is3d:
            kw["depthshade"] = False
        markers[kind] = ax.scatter(*coords(np.stack([m.position for m in group])), **kw)
        # manipulators often sit on a clamp: their ids below the point, the others above
        va = "top" if kind.startswith("manipulator") else "bottom"
        for m in group:
            if labels and m.label and not (crowded and kind.startswith("clamp")):
                text(m.position, m.label, color="#222222", va=va)
    _set_limits(ax, box, is3d)
    if title:
        ax.set_title(title, fontsize=10)
    return Drawn(cables, interlinks, markers)


def _set_limits(ax: Any, box: Bounds, is3d: bool) -> None:
    ax.set_xlabel("x [m]")
    if is3d:
        lo, hi = (b := box.balanced()).lo, b.hi
        ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), zlim=(lo[2], hi[2]))
        # equal aspect: box sides proportional to the axis ranges
        ax.set_box_aspect(tuple(hi - lo))
        ax.locator_params(nbins=5)
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
    else:
        ax.set(xlim=(box.lo[0], box.hi[0]), ylim=(box.lo[2], box.hi[2]))
        ax.set_aspect("equal", adjustable="box")
        ax.set_ylabel("z [m]")
        ax.grid(True, lw=0.3)


def state_figure(
    problem: Problem,
    state: State,
    title: str = "",
    *,
    size: tuple[int, int] = SIZE,
    bounds: Bounds | None = None,
    fig: Figure | None = None,
    scene: Scene | None = None,
) -> tuple[Figure, Drawn, Drawn]:
    """A figure of ``state``: 3D view left, x–z side view right, legend below.

    ``size`` is in pixels at :data:`DPI`. Pass ``fig`` to draw into an existing figure (it is
    cleared first), ``scene`` when the state's :func:`scene_of` is at hand. Returns the
    figure (on an Agg canvas) and the artists of both views.
    """
    if fig is None:
        fig = Figure(figsize=(size[0] / DPI, size[1] / DPI), dpi=DPI)
        FigureCanvasAgg(fig)
    else:
        fig.clear()
    scene = scene if scene is not None else scene_of(problem, state)
    box = bounds if bounds is not None else scene_bounds([scene])
    top = 0.88 - 0.035 * title.count("\n")
    grid = fig.add_gridspec(
        1, 2, width_ratios=(1.2, 1.0), left=0.01, right=0.97, bottom=0.12, top=top, wspace=0.3
    )
    ax3: Any = fig.add_subplot(grid[0, 0], projection="3d")
    ax3.view_init(elev=22, azim=-60)
    side = fig.add_subplot(grid[0, 1])
    drawn3 = draw_state(ax3, problem, state, bounds=box, scene=scene)
    drawn2 = draw_state(
        side, problem, state, "side view (x–z)", bounds=box, labels=False, scene=scene
    )
    fig.suptitle(title or problem.name, fontsize=11)
    fig.legend(handles=_legend_handles(problem), loc="lower center", ncol=6, fontsize=8)
    return fig, drawn3, drawn2


def _legend_handles(problem: Problem) -> list[Line2D]:
    handles = [
        Line2D([], [], color=cable_color(problem, c.id), lw=2, label=f"cable {c.id}")
        for c in problem.cables
    ]
    handles += [
        Line2D([], [], color=SLACK_COLOR, lw=2.5, label="slack interlink"),
        Line2D([], [], color=NEAR_COLOR, lw=2.5, label="interlink near its limit"),
        Line2D([], [], color=TAUT_COLOR, lw=2.5, label="taut interlink (at the limit)"),
        Line2D([], [], color="#888888", lw=2, ls="--", label="taut cable piece"),
    ]
    for st in MARKER_STYLES.values():
        face = st.color if st.filled else "none"
        handles.append(
            Line2D([], [], ls="", marker=st.marker, mfc=face, mec=st.color, label=st.label)
        )
    return handles


def png_bytes(
    problem: Problem, state: State, title: str = "", *, size: tuple[int, int] = SIZE
) -> bytes:
    """The picture of ``state`` (:func:`state_figure`) as PNG data of ``size`` px."""
    fig, _, _ = state_figure(problem, state, title, size=size)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI)
    return buffer.getvalue()


def render_png(
    problem: Problem,
    state: State,
    path: str | Path,
    title: str = "",
    *,
    size: tuple[int, int] = SIZE,
) -> Path:
    """Write the picture of ``state`` as a PNG of ``size`` px to ``path``, atomically.

    Returns the path; OSError propagates if it cannot be written (the file is then unchanged).
    """
    write_bytes_atomic(path, png_bytes(problem, state, title, size=size))
    return Path(path)


def output_paths(out: str | Path, with_plan: bool) -> list[Path]:
    """The files :func:`render` writes for ``out``: ``out`` itself for a suffix .png, .gif or
    .html; no suffix: ``out.png``, and with a plan ``out.gif`` and ``out.html`` too.

    Raises :class:`InputError` naming ``out`` for any other suffix.
    """
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in ("", ".png", ".gif", ".html"):
        raise InputError(str(out), "", f"unknown format {out.suffix!r}: use .png, .gif or .html")
    if suffix:
        return [out]
    kinds = (".png", ".gif", ".html") if with_plan else (".png",)
    return [out.with_suffix(kind) for kind in kinds]


def state_index(plan: Plan | None, step: int | None) -> int:
    """The index in the replayed states (0 initial, K + 1 after set K) of ``step``: the state
    after action set ``step`` (0-based), -1 the initial state, None the last state.

    Raises :class:`InputError` (field ``--step``) for a step beyond the plan's sets.
    """
    n_sets = 0 if plan is None else len(plan.action_sets)
    if step is None:
        return n_sets
    if not -1 <= step < n_sets:
        allowed = "-1 (the initial state)" if n_sets == 0 else f"-1 (initial) to {n_sets - 1}"
        what = "without a plan" if plan is None else f"the plan has {n_sets} action sets"
        raise InputError("--step", "", f"{step} is out of range: {what}, use {allowed}")
    return step + 1


def render_outputs(
    problem: Problem,
    plan: Plan | None,
    out: str | Path,
    step: int | None = None,
    *,
    source: str = "<plan>",
) -> list[tuple[Path, bytes]]:
    """The files :func:`render` writes, as (path, data) pairs, computed without writing any.

    Raises :class:`InputError` as :func:`render` does.
    """
    # imported here: these modules build on this one (and plotly is slow to import)
    from domain.render.gif import gif_bytes, plan_titles
    from domain.render.html import html_text
    from domain.shapes import Mechanics
    from domain.state import initial_state
    from domain.validate import validate_plan

    targets = output_paths(out, plan is not None)
    index = state_index(plan, step)
    if plan is None:
        states: list[State] = [initial_state(problem, Mechanics(problem))]
        titles = [f"{problem.name} · initial state"]
    else:
        report = validate_plan(problem, plan, source=source)
        states = list(report.states)
        titles = plan_titles(problem, plan, report.violations)
    outputs = []
    for target in targets:
        kind = target.suffix.lower()
        if kind == ".png":
            data = png_bytes(problem, states[index], titles[index])
        elif kind == ".gif":
            data = gif_bytes(problem, states, titles)
        else:
            data = html_text(problem, states, titles, active=index).encode("utf-8")
        outputs.append((target, data))
    return outputs


def render(
    problem: Problem,
    plan: Plan | None,
    out: str | Path,
    step: int | None = None,
    *,
    source: str = "<plan>",
) -> list[Path]:
    """Write the picture(s) of ``problem``, replaying ``plan`` if given, to ``out``.

    The suffix of ``out`` decides the format and ``step`` the state of the PNG and where the
    HTML slider starts (module docstring). Returns the paths written, each atomically.
    Raises :class:`InputError` for an unknown suffix, a step out of range or a plan that
    names ids the problem does not have (``source``, the plan's file, names it in the
    message), before writing anything; OSError if a file cannot be written.
    """
    outputs = render_outputs(problem, plan, out, step, source=source)
    for path, data in outputs:
        write_bytes_atomic(path, data)
    return [path for path, _ in outputs]

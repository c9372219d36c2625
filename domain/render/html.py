"""An interactive 3D view of a replayed plan (docs/format.md ``dlotamp render … -o OUT.html``).

One self-contained HTML file (plotly.js embedded, nothing fetched from the network) with a
slider and a play button over the states: the initial one and the one after each action set.
Each state is the :class:`domain.render.scene.Scene` of the pictures, with the same colours:
slack interlinks green, taut ones red (paper Fig. 1). Hovering shows every id.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import plotly.graph_objects as go

from domain.atomic import write_text_atomic
from domain.model import Problem
from domain.render.scene import MARKER_STYLES, Bounds, Scene, scene_bounds, scene_of
from domain.state import State

PLOTLY_SYMBOLS = {"^": "cross", "s": "square", "x": "x", "D": "diamond"}
"""The plotly 3D symbol for each matplotlib marker of :data:`MARKER_STYLES`."""


def render_html(
    problem: Problem,
    states: Sequence[State],
    titles: Sequence[str],
    path: str | Path,
    *,
    active: int | None = None,
) -> Path:
    """Write the interactive view of :func:`html_text` to the HTML ``path``, atomically.

    Returns the path. Raises ValueError as :func:`html_text` does; OSError propagates if the
    file cannot be written (it is then unchanged).
    """
    write_text_atomic(path, html_text(problem, states, titles, active=active))
    return Path(path)


def html_text(
    problem: Problem,
    states: Sequence[State],
    titles: Sequence[str],
    *,
    active: int | None = None,
) -> str:
    """A self-contained HTML page viewing ``states`` (titled by ``titles``) in 3D.

    The slider starts at state ``active`` (default: the last). Raises ValueError if there are
    no states, the counts differ or ``active`` is out of range.
    """
    if not states or len(states) != len(titles):
        raise ValueError(f"need one title per state, got {len(states)} states, {len(titles)}")
    start = len(states) - 1 if active is None else active
    if not 0 <= start < len(states):
        raise ValueError(f"active state {start} is out of range 0..{len(states) - 1}")
    scenes = [scene_of(problem, s) for s in states]
    frames = [
        go.Frame(
            data=scene_traces(scene),
            name=str(i),
            layout=go.Layout(title_text=_html(title)),
        )
        for i, (scene, title) in enumerate(zip(scenes, titles, strict=True))
    ]
    fig = go.Figure(data=frames[start].data, frames=frames)
    fig.update_layout(
        title={"text": _html(titles[start]), "font": {"size": 14}},
        scene=_scene_layout(scene_bounds(scenes)),
        sliders=[_slider(len(states), start)],
        updatemenus=[_play_buttons()],
        legend={"itemsizing": "constant"},
        margin={"l": 0, "r": 0, "t": 90, "b": 0},
        height=750,
    )
    html: str = fig.to_html(include_plotlyjs=True, full_html=True, auto_play=False)
    return html


def scene_traces(scene: Scene) -> list[Any]:
    """The plotly traces of one scene: a fixed number and order for a given problem, so that
    the slider's frames replace them one for one."""
    traces: list[Any] = []
    for cv in scene.cables:
        for taut in (False, True):
            xyz = _joined([p.points for p in cv.pieces if p.taut == taut])
            traces.append(
                go.Scatter3d(
                    **xyz,
                    mode="lines",
                    line={"color": cv.color, "width": 6, "dash": "dash" if taut else "solid"},
                    name=f"cable {cv.id}" + (" (taut piece)" if taut else ""),
                    legendgroup=cv.id,
                    showlegend=not taut,
                    hoverinfo="name",
                )
            )
    for lv in scene.links:
        pts = np.stack([lv.a, (lv.a + lv.b) / 2, lv.b])
        traces.append(
            go.Scatter3d(
                x=pts[:, 0],
                y=pts[:, 1],
                z=pts[:, 2],
                mode="lines+text",
                text=["", lv.label, ""],
                textfont={"color": lv.color},
                line={"color": lv.color, "width": 8},
                name=f"interlink {lv.id} ({'slack' if lv.slack else 'taut'})",
                hoverinfo="name",
            )
        )
    for kind, style in MARKER_STYLES.items():
        group = [m for m in scene.markers if m.kind == kind]
        pts = np.array([m.position for m in group]).reshape(-1, 3)
        symbol = PLOTLY_SYMBOLS[style.marker] + (
            "" if style.filled or style.marker == "x" else "-open"
        )
        traces.append(
            go.Scatter3d(
                x=pts[:, 0],
                y=pts[:, 1],
                z=pts[:, 2],
                mode="markers+text",
                text=[m.label for m in group],
                textposition="top right",
                marker={"symbol": symbol, "color": style.color, "size": 5},
                name=style.label,
                hovertext=[m.label or style.label for m in group],
                hoverinfo="text",
            )
        )
    at = np.array([cv.label_at for cv in scene.cables]).reshape(-1, 3)
    traces.append(
        go.Scatter3d(
            x=at[:, 0],
            y=at[:, 1],
            z=at[:, 2],
            mode="text",
            text=[cv.id for cv in scene.cables],
            textfont={"color": [cv.color for cv in scene.cables], "size": 14},
            showlegend=False,
            hoverinfo="skip",
        )
    )
    return traces


def _joined(parts: list[np.ndarray]) -> dict[str, list[float | None]]:
    """x, y, z lists of several polylines (n_i, 3), separated by None (gaps in the line)."""
    out: dict[str, list[float | None]] = {"x": [], "y": [], "z": []}
    for pts in parts:
        for axis, name in enumerate("xyz"):
            out[name] += [float(v) for v in pts[:, axis]] + [None]
    return out


def _html(title: str) -> str:
    return title.replace("\n", "<br>")


def _scene_layout(box: Bounds) -> dict[str, Any]:
    b = box.balanced()
    side = (b.hi - b.lo) / float(np.max(b.hi - b.lo))
    axes = {
        f"{name}axis": {"range": [float(b.lo[i]), float(b.hi[i])], "title": f"{name} [m]"}
        for i, name in enumerate("xyz")
    }
    ratio = {name: float(side[i]) for i, name in enumerate("xyz")}
    camera = {"up": {"x": 0, "y": 0, "z": 1}, "eye": {"x": -1.2, "y": -1.6, "z": 0.9}}
    return {**axes, "aspectmode": "manual", "aspectratio": ratio, "camera": camera}


def _slider(n: int, start: int) -> dict[str, Any]:
    steps = [
        {
            "label": str(i),
            "method": "animate",
            "args": [
                [str(i)],
                {"mode": "immediate", "frame": {"duration": 0, "redraw": True}},
            ],
        }
        for i in range(n)
    ]
    return {"active": start, "steps": steps, "currentvalue": {"prefix": "state "}, "pad": {"t": 10}}


def _play_buttons() -> dict[str, Any]:
    play = {"frame": {"duration": 1200, "redraw": True}, "fromcurrent": True}
    pause = {"frame": {"duration": 0, "redraw": False}, "mode": "immediate"}
    return {
        "type": "buttons",
        "direction": "left",
        "x": 0.0,
        "y": 0.0,
        "xanchor": "left",
        "yanchor": "top",
        "buttons": [
            {"label": "play", "method": "animate", "args": [None, play]},
            {"label": "pause", "method": "animate", "args": [[None], pause]},
        ],
    }

"""An interactive 3D view of a replayed plan (docs/format.md ``dlotamp render … -o OUT.html``).

One self-contained HTML file (plotly.js embedded, nothing fetched from the network) with a
slider and a play button over the states: the initial one and the one after each action set.
Each state is the :class:`domain.render.scene.Scene` of the pictures, with the same colours:
slack interlinks green, taut ones red (paper Fig. 1). Hovering shows every id.

The file stays small at scale (docs/render.md): centrelines are simplified to within
:data:`TOLERANCE` of the scene's size, coordinates are integers of a stated quantum, and the
traces are stored once: each state is a list of indices into a table of distinct trace
parts, a trace's constant part (name, style) apart, so a cable that does not move between
action sets costs nothing more. A few lines of script rebuild a state's traces for plotly.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from domain.atomic import write_text_atomic
from domain.model import Problem
from domain.render.scene import (
    MARKER_STYLES,
    Bounds,
    MarkerStyle,
    MarkerView,
    Scene,
    scene_bounds,
    scenes_of,
)
from domain.state import State

PLOTLY_SYMBOLS = {"^": "cross", "s": "square", "x": "x", "D": "diamond"}
"""The plotly 3D symbol for each matplotlib marker of :data:`MARKER_STYLES`."""

TOLERANCE = 1e-3
"""Largest distance of a drawn centreline from the sampled one, as a fraction of the
scene's largest side (4 mm in a 4 m scene, about a pixel of the view)."""

QUANTUM = 2e-4
"""The unit of the stored coordinates, as a fraction of the scene's largest side, rounded
down to a power of ten (1 mm for a scene of 5 to 50 m)."""

_COORDINATES = ("x", "y", "z")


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
    rough = scene_bounds(scenes_of(problem, states[:1]))
    size = float(np.max(rough.hi - rough.lo))
    scenes = scenes_of(problem, states, tolerance=TOLERANCE * size)
    box = scene_bounds(scenes)
    quantum = 10.0 ** math.floor(math.log10(float(np.max(box.hi - box.lo)) * QUANTUM))
    view = view_data([scene_traces(sc) for sc in scenes], quantum)
    view["titles"] = [_html(t) for t in titles]
    view["start"] = start
    view["layout"] = {
        "scene": _scene_layout(box),
        "legend": {"itemsizing": "constant"},
        "margin": {"l": 0, "r": 0, "t": 90, "b": 0},
        "height": 750,
        "uirevision": "dlotamp",
    }
    return _page(problem.name, view)


def view_data(frames: Sequence[Sequence[dict[str, Any]]], quantum: float) -> dict[str, Any]:
    """The compact form of ``frames`` (per state, the same number of plotly traces, as plain
    dicts): ``slots`` the constant part of each trace, ``table`` the distinct varying parts,
    ``frames`` the index in ``table`` of each trace's varying part, for the first state
    in full, for each later one as the changes ``[slot, index, …]``, ``quantum``
    [m] the unit of the integer coordinates, each stored as its difference from the one
    before it (None: a gap in a line, the next one again a difference from the last).

    :func:`expand` inverts it (as the page's script does). Raises ValueError for frames of
    different trace counts.
    """
    count = len(frames[0])
    if any(len(f) != count for f in frames):
        raise ValueError("every state needs the same number of traces")
    coded = [[_quantised(t, quantum) for t in f] for f in frames]
    texts = [[{k: json.dumps(v, sort_keys=True) for k, v in t.items()} for t in f] for f in coded]
    slots: list[dict[str, Any]] = []
    for i in range(count):
        keys = set().union(*(f[i] for f in texts))
        slots.append(
            {
                k: coded[0][i][k]
                for k in sorted(keys)
                if all(f[i].get(k) == texts[0][i].get(k) for f in texts)
            }
        )
    table: list[dict[str, Any]] = []
    index: dict[str, int] = {}
    rows: list[list[int]] = []
    for f, t in zip(coded, texts, strict=True):
        row = []
        for i, trace in enumerate(f):
            part = {k: v for k, v in trace.items() if k not in slots[i]}
            key = json.dumps(sorted((k, t[i][k]) for k in part))
            if key not in index:
                index[key] = len(table)
                table.append(part)
            row.append(index[key])
        rows.append(row)
    changes = [rows[0]]
    for before, row in zip(rows, rows[1:], strict=False):
        changes.append([v for i, j in enumerate(row) if j != before[i] for v in (i, j)])
    return {"quantum": quantum, "slots": slots, "table": table, "frames": changes}


def _rows(frames: list[list[int]]) -> list[list[int]]:
    """Per state, the table index of every trace, from the first state's and the changes
    (``[slot, index, slot, index, …]``) of each later one."""
    rows = [list(frames[0])]
    for change in frames[1:]:
        row = list(rows[-1])
        for slot, i in zip(change[::2], change[1::2], strict=True):
            row[slot] = i
        rows.append(row)
    return rows


def expand(view: dict[str, Any], k: int) -> list[dict[str, Any]]:
    """The plotly traces of state ``k`` of :func:`view_data`, coordinates in metres."""
    q = view["quantum"]
    out = []
    for slot, i in zip(view["slots"], _rows(view["frames"])[k], strict=True):
        trace = {**slot, **view["table"][i]}
        for axis in _COORDINATES:
            if axis in trace:
                at, values = 0, []
                for d in trace[axis]:
                    if d is not None:
                        at += d
                    values.append(None if d is None else at * q)
                trace[axis] = values
        out.append(trace)
    return out


def _quantised(trace: dict[str, Any], quantum: float) -> dict[str, Any]:
    """``trace`` with its coordinates as differences of integers of ``quantum``."""
    out = dict(trace)
    for axis in _COORDINATES:
        if axis in out:
            last, coded = 0, list[int | None]()
            for v in out[axis]:
                if v is None:
                    coded.append(None)
                    continue
                n = round(float(v) / quantum)
                coded.append(n - last)
                last = n
            out[axis] = coded
    return out


_SCRIPT = """
(function () {
  const D = JSON.parse(document.getElementById("dlotamp-data").textContent);
  const div = document.getElementById("dlotamp-view");
  const slider = document.getElementById("dlotamp-slider");
  const label = document.getElementById("dlotamp-state");
  const last = D.frames.length - 1;
  const rows = [D.frames[0]];
  for (let k = 1; k <= last; k++) {
    const row = rows[k - 1].slice();
    for (let j = 0; j < D.frames[k].length; j += 2) { row[D.frames[k][j]] = D.frames[k][j + 1]; }
    rows.push(row);
  }
  function traces(k) {
    return D.slots.map(function (slot, s) {
      const t = Object.assign({}, slot, D.table[rows[k][s]]);
      ["x", "y", "z"].forEach(function (a) {
        if (!t[a]) { return; }
        let at = 0;
        t[a] = t[a].map(function (d) {
          if (d === null) { return null; }
          at += d;
          return at * D.quantum;
        });
      });
      return t;
    });
  }
  function show(k) {
    slider.value = k;
    label.textContent = "state " + k + "/" + last;
    const layout = Object.assign({}, D.layout, {title: {text: D.titles[k], font: {size: 14}}});
    Plotly.react(div, traces(k), layout);
  }
  let timer = null;
  function stop() { if (timer !== null) { clearInterval(timer); timer = null; } }
  document.getElementById("dlotamp-play").onclick = function () {
    if (timer !== null) { return; }
    if (Number(slider.value) >= last) { show(0); }
    timer = setInterval(function () {
      const k = Number(slider.value);
      if (k >= last) { stop(); } else { show(k + 1); }
    }, 1200);
  };
  document.getElementById("dlotamp-pause").onclick = stop;
  slider.addEventListener("input", function () { stop(); show(Number(slider.value)); });
  Plotly.newPlot(div, traces(D.start), D.layout).then(function () { show(D.start); });
})();
"""


def _page(name: str, view: dict[str, Any]) -> str:
    """The HTML page: plotly.js, the view's data as JSON, the script and the controls."""
    from plotly.offline import get_plotlyjs

    data = json.dumps(view, separators=(",", ":"), allow_nan=False)
    # no "</script>" (or any markup) can come out of ids or titles inside the data block
    data = data.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")
    last = len(view["frames"]) - 1
    title = _escape(name)
    return (
        '<!DOCTYPE html>\n<html>\n<head>\n<meta charset="utf-8">\n'
        f'<title>{title}</title>\n</head>\n<body style="font-family: sans-serif">\n'
        f'<script type="text/javascript">{get_plotlyjs()}</script>\n'
        '<div id="dlotamp-view" style="height: 750px"></div>\n'
        '<div style="padding: 0 1em">'
        '<button id="dlotamp-play">play</button> <button id="dlotamp-pause">pause</button> '
        f'<input id="dlotamp-slider" type="range" min="0" max="{last}" '
        f'value="{view["start"]}" style="width: 70%"> <span id="dlotamp-state"></span>'
        "</div>\n"
        f'<script type="application/json" id="dlotamp-data">{data}</script>\n'
        f'<script type="text/javascript">{_SCRIPT}</script>\n</body>\n</html>\n'
    )


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def scene_traces(scene: Scene) -> list[dict[str, Any]]:
    """The plotly traces (``scatter3d``, as plain dicts) of one scene: a fixed number and
    order for a given problem, so that each state's traces replace the last one for one."""
    traces: list[dict[str, Any]] = []
    for cv in scene.cables:
        for taut in (False, True):
            xyz = _joined([p.points for p in cv.pieces if p.taut == taut])
            traces.append(
                _trace(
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
            _trace(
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
    for style in MARKER_STYLES.values():  # the legend's entries
        traces.append(
            _trace(x=[None], y=[None], z=[None], mode="markers", name=style.label, **_look(style))
        )
    # supports and reference points: one trace of each; clamps and manipulators, which change
    # kind (in use / free, holding / free), one trace each, so that each stays put in a state
    # where the others change
    for kind in _GROUPED:
        traces.append(_points([m for m in scene.markers if m.kind == kind], MARKER_STYLES[kind]))
    for m in scene.markers:
        if m.kind not in _GROUPED:
            traces.append(_points([m], MARKER_STYLES[m.kind]))
    at = np.array([cv.label_at for cv in scene.cables]).reshape(-1, 3)
    traces.append(
        _trace(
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


_GROUPED = ("support", "reference")


def _look(style: MarkerStyle) -> dict[str, Any]:
    open_ = not style.filled and style.marker != "x"
    symbol = PLOTLY_SYMBOLS[style.marker] + ("-open" if open_ else "")
    return {
        "marker": {"symbol": symbol, "color": style.color, "size": 5},
        "legendgroup": style.label,
    }


def _points(group: list[MarkerView], style: MarkerStyle) -> dict[str, Any]:
    pts = np.array([m.position for m in group]).reshape(-1, 3)
    return _trace(
        x=pts[:, 0],
        y=pts[:, 1],
        z=pts[:, 2],
        mode="markers+text",
        text=[m.label for m in group],
        textposition="top right",
        name=style.label,
        showlegend=False,
        hovertext=[m.label or style.label for m in group],
        hoverinfo="text",
        **_look(style),
    )


def _trace(**fields: Any) -> dict[str, Any]:
    """A ``scatter3d`` trace; arrays as lists."""
    plain = {k: v.tolist() if isinstance(v, np.ndarray) else v for k, v in fields.items()}
    return {"type": "scatter3d", **plain}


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

"""What a picture of a state shows, independent of the drawing library (paper Fig. 1).

:func:`scene_of` turns a state into cables (polylines per piece, dashed when a piece has no
equilibrium), markers (supports, clamps in use / free, reference points, manipulators
holding / free) and interlinks coloured by slack: red when taut (paper eq. 7), below the limit
orange (no slack left) to green (:func:`slack_color`).
:mod:`domain.render` draws scenes with matplotlib, :mod:`domain.render.html` with plotly.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from domain.model import Problem
from domain.shapes import BCKind, CableShape
from domain.state import State, interlink_status

SIZE = (1200, 600)
"""Default picture size [px] (width, height) at :data:`DPI`."""
DPI = 100
SLACK_COLOR = "#2ca02c"
"""Colour of a slack interlink (paper Fig. 1: green)."""
TAUT_COLOR = "#d62728"
"""Colour of a taut interlink (paper Fig. 1: red): at or beyond its limit."""
NEAR_COLOR = "#ff9900"
"""Colour of a slack interlink at the limit's edge; the scale runs from it to
:data:`SLACK_COLOR` as the slack grows to :data:`SLACK_FULL` of the usable length."""
SLACK_FULL = 0.25
"""Slack (limit − distance) / limit [dimensionless] from which an interlink is plain green."""
CABLE_COLORS = ("#1f77b4", "#9467bd", "#8c564b", "#17becf", "#e377c2", "#7f7f7f", "#bcbd22")
"""Cable colours, cycled in problem order; never red or green, which mean interlink states."""


@dataclass(frozen=True, slots=True)
class MarkerStyle:
    """How a kind of point is marked: matplotlib ``marker``, colour, filled or hollow."""

    marker: str
    color: str
    filled: bool
    label: str
    size: float = 70.0


MARKER_STYLES = {
    "support": MarkerStyle("^", "black", True, "support"),
    "clamp_used": MarkerStyle("s", "#555555", True, "clamp in use"),
    "clamp_free": MarkerStyle("s", "#555555", False, "free clamp"),
    "reference": MarkerStyle("x", "#333333", True, "reference point", 40.0),
    "manipulator_holding": MarkerStyle("D", "#e6a000", True, "manipulator holding"),
    "manipulator_free": MarkerStyle("D", "#e6a000", False, "free manipulator"),
}
"""The marker kinds of a :class:`Scene`, in drawing order."""


@dataclass(frozen=True, slots=True)
class PieceView:
    """Points (n, 3) [m] of one cable piece; ``taut`` when it has no equilibrium shape."""

    points: np.ndarray
    taut: bool


@dataclass(frozen=True, slots=True)
class CableView:
    """One cable: its pieces in arc-length order, its colour and where its id goes (3,)."""

    id: str
    color: str
    pieces: tuple[PieceView, ...]
    label_at: np.ndarray


@dataclass(frozen=True, slots=True)
class MarkerView:
    """A point of a kind of :data:`MARKER_STYLES` at ``position`` (3,) [m], with its label."""

    kind: str
    position: np.ndarray
    label: str = ""


@dataclass(frozen=True, slots=True)
class LinkView:
    """An interlink from ``a`` to ``b`` (3,) [m], its distance and usable length [m]."""

    id: str
    a: np.ndarray
    b: np.ndarray
    distance: float
    limit: float

    @property
    def slack(self) -> bool:
        """Paper eq. (7): distance < length − margin."""
        return self.distance < self.limit

    @property
    def color(self) -> str:
        """Red at or beyond the limit; below it a scale from orange (no slack left) to
        green (a slack of :data:`SLACK_FULL` of the usable length or more)."""
        if not self.slack:
            return TAUT_COLOR
        return slack_color((self.limit - self.distance) / self.limit)

    @property
    def label(self) -> str:
        return f"{self.id} {self.distance:.2f}/{self.limit:.2f} m"


@dataclass(frozen=True, slots=True)
class Scene:
    """Everything a picture of one state shows, in world coordinates [m]."""

    cables: tuple[CableView, ...]
    markers: tuple[MarkerView, ...]
    links: tuple[LinkView, ...]


@dataclass(frozen=True, slots=True)
class Bounds:
    """An axis-aligned box from ``lo`` to ``hi`` (3,) [m]."""

    lo: np.ndarray
    hi: np.ndarray

    def balanced(self, min_ratio: float = 0.3) -> Bounds:
        """The box grown about its centre until no side is shorter than ``min_ratio`` times
        the longest, so that a flat scene still gets a readable 3D box."""
        centre, side = (self.lo + self.hi) / 2, self.hi - self.lo
        side = np.maximum(side, min_ratio * float(np.max(side)))
        return Bounds(centre - side / 2, centre + side / 2)


def slack_color(fraction: float) -> str:
    """The colour of an interlink with slack ``fraction`` of its usable length (> 0): from
    :data:`NEAR_COLOR` at 0 to :data:`SLACK_COLOR` at :data:`SLACK_FULL` and above."""
    t = min(max(fraction / SLACK_FULL, 0.0), 1.0)
    near, full = (
        (int(NEAR_COLOR[i : i + 2], 16) for i in (1, 3, 5)),
        (int(SLACK_COLOR[i : i + 2], 16) for i in (1, 3, 5)),
    )
    return "#" + "".join(f"{round(a + t * (b - a)):02x}" for a, b in zip(near, full, strict=True))


def cable_color(problem: Problem, cable_id: str) -> str:
    """The colour of cable ``cable_id``: :data:`CABLE_COLORS` cycled in problem order."""
    i = [c.id for c in problem.cables].index(cable_id)
    return CABLE_COLORS[i % len(CABLE_COLORS)]


def scene_of(
    problem: Problem,
    state: State,
    spacing: float = 0.02,
    views: dict[int, CableView] | None = None,
    tolerance: float = 0.0,
) -> Scene:
    """What a picture of ``state`` shows; cables sampled every ~``spacing`` m, then
    simplified to within ``tolerance`` m (:func:`domain.render.decimate.simplify`; 0: every
    sample kept). ``views`` memoises the cable views by the identity of their shapes, for a
    caller drawing many states that share shapes (:func:`scenes_of`)."""
    cables = []
    for i, cable in enumerate(problem.cables):
        shape = state.shapes[cable.id]
        view = None if views is None else views.get(id(shape))
        if view is None:
            view = _cable_view(problem, i, shape, spacing, tolerance)
            if views is not None:
                views[id(shape)] = view
        cables.append(view)
    markers = []
    for cable in problem.cables:
        for bc in state.bcs[cable.id]:
            if bc.kind is BCKind.SUPPORT:
                markers.append(MarkerView("support", bc.pose.position))
        for ref in cable.reference_points:
            markers.append(MarkerView("reference", state.shapes[cable.id].point(ref.s)))
    used = set(state.clamped.values())
    for k in problem.clamps:
        markers.append(
            MarkerView("clamp_used" if k.id in used else "clamp_free", k.pose.position, k.id)
        )
    for ms in state.manipulators.values():
        if ms.holding is None:
            markers.append(MarkerView("manipulator_free", ms.pose.position, ms.id))
        else:
            label = f"{ms.id}: {ms.holding[1]}"
            markers.append(MarkerView("manipulator_holding", ms.pose.position, label))
    links = []
    for st in interlink_status(problem, state.shapes):
        a, b = problem.interlink(st.id).ends
        pa, pb = state.shapes[a.cable].point(a.s), state.shapes[b.cable].point(b.s)
        links.append(LinkView(st.id, pa, pb, st.distance, st.limit))
    return Scene(tuple(cables), _merge_labels(markers), tuple(links))


def _cable_view(
    problem: Problem, i: int, shape: CableShape, spacing: float, tolerance: float
) -> CableView:
    """The view of cable ``i`` of ``problem`` in the shape ``shape``."""
    from domain.render.decimate import simplify

    cable = problem.cables[i]
    pieces = []
    for piece in shape.pieces:
        n = max(int(np.ceil((piece.b - piece.a) / spacing)), 1) + 1
        points = simplify(piece.points(np.linspace(piece.a, piece.b, n)), tolerance)
        pieces.append(PieceView(points, piece.taut))
    # ids of parallel cables at staggered arc lengths, so that they do not overlap
    at = shape.point(cable.length * (0.2 + 0.6 * (i + 0.5) / len(problem.cables)))
    return CableView(cable.id, cable_color(problem, cable.id), tuple(pieces), at)


def scenes_of(
    problem: Problem, states: Sequence[State], spacing: float = 0.02, tolerance: float = 0.0
) -> list[Scene]:
    """The scenes of ``states`` (:func:`scene_of`), each cable shape sampled once however
    many states share it (a replayed plan changes a few cables per action set)."""
    views: dict[int, CableView] = {}
    return [scene_of(problem, s, spacing, views, tolerance) for s in states]


def _merge_labels(markers: list[MarkerView]) -> tuple[MarkerView, ...]:
    """Markers at one point (a free manipulator left on its clamp) share one label."""
    first: dict[tuple[float, ...], int] = {}
    out = list(markers)
    for i, m in enumerate(markers):
        if not m.label:
            continue
        key = tuple(np.round(m.position, 3))
        if key in first:
            j = first[key]
            out[j] = replace(out[j], label=f"{out[j].label}, {m.label}")
            out[i] = replace(m, label="")
        else:
            first[key] = i
    return tuple(out)


def scene_bounds(scenes: Sequence[Scene], pad: float = 0.08) -> Bounds:
    """The box around every point of ``scenes``, grown by ``pad`` times its largest side."""
    parts = [p.points for s in scenes for c in s.cables for p in c.pieces]
    parts += [np.stack([m.position for m in s.markers]) for s in scenes if s.markers]
    pts = np.concatenate(parts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    margin = pad * max(float(np.max(hi - lo)), 1e-3)
    return Bounds(lo - margin, hi + margin)

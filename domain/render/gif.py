"""Animations of a replayed plan (docs/format.md ``dlotamp render … -o OUT.gif``) and their titles.

A GIF has one frame per state: the initial one and the one after each action set, drawn by
:func:`domain.render.state_figure` with axis limits fixed over the whole plan so that the
cables move and the view does not. :func:`plan_titles` names each frame as the validator
numbers sets, with what went wrong in it.
"""

from __future__ import annotations

import io
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from PIL import Image

from domain.atomic import write_bytes_atomic
from domain.checks import INITIAL, Violation, ViolationKind
from domain.model import Problem
from domain.plan import Action, ClampCable, GraspCable, Plan, RepositionManipulator
from domain.render import draw_state, state_figure
from domain.render.scene import (
    CABLE_COLORS,
    DPI,
    MARKER_STYLES,
    NEAR_COLOR,
    SLACK_COLOR,
    TAUT_COLOR,
    scene_bounds,
    scenes_of,
)
from domain.state import State

GIF_SIZE = (1000, 560)
"""Default frame size [px] (width, height)."""
FRAME_SECONDS = 1.5
"""How long each frame shows; the last one three times as long."""


def gif_bytes(
    problem: Problem,
    states: Sequence[State],
    titles: Sequence[str],
    *,
    size: tuple[int, int] = GIF_SIZE,
    seconds: float = FRAME_SECONDS,
) -> bytes:
    """An animated GIF of ``states`` (one frame each, titled by ``titles``) as bytes.

    Raises ValueError if there are no states or the counts differ.
    """
    if not states or len(states) != len(titles):
        raise ValueError(f"need one title per state, got {len(states)} states, {len(titles)}")
    scenes = scenes_of(problem, states)
    box = scene_bounds(scenes)
    fig = Figure(figsize=(size[0] / DPI, size[1] / DPI), dpi=DPI)
    canvas = FigureCanvasAgg(fig)
    # the layout leaves room for the longest title, so that it is the same in every frame
    longest = max(titles, key=lambda t: t.count("\n"))
    state_figure(problem, states[0], longest, bounds=box, fig=fig, scene=scenes[0])
    views = list(fig.axes)  # the 3D view, the side view
    sides: list[dict[str, Any]] = [{}, {"title": "side view (x–z)", "labels": False}]
    # what does not change (axes, panes, ticks, legend) is drawn once, as the background
    for ax in views:
        _clear(ax)
    suptitle = fig.suptitle("", fontsize=11)
    canvas.draw()  # also fixes the 3D view's projection, which the frames reuse
    background = canvas.copy_from_bbox(fig.bbox)
    rgb = []
    for state, scene, title in zip(states, scenes, titles, strict=True):
        canvas.restore_region(background)
        for ax, kw in zip(views, sides, strict=True):
            draw_state(
                ax,
                problem,
                state,
                kw.get("title"),
                bounds=box,
                scene=scene,
                labels=kw.get("labels", True),
            )
            for artist in _dynamic(ax):
                if hasattr(artist, "do_3d_projection"):
                    artist.do_3d_projection()
                ax.draw_artist(artist)
            _clear(ax)
        suptitle.set_text(title)
        fig.draw_artist(suptitle)
        rgb.append(np.asarray(canvas.buffer_rgba())[..., :3].copy())
    palette = _palette(rgb)
    frames = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in rgb]
    ms = int(1000 * seconds)
    durations = [ms] * (len(frames) - 1) + [3 * ms]
    buffer = io.BytesIO()
    frames[0].save(
        buffer,
        format="GIF",
        save_all=True,
        append_images=frames[1:],
        duration=durations,
        loop=0,
        optimize=False,
    )
    return buffer.getvalue()


def _dynamic(ax: Any) -> list[Any]:
    """The artists of a state on ``ax``: lines, point collections, texts."""
    return [*ax.lines, *ax.collections, *ax.texts]


def _clear(ax: Any) -> None:
    for artist in _dynamic(ax):
        artist.remove()


def render_gif(
    problem: Problem,
    states: Sequence[State],
    titles: Sequence[str],
    path: str | Path,
    *,
    size: tuple[int, int] = GIF_SIZE,
    seconds: float = FRAME_SECONDS,
) -> Path:
    """Write the animated GIF of :func:`gif_bytes` to ``path``, atomically.

    Returns the path. Raises ValueError if there are no states or the counts differ; OSError
    propagates if the file cannot be written (it is then unchanged).
    """
    write_bytes_atomic(path, gif_bytes(problem, states, titles, size=size, seconds=seconds))
    return Path(path)


def _palette(frames: Sequence[np.ndarray]) -> Image.Image:
    """One palette for every frame: the scene's colours exactly, then the adaptive best for
    the rest. A few red legend pixels would otherwise be quantised away."""
    keys = [SLACK_COLOR, NEAR_COLOR, TAUT_COLOR, *CABLE_COLORS, "black", "white"]
    keys += [st.color for st in MARKER_STYLES.values()]
    exact = [round(255 * c) for key in dict.fromkeys(keys) for c in to_rgb(key)]
    montage = Image.fromarray(np.concatenate([f[::2, ::2] for f in frames]))
    rest = montage.quantize(256 - len(exact) // 3, method=Image.Quantize.MEDIANCUT)
    colors = (exact + (rest.getpalette() or []))[: 3 * 256]
    palette = Image.new("P", (1, 1))
    palette.putpalette(colors + [0] * (3 * 256 - len(colors)))
    return palette


def action_label(action: Action) -> str:
    """A short form of one action: ``grasp(m1, c1g1)``, ``clamp(m1→k1)``, …"""
    if isinstance(action, GraspCable):
        return f"grasp({action.manipulator}, {action.grip})"
    if isinstance(action, ClampCable):
        return f"clamp({action.manipulator}→{action.clamp})"
    if isinstance(action, RepositionManipulator):
        pos = ", ".join(f"{x:.2f}" for x in action.pose.position)
        return f"reposition({action.manipulator}→[{pos}])"
    return f"release({action.manipulator})"


def plan_titles(problem: Problem, plan: Plan, violations: Sequence[Violation]) -> list[str]:
    """One title per state of the replayed ``plan``, the initial state first: ``state K+1/N
    · after set K: …`` names the state's index and the action set (0-based) that led to it.

    ``violations`` are those of its report: each set's are summarised on a line below its
    actions, the end-of-plan ones (goal not clamped, manipulator still holding) on the last.
    """
    n = len(plan.action_sets)

    def during(step: int | None) -> list[Violation]:
        return [v for v in violations if v.step == step and v.kind not in _END_KINDS]

    titles = [f"{problem.name} · state 0/{n} · initial state" + _summary(during(INITIAL))]
    for k, actions in enumerate(plan.action_sets):
        head = f"{problem.name} · state {k + 1}/{n} · after set {k}: "
        head += ", ".join(action_label(a) for a in actions)
        titles.append("\n".join(textwrap.wrap(head, _WIDTH)) + _summary(during(k)))
    titles[-1] += _summary([v for v in violations if v.kind in _END_KINDS])
    titles[-1] += "\n" + _verdict(violations)
    return titles


def _verdict(violations: Sequence[Violation]) -> str:
    """ "plan valid", or which sets broke a rule."""
    if not violations:
        return "✓ plan valid"
    sets = sorted({v.step for v in violations if v.step is not None and v.step != INITIAL})
    where = [f"set {k}" for k in sets]
    if any(v.step == INITIAL for v in violations):
        where.insert(0, "initial state")
    if any(v.step is None for v in violations):
        where.append("end of plan")
    return f"✗ plan INVALID: {len(violations)} violations ({', '.join(where)})"


_END_KINDS = (ViolationKind.GOAL, ViolationKind.HOLDING)
_WIDTH = 100


def _summary(violations: Sequence[Violation]) -> str:
    """A line "✗ …" naming what ``violations`` broke, or '' when there are none."""
    notes: list[str] = []
    for v in violations:
        if v.kind is ViolationKind.PRECONDITION:
            note = f"not applied: {v.message}"
        elif v.kind is ViolationKind.INTERLINK:
            note = f"interlink {v.ids[0]} taut"
        elif v.kind is ViolationKind.REACH:
            note = f"{v.ids[0]} out of reach"
        elif v.kind is ViolationKind.GOAL:
            note = f"{v.ids[1]} not clamped"
        elif v.kind is ViolationKind.HOLDING:
            note = f"{v.ids[0]} still holds {v.ids[1]}"
        else:
            note = f"{v.ids[0]} {v.kind}"
        if note not in notes:
            notes.append(note)
    if not notes:
        return ""
    return "\n" + "\n".join(textwrap.wrap("✗ " + "; ".join(notes), _WIDTH))

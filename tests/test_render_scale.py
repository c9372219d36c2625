"""Rendering at scale (docs/render.md): the interactive view of a 10-cable plan stays small,
every state of it still shows every cable along its centreline, and the animation has a
frame per state with every cable in it. Sizes and facts, never times (bench/render.py)."""

from __future__ import annotations

import io
import json
import re
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from domain import GraspCable, Plan, ReleaseManipulator, load_problem, validate_plan
from domain.model import Problem
from domain.render.decimate import simplify
from domain.render.gif import gif_bytes, plan_titles
from domain.render.html import TOLERANCE, expand, html_text
from domain.render.scene import CABLE_COLORS, scene_bounds, scenes_of
from domain.state import State

K10 = Path(__file__).parents[1] / "problems" / "suites" / "scale" / "scale-0-k10.yaml"


@pytest.fixture(scope="module")
def replayed() -> tuple[Problem, list[State], list[str]]:
    """scale-0-k10 through grasps and releases of three cables: 7 states whose cables
    change their pieces."""
    problem = load_problem(K10)
    sets = []
    for m, c in (("m1", "c1"), ("m2", "c5"), ("m3", "c10")):
        grip = problem.cable(c).grip_points[1].id
        sets += [(GraspCable(m, c, grip),), (ReleaseManipulator(m),)]
    plan = Plan(problem.name, tuple(sets))
    report = validate_plan(problem, plan)
    return problem, list(report.states), plan_titles(problem, plan, report.violations)


def page_view(text: str) -> dict:
    found = re.search(r'<script type="application/json" id="dlotamp-data">(.*?)</script>', text)
    assert found is not None
    return json.loads(found.group(1))


def distance_to_polyline(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Distance (n,) of each point to the polyline ``line`` (m, 3)."""
    a, b = line[:-1], line[1:]
    ab = b - a
    t = np.einsum("nmk,mk->nm", points[:, None, :] - a[None], ab) / np.maximum(
        np.einsum("mk,mk->m", ab, ab), 1e-30
    )
    closest = a[None] + np.clip(t, 0, 1)[..., None] * ab[None]
    return np.linalg.norm(points[:, None, :] - closest, axis=2).min(axis=1)


def test_the_view_of_ten_cables_is_small(replayed: tuple[Problem, list[State], list[str]]) -> None:
    from plotly.offline import get_plotlyjs

    problem, states, titles = replayed
    text = html_text(problem, states, titles)
    data = len(text) - len(get_plotlyjs())
    assert data <= 60_000  # all 7 states (each state in full: over 1 MB)
    assert len(text) < 5_000_000


def test_every_state_of_the_view_shows_every_cable_on_its_centreline(
    replayed: tuple[Problem, list[State], list[str]],
) -> None:
    problem, states, titles = replayed
    view = page_view(html_text(problem, states, titles))
    scenes = scenes_of(problem, states)
    box = scene_bounds(scenes)
    # simplified to TOLERANCE of the size of the first state's scene, coordinates quantised
    allowed = TOLERANCE * float(np.max(box.hi - box.lo)) + 2 * view["quantum"]
    assert len(view["frames"]) == len(states)
    for k, scene in enumerate(scenes):
        traces = {t.get("name"): t for t in expand(view, k)}
        for cv in scene.cables:
            solid, taut = traces[f"cable {cv.id}"], traces[f"cable {cv.id} (taut piece)"]
            drawn = [
                np.array(
                    [xyz for xyz in zip(t["x"], t["y"], t["z"], strict=True) if None not in xyz]
                )
                for t in (solid, taut)
            ]
            line = np.concatenate([d for d in drawn if len(d)])
            assert len(line) >= 2 * len(cv.pieces)
            for piece in cv.pieces:
                assert distance_to_polyline(piece.points, line).max() <= allowed
        assert view["titles"][k] == titles[k].replace("\n", "<br>")


def test_the_animation_has_a_frame_per_state_with_every_cable(
    replayed: tuple[Problem, list[State], list[str]],
) -> None:
    problem, states, titles = replayed
    colours = {
        tuple(int(c[i : i + 2], 16) for i in (1, 3, 5)) for c in CABLE_COLORS[: len(problem.cables)]
    }
    with Image.open(io.BytesIO(gif_bytes(problem, states, titles, size=(800, 450)))) as im:
        assert getattr(im, "n_frames", 1) == len(states)
        for k in range(len(states)):
            im.seek(k)
            rgb = np.asarray(im.convert("RGB"))[: int(450 * 0.8)].reshape(-1, 3).astype(int)
            for colour in colours:  # above the legend: drawn cables of each colour
                assert (np.abs(rgb - np.array(colour)).sum(axis=1) < 6).sum() > 20, (k, colour)


def test_simplify_keeps_every_point_within_the_tolerance() -> None:
    s = np.linspace(0, np.pi, 400)
    arc = np.stack([np.cos(s), np.sin(s), 0.1 * s], axis=1)
    for tolerance in (1e-4, 1e-3, 1e-2):
        kept = simplify(arc, tolerance)
        assert (kept[0] == arc[0]).all() and (kept[-1] == arc[-1]).all()
        assert distance_to_polyline(arc, kept).max() <= tolerance
        # a chord of an arc of radius 1 and angle a deviates by 1 - cos(a/2) ~ a**2/8
        assert len(kept) <= np.pi / np.sqrt(8 * tolerance) * 2 + 2
    assert len(simplify(arc, 0.0)) == len(arc)
    line = np.stack([s, 2 * s, 0 * s], axis=1)
    assert len(simplify(line, 1e-9)) == 2

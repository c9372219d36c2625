"""Pictures (SPEC §5 ``dlotamp render``): paper Fig. 1 colours, PNG / GIF / HTML outputs.

Most tests draw states built by hand from straight-chord pieces (no shape solves), so that
the geometry of each picture is known exactly; the last ones replay the shipped example
plans through the real solver.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.colors import to_hex
from matplotlib.figure import Figure
from PIL import Image

from domain import (
    InputError,
    Plan,
    Problem,
    ReleaseManipulator,
    load_plan,
    load_problem,
    validate_plan,
)
from domain.checks import Violation
from domain.problem_io import problem_from_data
from domain.reading import read_document
from domain.render import draw_state, render, render_png
from domain.render.gif import plan_titles, render_gif
from domain.render.html import render_html, scene_traces
from domain.render.scene import SLACK_COLOR, TAUT_COLOR, scene_of
from domain.shapes import BC, BCKind, CableShape, Piece
from domain.state import ManipulatorState, State
from geometry import Pose

PROBLEMS = Path(__file__).parents[1] / "problems"
EXAMPLE = PROBLEMS / "two_cables.yaml"
X = np.array([1.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def problem() -> Problem:
    """The shipped example, without the initial shape solve (hand-built states only)."""
    return problem_from_data(read_document(EXAMPLE), str(EXAMPLE))


def chord_cable(cable_id: str, points: list[list[float]], arcs: list[float]) -> CableShape:
    """A cable drawn as straight chords through ``points`` at arc lengths ``arcs``."""
    poses = [Pose(np.array(p, float), X) for p in points]
    pieces = [
        Piece(arcs[i], arcs[i + 1], None, poses[i], poses[i + 1]) for i in range(len(arcs) - 1)
    ]
    return CableShape(cable_id, arcs[-1], tuple(pieces))


def hand_state(problem: Problem, lift: float = 0.0, clamped: dict[str, str] | None = None) -> State:
    """c1 and c2 as chords from their supports through midpoints at z = 1 (c1: 1 + lift).

    The interlink l1 (length 0.4) joins the midpoints, 0.3 m apart at ``lift`` 0: slack;
    taut once ``lift`` > 0.265. With ``clamped``, m1 holds c1 at its grip c1g1.
    """
    shapes = {
        "c1": chord_cable("c1", [[0, 0, 1], [1, 0, 1 + lift], [2, 0, 1]], [0, 1.5, 3]),
        "c2": chord_cable("c2", [[0, 0.3, 1], [1, 0.3, 1], [2, 0.3, 1]], [0, 1.5, 3]),
    }
    bcs = {
        c.id: tuple(BC(sp.s, sp.pose, BCKind.SUPPORT, str(j)) for j, sp in enumerate(c.supports))
        for c in problem.cables
    }
    mans = {m.id: ManipulatorState(m.id, m.pose) for m in problem.manipulators}
    if clamped:
        mid = Pose(np.array([1.0, 0.0, 1.0 + lift]), X)
        mans["m1"] = ManipulatorState("m1", mid, ("c1", "c1g1"))
    return State(bcs, mans, dict(clamped or {}), shapes)


def axes(projection: str | None) -> Axes:
    return Figure().add_subplot(projection=projection)


@pytest.mark.parametrize("projection", ["3d", None])
def test_slack_interlink_is_green_and_taut_is_red(problem: Problem, projection: str) -> None:
    slack = draw_state(axes(projection), problem, hand_state(problem, lift=0.0))
    taut = draw_state(axes(projection), problem, hand_state(problem, lift=0.5))
    assert to_hex(slack.interlinks["l1"].get_color()) == SLACK_COLOR
    assert to_hex(taut.interlinks["l1"].get_color()) == TAUT_COLOR
    # the red line joins the two midpoints: 0.3 m across, 0.5 m up
    line = taut.interlinks["l1"]
    data = line.get_data_3d() if projection else line.get_data()  # type: ignore[attr-defined]
    ends = np.array(data, float).T
    expected = np.array([[1, 0, 1.5], [1, 0.3, 1]] if projection else [[1, 1.5], [1, 1]])
    assert np.allclose(ends, expected)


def test_interlink_on_the_limit_is_taut(problem: Problem) -> None:
    # paper eq. (7) is strict: distance < length; sqrt(0.3² + lift²) = 0.4 at lift = √0.07
    drawn = draw_state(axes(None), problem, hand_state(problem, lift=float(np.sqrt(0.07)) + 1e-9))
    assert to_hex(drawn.interlinks["l1"].get_color()) == TAUT_COLOR


def test_clamps_in_use_and_manipulators_holding_are_told_apart(problem: Problem) -> None:
    free = draw_state(axes(None), problem, hand_state(problem))
    used = draw_state(axes(None), problem, hand_state(problem, clamped={"c1r1": "k1"}))
    assert "clamp_used" not in free.markers and len(free.markers["clamp_free"].get_offsets()) == 2
    # side view: offsets are (x, z); k1 and k2 are both at x=1, z=1.2
    assert np.allclose(used.markers["clamp_used"].get_offsets(), [[1.0, 1.2]])
    assert len(used.markers["clamp_free"].get_offsets()) == 1
    assert len(used.markers["manipulator_holding"].get_offsets()) == 1
    assert len(used.markers["manipulator_free"].get_offsets()) == 1
    assert len(free.markers["support"].get_offsets()) == 4


def test_cables_are_drawn_piece_by_piece_and_taut_pieces_dashed(problem: Problem) -> None:
    state = hand_state(problem)
    c1 = state.shapes["c1"]
    taut = Piece(1.5, 3.0, None, c1.pieces[1].start, c1.pieces[1].end, taut=True)
    shapes = {**state.shapes, "c1": CableShape("c1", 3.0, (c1.pieces[0], taut))}
    drawn = draw_state(axes("3d"), problem, State(state.bcs, state.manipulators, {}, shapes))
    assert [line.get_linestyle() for line in drawn.cables["c1"]] == ["-", "--"]
    assert [line.get_linestyle() for line in drawn.cables["c2"]] == ["-", "-"]
    assert drawn.cables["c1"][0].get_color() != drawn.cables["c2"][0].get_color()


def test_png_is_an_image_of_the_requested_size(problem: Problem, tmp_path: Path) -> None:
    path = render_png(problem, hand_state(problem), tmp_path / "s.png", "t", size=(640, 360))
    with Image.open(path) as im:
        assert im.format == "PNG" and im.size == (640, 360)


def test_gif_has_a_frame_per_state_and_keeps_the_red(problem: Problem, tmp_path: Path) -> None:
    states = [hand_state(problem, lift) for lift in (0.0, 0.2, 0.5)]
    titles = [f"step {k}" for k in range(3)]
    path = render_gif(problem, states, titles, tmp_path / "a.gif", size=(800, 450))
    red = np.array([int(TAUT_COLOR[i : i + 2], 16) for i in (1, 3, 5)])
    counts = []
    with Image.open(path) as im:
        assert getattr(im, "n_frames", 1) == 3 and im.size == (800, 450)
        for k in range(3):
            im.seek(k)
            rgb = np.asarray(im.convert("RGB")).reshape(-1, 3).astype(int)
            counts.append(int((np.abs(rgb - red).sum(axis=1) < 6).sum()))
    # the legend shows red in every frame; only the last frame has a red interlink too
    assert min(counts) > 0 and counts[2] > 3 * max(counts[:2])


def test_html_is_self_contained_with_every_cable_and_state(
    problem: Problem, tmp_path: Path
) -> None:
    states = [hand_state(problem, lift) for lift in (0.0, 0.5)]
    path = render_html(problem, states, ["first", "second\nline"], tmp_path / "v.html")
    text = path.read_text()
    assert not re.search(r"<script[^>]+src=[\"']?https?:", text)
    assert "Plotly.newPlot" in text and len(text) > 1_000_000  # plotly.js embedded
    for cable in problem.cables:
        assert f'"cable {cable.id}"' in text
    assert '"interlink l1 (slack)"' in text and '"interlink l1 (taut)"' in text
    assert "second\\u003cbr\\u003eline" in text  # the title's line break, JSON-escaped


def test_html_frames_replace_traces_one_for_one(problem: Problem) -> None:
    """The slider swaps each frame's traces in by position: same count and order always."""
    a = scene_traces(scene_of(problem, hand_state(problem)))
    b = scene_traces(scene_of(problem, hand_state(problem, 0.5, clamped={"c1r1": "k1"})))
    assert [t["type"] for t in a] == [t["type"] for t in b]
    names_a, names_b = [t.get("name") for t in a], [t.get("name") for t in b]
    assert names_a.index("interlink l1 (slack)") == names_b.index("interlink l1 (taut)")


def test_plan_titles_number_sets_like_the_validator(problem: Problem) -> None:
    plan = load_plan(PROBLEMS / "two_cables.invalid.plan.json")
    v = Violation("interlink", "interlink l1 is taut", 1, ("l1", "c1", "c2"))
    titles = plan_titles(problem, plan, [v])
    assert len(titles) == 5
    assert "state 0/4 · initial state" in titles[0]
    assert "state 2/4 · after set 1: clamp(m1→k1)" in titles[2]
    assert "interlink l1 taut" in titles[2]
    assert "taut" not in titles[1] and "plan INVALID" in titles[4]
    assert "plan valid" in plan_titles(problem, plan, [])[-1]


def test_render_rejects_unknown_formats_and_steps(problem: Problem, tmp_path: Path) -> None:
    with pytest.raises(InputError, match="unknown format"):
        render(problem, None, tmp_path / "x.jpg")
    with pytest.raises(InputError, match="out of range"):
        render(problem, None, tmp_path / "x.png", step=0)  # without a plan: -1 only
    plan = load_plan(PROBLEMS / "two_cables.plan.json")  # sets 0 and 1
    for step in (-2, 2):
        with pytest.raises(InputError, match="out of range"):
            render(problem, plan, tmp_path / "x.png", step=step)
    assert not list(tmp_path.iterdir())  # refused before writing anything


def test_step_k_is_the_state_after_set_k(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """``--step K`` draws what replaying sets 0..K gives (the validator's "set K" state);
    -1 the initial state; no step the final one. Compared as scene data, not pixels."""
    import domain.render as render_module
    from domain.actions import apply_set
    from domain.shapes import Mechanics
    from domain.state import initial_state

    real = load_problem(EXAMPLE)
    plan = load_plan(PROBLEMS / "two_cables.plan.json")
    mech = Mechanics(real)
    replayed = [initial_state(real, mech)]
    for k, actions in enumerate(plan.action_sets):
        after = apply_set(real, mech, replayed[-1], actions, k).state
        assert after is not None
        replayed.append(after)
    drawn: list[tuple[State, str]] = []

    def recording(problem: Problem, state: State, title: str = "", **kw: object) -> bytes:
        drawn.append((state, title))
        return b"png"

    monkeypatch.setattr(render_module, "png_bytes", recording)
    for step, expected in ((-1, 0), (0, 1), (1, 2), (None, 2)):
        drawn.clear()
        render(real, plan, tmp_path / "s.png", step)
        (state, title), want = drawn[0], replayed[expected]
        assert state.clamped == want.clamped
        assert {m.id: m.holding for m in state.manipulators.values()} == {
            m.id: m.holding for m in want.manipulators.values()
        }
        got, ref = scene_of(real, state), scene_of(real, want)
        assert [m.kind for m in got.markers] == [m.kind for m in ref.markers]
        for a, b in zip(got.cables, ref.cables, strict=True):
            for pa, pb in zip(a.pieces, b.pieces, strict=True):
                np.testing.assert_allclose(pa.points, pb.points, atol=1e-6)
        assert ("initial state" if expected == 0 else f"after set {expected - 1}:") in title
    # the states differ: set 0 grasps (manipulators holding), set 1 clamps
    assert replayed[1].clamped == {} and len(replayed[2].clamped) == 2
    assert all(m.holding for m in replayed[1].manipulators.values())


def test_render_replays_a_plan_into_png_gif_and_html(tmp_path: Path) -> None:
    real = load_problem(EXAMPLE)
    plan = load_plan(PROBLEMS / "two_cables.plan.json")
    written = render(real, plan, tmp_path / "out")
    assert [p.name for p in written] == ["out.png", "out.gif", "out.html"]
    with Image.open(written[1]) as im:
        assert getattr(im, "n_frames", 1) == len(plan.action_sets) + 1
    assert "c1" in written[2].read_text()


def test_a_failing_set_still_renders_with_the_state_unchanged(tmp_path: Path) -> None:
    real = load_problem(EXAMPLE)
    plan = Plan(real.name, ((ReleaseManipulator("m1"),),))  # m1 holds nothing
    report = validate_plan(real, plan)
    assert report.states[1] is report.states[0]
    written = render(real, plan, tmp_path / "fail.gif")
    with Image.open(written[0]) as im:
        assert getattr(im, "n_frames", 1) == 2
    titles = plan_titles(real, plan, report.violations)
    assert "not applied: release(m1): holds nothing" in titles[1]

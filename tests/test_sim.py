"""``dlotamp simulate``: the MuJoCo scene, static agreement, the plans' verdicts
(docs/simulation.md). Skipped when MuJoCo is not installed, except the tests of the
missing-MuJoCo path and of the pure layout arithmetic."""

from __future__ import annotations

import json
import math
import pickle
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from domain import Plan, load_plan, load_problem, validate_plan
from domain.model import Problem
from domain.validate import Report
from geometry import Pose, RodParams, solve_segment
from tamp.cli import main
from tamp.sim import INSTALL_HINT
from tamp.sim.layout import (
    MAX_SPAN_ELEMENTS,
    PIECE_ELEMENTS,
    SNAP_TOLERANCE,
    CableLayout,
    Span,
    bc_arcs,
    cable_layout,
    element_names,
    shortest_piece,
    snap_offset,
    span_elements,
)
from tamp.sim.model import SimModel
from tamp.sim.report import EventKind, SimReport, SimStatus
from tamp.sim.run import SimOptions, simulate_plan
from tamp.sim.scene import GRAVITY, RADIUS, WeldKind, build_scene
from tamp.suite.rows import Row, RowStatus, format_table, row_from_data

ROOT = Path(__file__).parents[1]
TWO = ROOT / "problems" / "two_cables.yaml"
INVALID = ROOT / "problems" / "two_cables.invalid.plan.json"
VALID = ROOT / "problems" / "two_cables.plan.json"

HEAVY = """format: dlotamp-problem/1
name: heavy
cables:
  - id: c
    length: 2.0
    bending_stiffness: 0.08
    torsional_stiffness: 0.06
    weight: 1.5
    supports:
      - {s: 0.0, pose: {position: [0, 0, 1], tangent: [1, 0, 0]}}
      - {s: 2.0, pose: {position: [1.2, 0, 1], tangent: [1, 0, 0]}}
goal: []
"""


def test_layout_centres_elements_on_multiples_of_ds() -> None:
    lay = CableLayout("c", 3.0, (Span("C0S0", 0.0, 3.0, 40),))
    ds = 3.0 / 40
    k, offset = lay.locate(np.array([0.0, 3.0, 7 * ds + 0.3 * ds, 7 * ds - 0.3 * ds]))
    assert k.tolist() == [0, 40, 7, 7]
    assert np.allclose(offset, [ds / 2, ds / 2, 0.8 * ds, 0.2 * ds])
    assert lay.node_s[0] == 0.0 and math.isclose(lay.node_s[-1], 3.0)


def test_a_cable_is_cut_into_spans_at_its_interior_supports() -> None:
    lay = CableLayout("c", 3.0, (Span("a", 0.0, 1.0, 10), Span("b", 1.0, 2.0, 10)))
    assert lay.elements == 20 and lay.first_nodes == [0, 11]
    assert len(lay.node_s) == 22 and math.isclose(lay.node_s[10], lay.node_s[11])
    # the support at s = 1 goes to the span that starts there; inside a span, its own ds
    k, offset = lay.locate(np.array([1.0, 0.93, 1.25, 3.0]))
    assert k.tolist() == [11, 9, 12, 21]
    assert np.allclose(offset, [0.1, 0.08, 0.15, 0.1])
    assert np.allclose(lay.node_ds, [0.1] * 11 + [0.2] * 11)
    assert element_names(lay)[:2] == ["aB_first", "aB_1"] and element_names(lay)[-1] == "bB_last"


def test_spans_resolve_the_shortest_piece_and_snap_the_welds_onto_centres() -> None:
    problem = load_problem(ROOT / "problems" / "paper_3x2.yaml")
    for cable in problem.cables:
        for minimum in (20, 40):
            lay = cable_layout(cable, "C", minimum)
            inner = [sp.s for sp in cable.supports if 0 < sp.s < cable.length]
            assert [sp.start for sp in lay.spans[1:]] == sorted(inner)
            for span in lay.spans:
                assert span.elements <= MAX_SPAN_ELEMENTS
                assert span.ds <= max(cable.length / minimum, shortest_piece(cable) / 16) * 1.01
                local = [s - span.start for s in bc_arcs(cable)]
                local = [s for s in local if -1e-9 <= s <= span.length + 1e-9]
                assert snap_offset(span.length, span.elements, local) <= SNAP_TOLERANCE
            assert shortest_piece(cable) / lay.node_ds.max() >= PIECE_ELEMENTS - 1e-9
    # the first good count in the range is taken; a span without inner welds keeps its count
    n = span_elements(5.04, [0.0, 0.42, 5.04], 40)
    assert 40 < n <= 48 and snap_offset(5.04, n, [0.42]) <= SNAP_TOLERANCE
    assert all(snap_offset(5.04, m, [0.42]) > SNAP_TOLERANCE for m in range(40, n))
    assert span_elements(2.0, [0.0, 2.0], 40) == 40
    assert span_elements(2.0, [0.0, 2.0], 10 * MAX_SPAN_ELEMENTS) == MAX_SPAN_ELEMENTS
    assert snap_offset(5.04, 40, [0.42]) == pytest.approx(1 / 3)


def test_cli_exits_2_with_the_install_line_without_mujoco(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "mujoco", None)  # `import mujoco` raises ImportError
    code = main(["simulate", str(TWO), str(VALID)])
    err = capsys.readouterr().err
    assert code == 2
    assert INSTALL_HINT in err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_cli_refuses_bad_options() -> None:
    for args in (["--elements", "1"], ["--speed", "0"], ["--speed", "nan"]):
        with pytest.raises(SystemExit) as exc:
            main(["simulate", str(TWO), str(VALID), *args])
        assert exc.value.code == 2


def yaml_problem(text: str) -> Problem:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "p.yaml"
        path.write_text(text)
        return load_problem(path)


def test_bench_simulate_exits_2_with_the_install_line_without_mujoco(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "mujoco", None)
    code = main(["bench", str(TWO), "--simulate", "-q"])
    err = capsys.readouterr().err
    assert code == 2 and INSTALL_HINT in err and "--simulate" in err
    assert "Traceback" not in err


def test_sim_valid_round_trips_through_a_results_row() -> None:
    row = Row(
        file="p.yaml",
        problem="p",
        planner="heuristic",
        seed=0,
        status=RowStatus.SOLVED,
        success=True,
        valid=True,
        motion_valid=True,
        time_s=1.0,
        sim_valid=False,
    )
    assert row_from_data(json.loads(json.dumps(row.to_data())), "r") == row
    data = row.to_data()
    del data["sim_valid"]  # a row of a run without --simulate
    assert row_from_data(data, "r").sim_valid is None
    with pytest.raises(ValueError, match="sim_valid"):
        row_from_data({**row.to_data(), "sim_valid": 1}, "results.jsonl: line 3")
    assert "sim" in format_table([row]).splitlines()[0]
    assert "sim" not in format_table([replace(row, sim_valid=None)]).splitlines()[0]


@pytest.fixture(scope="module")
def mj() -> object:
    """MuJoCo, or the test is skipped (the library imports it only when a scene compiles)."""
    return pytest.importorskip("mujoco")


def test_scene_of_two_cables_builds(mj: object) -> None:
    problem = load_problem(TWO)
    scene = build_scene(problem, 20)
    sim = SimModel(scene)
    m = sim.model
    for cable in problem.cables:
        ids = sim.bodies[cable.id]
        lay = scene.layouts[cable.id]
        assert lay.elements >= 20 and len(ids) == len(lay.node_s)
        # the overhanging halves carry nothing: the cable weighs w·L
        assert math.isclose(
            m.body_mass[ids].sum() * GRAVITY, cable.weight * cable.length, rel_tol=1e-6
        )
    kinds = [w.kind for w in scene.welds]
    assert kinds.count(WeldKind.SUPPORT) == 4
    assert kinds.count(WeldKind.CLAMP) == 2
    assert kinds.count(WeldKind.GRASP) == 2 * 4  # (manipulator, grip) pairs
    active = {w.name for w in scene.welds if sim.data.eq_active[sim.eq[w.name]]}
    assert active == {w.name for w in scene.welds if w.kind == WeldKind.SUPPORT}
    # the plugin's moduli give back EI and GJ through the stated radius
    c = problem.cables[0]
    bend = float(scene.xml.split('key="bend" value="')[1].split('"')[0])
    twist = float(scene.xml.split('key="twist" value="')[1].split('"')[0])
    assert math.isclose(bend * math.pi * RADIUS**4 / 4, c.bending_stiffness, rel_tol=1e-9)
    assert math.isclose(twist * math.pi * RADIUS**4 / 2, c.torsional_stiffness, rel_tol=1e-9)


def test_heavy_clamped_cable_settles_near_solve_segment(mj: object, tmp_path: Path) -> None:
    path = tmp_path / "heavy.yaml"
    path.write_text(HEAVY)
    problem = load_problem(path)
    cable = problem.cables[0]
    assert cable.weight * cable.length**3 / cable.bending_stiffness == pytest.approx(150)
    shape = solve_segment(
        Pose([0, 0, 1], [1, 0, 0]),
        Pose([1.2, 0, 1], [1, 0, 0]),
        RodParams(cable.length, cable.bending_stiffness, cable.torsional_stiffness, cable.weight),
    )
    seen: dict[str, np.ndarray] = {}

    def keep(k: int, sim: SimModel) -> None:
        seen["line"] = sim.centreline("c")
        seen["s"] = sim.scene.layouts["c"].node_s

    rep = simulate_plan(problem, Plan(problem.name, ()), on_set_end=keep)
    assert rep.sets[0].settled
    diff = np.linalg.norm(seen["line"] - shape.points(seen["s"]), axis=1).max()
    assert diff <= 0.005 * cable.length
    assert rep.sets[0].cables[0].centreline_diff == pytest.approx(diff, abs=1e-9)


def test_settling_drag_leaves_the_equilibrium_where_it_is(mj: object, tmp_path: Path) -> None:
    path = tmp_path / "heavy.yaml"
    path.write_text(HEAVY)
    problem = load_problem(path)
    lines = {}
    for drag in (0.0, 2.0):

        def keep(k: int, sim: SimModel, drag: float = drag) -> None:
            lines[drag] = sim.centreline("c")

        rep = simulate_plan(
            problem, Plan(problem.name, ()), SimOptions(settle_drag=drag), on_set_end=keep
        )
        assert rep.sets[0].settled
    # damping vanishes at rest: the two settle to the same shape within the sim's own
    # resolution (the settled shape of the soft welds varies with the path by ~0.3 mm)
    assert np.linalg.norm(lines[0.0] - lines[2.0], axis=1).max() <= 1e-3


@pytest.fixture(scope="module")
def invalid_run(mj: object) -> tuple[Report, SimReport]:
    problem = load_problem(TWO)
    plan = load_plan(INVALID)
    opts = SimOptions(elements=20, speed=0.5, stop_at_first=True)
    return validate_plan(problem, plan), simulate_plan(problem, plan, opts)


def test_invalid_plan_is_invalid_in_the_sim_at_the_validators_set_and_interlink(
    invalid_run: tuple[Report, SimReport],
) -> None:
    report, sim = invalid_run
    first = next(v for v in report.violations if v.kind == "interlink")
    assert sim.status is SimStatus.INVALID
    event = sim.events[0]
    assert event.kind is EventKind.INTERLINK
    assert (event.step, event.ids[0]) == (first.step, first.ids[0]) == (1, "l1")
    assert event.values["distance"] >= event.values["limit"]


def test_sim_report_pickles_and_is_json(invalid_run: tuple[Report, SimReport]) -> None:
    _, sim = invalid_run
    again = pickle.loads(pickle.dumps(sim))
    assert again == sim
    data = json.loads(json.dumps(sim.to_data(), allow_nan=False))
    assert data["status"] == "invalid" and data["validator_valid"] is False
    assert [s["set"] for s in data["sets"]] == [-1, 0, 1]


@pytest.mark.slow
def test_valid_plan_is_valid_in_the_sim_and_writes_its_outputs(
    mj: object, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "sim"
    code = main(["simulate", str(TWO), str(VALID), "-o", str(out), "--json", "-q"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["valid"] and data["agrees"]
    for row in data["sets"]:
        for link in row["interlinks"]:
            assert link["max_distance"] < link["limit"]
        for cable in row["cables"]:
            assert cable["centreline_diff"] <= 0.005 * 3.0
    for name in ("simulation.json", "interlinks.png", "scene.xml"):
        assert (out / name).stat().st_size > 0
    assert sorted(p.name for p in (out / "frames").iterdir()) == [
        "set_-1.png",
        "set_0.png",
        "set_1.png",
    ]
    assert data["frames"]["renderer"] in ("mujoco offscreen", "project renderer")


@pytest.mark.slow
def test_invalid_plan_full_run_exits_1(mj: object) -> None:
    code = main(["simulate", str(TWO), str(INVALID), "--elements", "20", "--speed", "0.3", "-q"])
    assert code == 1


def test_bench_simulate_runs_the_plan_in_mujoco_in_the_worker(
    mj: object, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "heavy.yaml"
    path.write_text(HEAVY)
    code = main(["bench", str(path), "--simulate", "--json", "-q"])
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert code == 0 and len(rows) == 1
    # nothing to do: the empty plan holds in the sim as in the validator
    assert rows[0]["valid"] is True and rows[0]["sim_valid"] is True


def test_a_simulation_task_pickles_and_extends_the_hard_limit() -> None:
    from tamp.planning import PlannerConfig
    from tamp.suite.executors import ExecutorOptions
    from tamp.suite.task import SimCheck, make_task

    problem = load_problem(TWO)
    task = make_task(str(TWO), problem, "heuristic", PlannerConfig(time_limit_s=10.0))
    sim_task = replace(task, simulate=SimCheck())
    assert pickle.loads(pickle.dumps(sim_task)) == sim_task
    options = ExecutorOptions()
    plain, simulated = options.hard_limit(task), options.hard_limit(sim_task)
    assert plain is not None and simulated is not None
    assert simulated == pytest.approx(plain + SimCheck().budget_s)

"""Planning by interlink components (tamp.decompose): sub-problems, merging, independence.

The test problems put two copies of ``two_cables.yaml`` (a pair that needs two clamps in one
set) 5 m apart: two components, each planned alone and merged into shared action sets.
"""

from __future__ import annotations

import copy
import json
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from conftest import CliRunner

from domain import load_problem, validate_plan
from domain.graph import components
from domain.model import Problem
from domain.plan import ClampCable, GraspCable, Plan, ReleaseManipulator, RepositionManipulator
from domain.problem_io import problem_from_data
from domain.shapes import Mechanics
from geometry import Pose
from tamp.decompose import (
    FOREVER,
    Busy,
    busy_intervals,
    combined_stats,
    component_problem,
    merge_plans,
    plan_by_components,
)
from tamp.planner import Deadline, PlannerConfig, PlanResult, PlanStatus, get_planner, plan

ROOT = Path(__file__).parents[1]
SHIFT_Y = 5.0


def _shifted(data: dict[str, Any], tag: str, dy: float) -> dict[str, Any]:
    """``two_cables.yaml``'s data with ids prefixed by ``tag`` and positions moved by dy."""
    out = copy.deepcopy(data)

    def move(pose: dict[str, Any]) -> None:
        pose["position"][1] += dy

    for k in out["clamps"]:
        k["id"] = tag + k["id"]
        move(k["pose"])
    for c in out["cables"]:
        c["id"] = tag + c["id"]
        for g in c["grip_points"]:
            g["id"] = tag + g["id"]
        for r in c["reference_points"]:
            r["id"], r["clamp"] = tag + r["id"], tag + r["clamp"]
        for s in c["supports"]:
            move(s["pose"])
    for m in out["manipulators"]:
        m["id"] = tag + m["id"]
        move(m["pose"])
    for link in out["interlinks"]:
        link["id"] = tag + link["id"]
        for end in link["between"]:
            end["cable"] = tag + end["cable"]
    return out


def two_pairs_data(arms: str = "both", reach: float | None = None) -> dict[str, Any]:
    """Two ``two_cables`` pairs, A at y = 0 and B at y = 5 m. ``arms``: 'both' keeps the
    four manipulators (two beside each pair), 'a' only A's two. With ``reach`` every
    manipulator's workspace is the ball of that radius around its initial position."""
    data = yaml.safe_load((ROOT / "problems" / "two_cables.yaml").read_text())
    a, b = _shifted(data, "a", 0.0), _shifted(data, "b", SHIFT_Y)
    merged = dict(a, name="two-pairs")
    for key in ("clamps", "cables", "interlinks"):
        merged[key] = a[key] + b[key]
    merged["manipulators"] = a["manipulators"] + (b["manipulators"] if arms == "both" else [])
    if reach is not None:
        for m in merged["manipulators"]:
            m["reach"] = {"center": list(m["pose"]["position"]), "radius": reach}
    return merged


def two_pairs(arms: str = "both", reach: float | None = None) -> Problem:
    """The problem of :func:`two_pairs_data`."""
    return problem_from_data(two_pairs_data(arms, reach), "<two-pairs>")


def _cables_of(plan: Plan, problem: Problem, cables: frozenset[str]) -> list[tuple[Any, ...]]:
    """The sets of ``plan`` restricted to actions on ``cables`` (by the validator's replay
    of who holds what), empty sets dropped."""
    holding: dict[str, str] = {}
    out = []
    for actions in plan.action_sets:
        mine = []
        for a in actions:
            if isinstance(a, GraspCable):
                holding[a.manipulator] = a.cable
            cable = a.cable if isinstance(a, GraspCable | ClampCable) else holding[a.manipulator]
            if cable in cables:
                mine.append(a)
            if isinstance(a, ClampCable | ReleaseManipulator):
                holding.pop(a.manipulator, None)
        if mine:
            out.append(tuple(mine))
    return out


def _same_up_to_renaming(got: list[tuple[Any, ...]], want: Plan) -> bool:
    """True when ``got`` is ``want``'s sets with manipulators renamed one-to-one."""
    if len(got) != len(want.action_sets):
        return False
    rename: dict[str, str] = {}
    for g_set, w_set in zip(got, want.action_sets, strict=True):
        if len(g_set) != len(w_set):
            return False
        for g, w in zip(g_set, w_set, strict=True):
            if rename.setdefault(w.manipulator, g.manipulator) != g.manipulator:
                return False
            fields = [f for f in type(w).__slots__ if f not in ("manipulator", "action")]
            if type(g) is not type(w) or any(getattr(g, f) != getattr(w, f) for f in fields):
                return False
    return len(set(rename.values())) == len(rename)


def test_component_problems_partition_the_problem() -> None:
    problem = load_problem(ROOT / "problems/suites/families/scale-102.yaml")
    parts = components(problem)
    subs = [component_problem(problem, cables) for cables in parts]
    assert len(subs) == 9
    assert sorted(c.id for s in subs for c in s.cables) == sorted(c.id for c in problem.cables)
    assert sorted(i.id for s in subs for i in s.interlinks) == sorted(
        i.id for i in problem.interlinks
    )
    assert sum(len(s.goal) for s in subs) == len(problem.goal)
    for sub, cables in zip(subs, parts, strict=True):
        assert {c.id for c in sub.cables} == cables
        assert sub.manipulators == problem.manipulators
        assert components(sub) == [cables]
        own = {r.clamp for c in sub.cables for r in c.reference_points}
        assert own <= {k.id for k in sub.clamps}
    with pytest.raises(ValueError, match="leaves the component"):
        component_problem(problem, frozenset([next(iter(parts[0]))]) | parts[1])


def test_busy_intervals_span_grasp_to_clamp() -> None:
    pose = Pose([0.0, 0.0, 1.0], [1.0, 0.0, 0.0])
    sets = (
        (GraspCable("m1", "c1", "g1"),),
        (RepositionManipulator("m1", pose), RepositionManipulator("m2", pose)),
        (ClampCable("m1", "c1", "k1"), GraspCable("m2", "c2", "g2")),
        (ReleaseManipulator("m2"),),
        (GraspCable("m1", "c2", "g3"),),
    )
    got = busy_intervals(sets)
    assert got == [Busy("m1", 0, 2), Busy("m2", 1, 1), Busy("m2", 2, 3), Busy("m1", 4, FOREVER)]


def test_merged_plan_validates_and_runs_components_side_by_side() -> None:
    problem = two_pairs()
    result = plan(problem, "heuristic", PlannerConfig(time_limit_s=60))
    assert result.status is PlanStatus.SOLVED and result.plan is not None
    assert result.stats["components"] == 2
    assert validate_plan(problem, result.plan, motion_samples=5).valid
    parts = components(problem)
    alone = [
        plan(component_problem(problem, cables), "heuristic", PlannerConfig(time_limit_s=60))
        for cables in parts
    ]
    assert all(r.plan is not None for r in alone)
    sequential = sum(len(r.plan.action_sets) for r in alone if r.plan is not None)
    # four arms: the second pair runs beside the first, not after it
    assert len(result.plan.action_sets) < sequential
    assert result.stats["action_sets"] == len(result.plan.action_sets)
    for cables, r in zip(parts, alone, strict=True):
        assert r.plan is not None
        assert _same_up_to_renaming(_cables_of(result.plan, problem, cables), r.plan)


def test_a_merged_plans_first_plan_counts_from_the_start_of_the_whole_run() -> None:
    result = plan(two_pairs(), "tamp", PlannerConfig(time_limit_s=60))
    assert result.status is PlanStatus.SOLVED and result.plan is not None
    stats = result.stats
    assert stats["components"] == 2
    # the components' own clocks start with each of them: their sums would mean nothing
    assert "incumbent_ms" not in stats and "search_plan_ms" not in stats
    assert 0 < stats["first_plan_ms"] <= 1000 * stats["time_s"] + 1


def test_a_components_plan_does_not_depend_on_the_others() -> None:
    """Component A planned inside the two-pair problem equals A planned as a problem of
    its own (built from the file alone), up to manipulator names."""
    problem = two_pairs()
    data = yaml.safe_load((ROOT / "problems" / "two_cables.yaml").read_text())
    alone_problem = problem_from_data(_shifted(data, "a", 0.0), "<a>")
    alone = plan(alone_problem, "heuristic", PlannerConfig(time_limit_s=60))
    merged = plan(problem, "heuristic", PlannerConfig(time_limit_s=60))
    assert alone.plan is not None and merged.plan is not None
    a_cables = frozenset(c.id for c in alone_problem.cables)
    assert _same_up_to_renaming(_cables_of(merged.plan, problem, a_cables), alone.plan)


@pytest.mark.parametrize(
    ("arms", "reach", "sets"),
    [
        ("both", None, 2),  # four arms: both pairs at once
        ("a", None, 4),  # two arms in all: one pair after the other
    ],
)
def test_merge_respects_arms_and_their_reach(arms: str, reach: float | None, sets: int) -> None:
    problem = two_pairs(arms, reach)
    result = plan(problem, "heuristic", PlannerConfig(time_limit_s=60))
    assert result.plan is not None
    assert len(result.plan.action_sets) == sets
    report = validate_plan(problem, result.plan, motion_samples=5)
    assert report.valid, [v.message for v in report.violations]


@pytest.mark.parametrize(("stand_in_reach", "sets"), [(2.0, 4), (None, 2)])
def test_a_stand_in_must_reach_what_it_takes_over(stand_in_reach: float | None, sets: int) -> None:
    """Both pairs are planned with arms x1, x2 (no reach limit); y1, y2 may stand in only
    if they reach: limited to pair A's area they cannot take B's plan, and the merge waits."""
    base = two_pairs()
    data = yaml.safe_load((ROOT / "problems" / "two_cables.yaml").read_text())
    arms = []
    for tag, m in zip(("x1", "x2", "y1", "y2"), [*data["manipulators"]] * 2, strict=True):
        arm: dict[str, Any] = {"id": tag, "pose": m["pose"]}
        if tag.startswith("y") and stand_in_reach is not None:
            arm["reach"] = {"center": list(m["pose"]["position"]), "radius": stand_in_reach}
        arms.append(arm)
    problem = replace(
        base,
        manipulators=problem_from_data(
            {
                **yaml.safe_load((ROOT / "problems" / "two_cables.yaml").read_text()),
                "manipulators": arms,
            },
            "<arms>",
        ).manipulators,
    )
    planner = get_planner("heuristic")
    parts = []
    for cables in components(problem):
        sub = component_problem(problem, cables)
        x_only = replace(sub, manipulators=sub.manipulators[:2])
        sub_plan = planner(x_only, PlannerConfig(time_limit_s=60)).plan
        assert sub_plan is not None
        assert {a.manipulator for s in sub_plan.action_sets for a in s} == {"x1", "x2"}
        parts.append((sub, sub_plan))
    merged = merge_plans(problem, parts)
    assert merged is not None and len(merged.action_sets) == sets
    report = validate_plan(problem, merged, motion_samples=5)
    assert report.valid, [v.message for v in report.violations]


def test_tamp_plans_by_components_too() -> None:
    problem = two_pairs()
    result = plan(problem, "tamp", PlannerConfig(time_limit_s=60))
    assert result.plan is not None and result.stats["components"] == 2
    assert validate_plan(problem, result.plan, motion_samples=5).valid
    whole = plan(problem, "tamp", PlannerConfig(time_limit_s=60, decompose=False))
    assert whole.plan is not None and "components" not in whole.stats
    assert validate_plan(problem, whole.plan, motion_samples=5).valid


def test_a_failing_component_ends_the_run_with_its_status() -> None:
    problem = two_pairs("a")
    calls: list[list[str]] = []

    deadlines: list[Deadline | None] = []

    def one_arm_short(
        sub: Problem, config: PlannerConfig, *, deadline: Deadline | None = None
    ) -> PlanResult:
        calls.append([c.id for c in sub.cables])
        deadlines.append(deadline)
        if sub.cables[0].id.startswith("b"):
            return PlanResult(None, PlanStatus.NO_PLAN, "no luck", {"expansions": 3})
        return get_planner("heuristic")(sub, config, deadline=deadline)

    run = Deadline.after(60)
    config = PlannerConfig(time_limit_s=60)
    result = plan_by_components(problem, one_arm_short, config, run)
    # every component shares the run's clock: a Deadline no later than the run's, and the
    # config (whose time_limit_s names the whole budget) is passed on unchanged
    assert all(d is not None and d.end <= run.end for d in deadlines)
    assert result.status is PlanStatus.NO_PLAN and result.plan is None
    assert result.reason.startswith("component 2/2 (bc1, bc2): ")
    assert calls == [["ac1", "ac2"], ["bc1", "bc2"]]
    assert result.stats["components"] == 2 and result.stats["action_sets"] == 0


def test_combined_stats() -> None:
    got = combined_stats(
        [
            {"seed": 3, "time_s": 1.0, "shape_memo_size": 5, "symbolic_plan": ["(a)"], "x": "p"},
            {"seed": 3, "time_s": 2.0, "shape_memo_size": 9, "symbolic_plan": ["(b)"], "x": "q"},
        ]
    )
    assert got == {
        "seed": 3,
        "time_s": 3.0,
        "shape_memo_size": 9,
        "symbolic_plan": ["(a)", "(b)"],
        "x": "p",
    }


def test_one_component_is_planned_as_it_is() -> None:
    problem = load_problem(ROOT / "problems" / "two_cables.yaml")
    seen: list[Problem] = []

    handed: list[Deadline | None] = []

    def spy(sub: Problem, config: PlannerConfig, *, deadline: Deadline | None = None) -> PlanResult:
        seen.append(sub)
        handed.append(deadline)
        return PlanResult(None, PlanStatus.NO_PLAN, "x")

    run = Deadline.after(60)
    plan_by_components(problem, spy, PlannerConfig(), run)
    assert seen == [problem] and seen[0] is problem
    assert handed == [run]  # the run's own deadline, not seconds turned back into one


def test_cli_plans_by_components_unless_told_not_to(tmp_path: Path, run_cli: CliRunner) -> None:
    problem_file = tmp_path / "two_pairs.yaml"
    problem_file.write_text(yaml.safe_dump(two_pairs_data()))
    sets = {}
    for flag in ((), ("--no-decompose",)):
        out = tmp_path / f"plan{len(flag)}.json"
        done = run_cli("plan", problem_file, "-o", out, "--json", *flag)
        assert done.returncode == 0, done.stderr
        doc = json.loads(done.stdout)
        assert ("components" in doc["stats"]) == (not flag)
        sets[flag] = doc["stats"]["action_sets"]
        assert run_cli("validate", problem_file, out, "--motion-samples", "5").returncode == 0
    assert sets[()] == 2


def test_a_network_replays_inside_the_problem_exactly_as_alone() -> None:
    """Each interlink network moves on its own sub-step grid and has its own similarity
    cache (domain.actions.apply_set, Mechanics.cache_of), so its shapes after every set of
    a merged plan are bit for bit those of its plan replayed alone, though pair B's clamps
    sit higher (longer motions, more sub-steps) and B's solves come first in the cache."""
    data = two_pairs_data()
    for k in data["clamps"]:
        if k["id"].startswith("b"):
            k["pose"]["position"][2] += 0.6
    problem = problem_from_data(data, "<two-pairs>")
    result = plan(problem, "heuristic", PlannerConfig(time_limit_s=60))
    assert result.plan is not None and len(result.plan.action_sets) == 2
    mech = Mechanics(problem)
    merged = validate_plan(problem, result.plan, motion_samples=5, mechanics=mech)
    assert merged.valid
    for cables in components(problem):
        sub = component_problem(problem, cables)
        alone_plan = plan(sub, "heuristic", PlannerConfig(time_limit_s=60)).plan
        assert alone_plan is not None
        alone_mech = Mechanics(sub)
        alone = validate_plan(sub, alone_plan, motion_samples=5, mechanics=alone_mech)
        # the same sub-steps: as many solves of each cable as alone (15 vs 20 sub-steps)
        assert {c: mech.cable_solves[c] for c in cables} == alone_mech.cable_solves
        for got, want in zip(merged.states, alone.states, strict=True):
            for c in cables:
                s = [0.1 * i for i in range(31)]
                assert np.array_equal(got.shapes[c].points(s), want.shapes[c].points(s)), c


def test_a_merged_plan_that_does_not_validate_falls_back_to_the_concatenation(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import tamp.decompose as decompose

    def broken(problem: Problem, parts: Any) -> Plan:  # every component's sets reversed
        return Plan(problem.name, tuple(s for _, p in parts for s in reversed(p.action_sets)))

    monkeypatch.setattr(decompose, "merge_plans", broken)
    problem = two_pairs()
    result = plan(problem, "heuristic", PlannerConfig(time_limit_s=60))
    assert result.plan is not None and result.stats["merge_fallbacks"] == 1
    assert len(result.plan.action_sets) == 4  # one pair after the other
    assert validate_plan(problem, result.plan, motion_samples=5).valid
    monkeypatch.undo()
    assert plan(problem, "heuristic", PlannerConfig()).stats["merge_fallbacks"] == 0


def test_optimize_also_searches_the_whole_problem_and_keeps_the_better_plan() -> None:
    problem = two_pairs()
    seen: list[int] = []
    short = Plan(problem.name, ((GraspCable("am1", "ac1", "ac1g1"),),))

    def planner(
        sub: Problem, config: PlannerConfig, *, deadline: Deadline | None = None
    ) -> PlanResult:
        seen.append(len(sub.cables))
        if len(sub.cables) == 4:  # the whole problem: pretend it found a shorter plan
            return PlanResult(short, PlanStatus.SOLVED, "", {"action_sets": 1})
        return get_planner("heuristic")(sub, config, deadline=deadline)

    config = PlannerConfig(time_limit_s=20, optimize=True)
    result = plan_by_components(problem, planner, config)
    assert seen == [2, 2, 4]
    assert result.plan is not None and result.plan.action_sets == short.action_sets
    assert result.stats["optimize_whole"] == 1 and result.stats["components"] == 2
    real = plan(problem, "tamp", PlannerConfig(time_limit_s=8, optimize=True))
    # a bound, not the search's outcome: no plan of two pairs has fewer than 2 sets (each
    # clamp needs a grasp in an earlier set), and the whole search finds one that short
    assert real.plan is not None and len(real.plan.action_sets) <= 2
    assert real.stats["optimize_whole"] in (0, 1)
    assert validate_plan(problem, real.plan, motion_samples=5).valid


def test_the_stand_in_matching_is_the_same_on_every_run() -> None:
    # Kuhn's augmenting paths in the given orders: no set is walked, so the hash seed
    # cannot change which manipulator stands in for which
    from tamp.decompose import matching

    assert matching(["a", "b"], {"a": ["x", "y"], "b": ["x", "y"]}) == {"a": "x", "b": "y"}
    # b can only take x: a is moved to y along an augmenting path
    assert matching(["a", "b"], {"a": ["x", "y"], "b": ["x"]}) == {"a": "y", "b": "x"}
    assert matching(["a", "b"], {"a": ["x"], "b": ["x"]}) is None
    assert matching([], {}) == {}

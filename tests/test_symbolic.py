"""The symbolic domain, its geometric oracle and the FD / pyperplan planners with refinement."""

from __future__ import annotations

import ast
import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from domain import load_problem, validate_plan
from domain.model import Problem, Tolerances
from domain.plan import ClampCable, GraspCable, RepositionManipulator
from domain.symbolic import Certificate, Step, build_up_problem, candidate_certificates
from domain.symbolic.topology import flank_refs, near_grips
from tamp.planner import PlannerConfig, PlanStatus, plan
from tamp.symbolic.action_sets import to_action_sets
from tamp.symbolic.oracle import GeometricOracle
from tamp.symbolic.planner import plan_symbolic
from tamp.symbolic.refinement import RefinementOptions
from tamp.symbolic.rules import control_law_rule, ref_list_rule

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def two_cables() -> Problem:
    return load_problem(ROOT / "problems" / "two_cables.yaml")


def test_model_is_typed_strips_that_both_engines_accept(two_cables: Problem) -> None:
    up = build_up_problem(two_cables, candidate_certificates(two_cables))
    kind = up.kind
    assert not kind.has_negative_conditions()
    assert not kind.has_conditional_effects()
    assert not kind.has_existential_conditions() and not kind.has_universal_conditions()
    names = {a.name for a in up.actions}
    assert {"grasp", "clamp", "reposition", "release", "clamp_second", "clamp_lifting"} <= names
    assert {"clamp_second_after", "grasp_held", "clamp_assist", "release_held"} <= names
    assert {"clamp_next", "clamp_assist_next", "release_listed"} <= names
    assert {t.name for t in up.user_types} == {
        "cable",
        "manipulator",
        "grip",
        "reference",
        "clamp_site",
    }
    for engine in ("fast-downward", "pyperplan"):
        with up.environment.factory.OneshotPlanner(name=engine) as planner:
            assert planner.supports(kind)


def test_near_facts_follow_grip_to_reference(two_cables: Problem) -> None:
    c1 = two_cables.cable("c1")
    assert near_grips(two_cables, c1, c1.reference("c1r1")) == ("c1g1",)
    # c1g2 sits 0.7 m from c1r1; a wide tolerance makes it a clamping grip too, except that a
    # grip coinciding with the reference stays the only one
    wide = dataclasses.replace(two_cables, tolerances=Tolerances(grip_to_reference=1.0))
    assert near_grips(wide, c1, c1.reference("c1r1")) == ("c1g1",)
    shifted = dataclasses.replace(
        c1, reference_points=(dataclasses.replace(c1.reference("c1r1"), s=1.0),)
    )
    # grips come sorted by arc length
    assert near_grips(wide, shifted, shifted.reference_points[0]) == ("c1g2", "c1g1")


def test_oracle_certifies_the_paper_conflict_and_memoises(two_cables: Problem) -> None:
    oracle = GeometricOracle(two_cables)
    alone = oracle.certify(Certificate("safe", ("c1r1",)))
    assert not alone.holds and "interlink l1" in alone.reason
    assert oracle.certify(Certificate("safe_pair", ("c1r1", "c2r1"))).holds
    calls = oracle.calls
    assert not oracle.certify(Certificate("safe", ("c1r1",))).holds
    assert (oracle.calls, oracle.hits) == (calls, 1)


def test_lift_pose_is_the_goal_pose_of_the_grip(two_cables: Problem) -> None:
    pose = GeometricOracle(two_cables).lift_pose("c1g1")
    assert pose is not None
    # c1g1 coincides with c1r1, so its goal pose is the clamp's position
    assert pose.position == pytest.approx(two_cables.clamp("k1").pose.position, abs=1e-6)


def test_grasps_merge_and_the_pair_macro_shares_one_set(two_cables: Problem) -> None:
    def step(op: str, **args: str) -> Step:
        names = {"grasp": "mcg", "clamp_first": "mcgrk", "clamp_second": "mcgrk"}[op]
        order = [n for n in ("m", "c", "g", "r", "k") if n in names]
        pairs = tuple((n, args[n]) for n in order)
        if op == "clamp_second":
            pairs += (("r0", args["r0"]),)
        return Step(op, pairs)

    steps = (
        step("grasp", m="m1", c="c1", g="c1g1"),
        step("grasp", m="m2", c="c2", g="c2g1"),
        step("clamp_first", m="m1", c="c1", g="c1g1", r="c1r1", k="k1"),
        step("clamp_second", m="m2", c="c2", g="c2g1", r="c2r1", k="k2", r0="c1r1"),
    )
    converted = to_action_sets(steps, GeometricOracle(two_cables))
    assert not isinstance(converted, str)
    assert converted.sets == (
        (GraspCable("m1", "c1", "c1g1"), GraspCable("m2", "c2", "c2g1")),
        (ClampCable("m1", "c1", "k1"), ClampCable("m2", "c2", "k2")),
    )
    assert Certificate("safe_pair", ("c1r1", "c2r1")) in steps[3].certificates


@pytest.mark.parametrize("engine", ["fd", "pyperplan"])
def test_symbolic_planners_refine_to_a_valid_plan(two_cables: Problem, engine: str) -> None:
    # the focused (lazy) loop: facts are certified only when a plan uses them
    lazy = RefinementOptions(eager=False)
    result = plan_symbolic(two_cables, engine, PlannerConfig(trace=True), lazy)
    assert result.success and result.plan is not None, result.reason
    assert validate_plan(two_cables, result.plan).valid
    # aligning one midpoint alone tears l1: the first plan is refuted, the pair macro wins
    assert result.stats["rounds"] >= 2 and result.stats["refuted_facts"] >= 1
    assert result.stats["oracle_calls"] > 0
    assert any(
        len([a for a in s if isinstance(a, ClampCable)]) == 2 for s in result.plan.action_sets
    )
    assert any("refuted safe(" in line for line in result.trace)


def test_eager_certification_is_the_default_and_plans_in_one_round(two_cables: Problem) -> None:
    result = plan(two_cables, "fd", PlannerConfig(trace=True))
    assert result.success and result.plan is not None
    assert result.stats["rounds"] == 1
    assert result.stats["oracle_calls"] == result.stats["candidate_facts"]
    assert result.trace[0].startswith("eager:")
    assert validate_plan(two_cables, result.plan).valid


_RUN = """
import json, math, warnings; warnings.simplefilter("ignore")
from domain import load_problem
from tamp.planning import PlannerConfig
from tamp.symbolic.planner import plan_symbolic
from tamp.symbolic.refinement import RefinementOptions
p = load_problem("problems/single_step.yaml")
opts = RefinementOptions(max_rounds=2, eager=False)
r = plan_symbolic(p, "pyperplan", PlannerConfig(time_limit_s=math.inf, trace=True), opts)
facts = {
    "status": r.status.value,
    "rounds": r.stats["rounds"],
    "refuted": r.stats["refuted_facts"],
    "steps": [line for line in r.trace if line.startswith("round ")],
    "refutations": [line.split(": ")[0] for line in r.trace if "refuted " in line],
}
print(json.dumps(facts))
"""


def test_pyperplan_rounds_do_not_depend_on_the_hash_seed() -> None:
    # pyperplan grounds through hash-ordered sets: without a fixed seed in its process the
    # rounds of single_step differ between interpreters (checked with seeds 1-3, already in
    # the first two rounds). No time limit, so no round depends on the machine's speed; the
    # runs are compared on facts (status, rounds, plan sizes, refuted facts), never on text
    # that could hold a time.
    runs = [
        subprocess.Popen(
            [sys.executable, "-c", _RUN],
            cwd=ROOT,
            env={**os.environ, "PYTHONHASHSEED": seed},
            stdout=subprocess.PIPE,
            text=True,
        )
        for seed in ("1", "2")
    ]
    facts = [json.loads(run.communicate(timeout=300)[0]) for run in runs]
    assert facts[0]["rounds"] == 2 and facts[0]["refutations"], facts[0]
    assert facts[0] == facts[1]


def test_flanking_references_bound_a_release() -> None:
    problem = load_problem(ROOT / "problems" / "three_cables.yaml")
    c1 = problem.cable("c1")
    assert flank_refs(problem, c1, "c1g2") == ("c1r1", "c1r3")
    # nothing left of c1g1 but the support: the right neighbour bounds both sides
    assert flank_refs(problem, c1, "c1g1") == ("c1r2", "c1r2")


def test_lifting_targets_come_from_the_control_law() -> None:
    # aligning c2r2 from rest tears l2 to c3; the paper's Algorithm 5 moves c3 at c3g2 so
    # that the set is valid, and the symbolic plan's reposition goes to that pose
    problem = load_problem(ROOT / "problems" / "three_cables.yaml")
    oracle = GeometricOracle(problem, control_law_rule(problem, PlannerConfig()))
    assert not oracle.certify(Certificate("safe", ("c2r2",))).holds
    assert oracle.certify(Certificate("safe_lifting", ("c2r2", "c3g2"))).holds
    target = oracle.lifting_pose("c2r2", "c3g2")
    goal = oracle.lift_pose("c3g2")
    assert target is not None and goal is not None
    assert abs(target.position - goal.position).max() > 1e-3
    steps = (
        Step("grasp", (("m", "m1"), ("c", "c3"), ("g", "c3g2"))),
        Step("grasp", (("m", "m2"), ("c", "c2"), ("g", "c2g2"))),
        Step("reposition_start", (("m", "m1"), ("c", "c3"), ("g", "c3g2"))),
        Step(
            "clamp_lifting",
            (("m", "m2"), ("c", "c2"), ("g", "c2g2"), ("r", "c2r2"), ("k", "k22"), ("g2", "c3g2")),
        ),
    )
    converted = to_action_sets(steps, oracle)
    assert not isinstance(converted, str)
    assert converted.sets[1][0] == RepositionManipulator("m1", target)
    assert Certificate("safe_lifting", ("c2r2", "c3g2")) in steps[3].certificates


def test_no_plan_is_a_result_with_reason_and_rounds(two_cables: Problem) -> None:
    # one manipulator cannot lift both midpoints at once: every alignment tears l1
    lonely = dataclasses.replace(two_cables, manipulators=two_cables.manipulators[:1])
    result = plan(lonely, "fd")
    assert not result.success and result.plan is None
    assert result.status is PlanStatus.NO_PLAN
    assert "no symbolic plan" in result.reason and "rounds" in result.reason
    assert result.stats["rounds"] >= 1


def test_round_bound_is_reported(two_cables: Problem) -> None:
    lazy = RefinementOptions(max_rounds=1, eager=False)
    result = plan_symbolic(two_cables, "pyperplan", None, lazy)
    assert not result.success and result.status is PlanStatus.NO_PLAN
    assert "1 refinement rounds" in result.reason and result.stats["rounds"] == 1


def test_domain_never_imports_tamp() -> None:
    paths = sorted((ROOT / "domain" / "symbolic").glob("*.py"))
    assert len(paths) >= 7
    for path in paths:
        name = path.name
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                assert not (node.module or "").startswith("tamp"), name
            elif isinstance(node, ast.Import):
                assert not any(a.name.startswith("tamp") for a in node.names), name


@pytest.mark.slow
def test_fd_solves_three_cables_by_holding_a_cable_lifted() -> None:
    # every reference there tears an interlink when aligned from rest: the plan holds a
    # neighbour at its control-law target while references are aligned
    problem = load_problem(ROOT / "problems" / "three_cables.yaml")
    result = plan(problem, "fd", PlannerConfig(time_limit_s=240, trace=True))
    assert result.success and result.plan is not None, result.reason
    assert validate_plan(problem, result.plan).valid
    assert result.stats["rounds"] <= 10
    assert any(isinstance(a, RepositionManipulator) for s in result.plan.action_sets for a in s)


@pytest.fixture(scope="module")
def paper() -> Problem:
    return load_problem(ROOT / "problems" / "paper_3x2.yaml")


def test_reference_chain_orders_algorithm_4_list_so_each_step_is_valid(paper: Problem) -> None:
    # paper_3x2 episode 2: c2 held at c2g4 while c1r3 is aligned; Algorithm 4 lists
    # {c2r3, c3r2, c2r4, c3r3}, but c2r3 (c2r4) tears l4 (l5) until c3r2 (c3r3) is clamped
    config = PlannerConfig()
    oracle = GeometricOracle(paper, control_law_rule(paper, config), ref_list_rule(paper, config))
    chain = oracle.chain("c1r3", "c2g4")
    assert chain == ("c3r2", "c3r3", "c2r3", "c2r4")
    certs = oracle.chain_certificates("c2g4")
    steps = zip(("c1r3", *chain), chain, strict=False)
    assert {Certificate("safe_next", ("c2g4", a, b)) for a, b in steps} <= set(certs)
    assert Certificate("safe_done", ("c2g4", "c2r4")) in certs
    for cert in certs:
        assert oracle.certify(cert).holds, cert
    # judged from the lifting set alone, the same step is refuted: l4 taut
    held = oracle.certify(Certificate("safe_held", ("c2r3", "c2g4", "c1r3")))
    assert not held.holds and "l4" in held.reason
    assert not oracle.certify(Certificate("safe_next", ("c2g4", "c1r3", "c2r3"))).holds
    # without a list rule there are no chains
    assert GeometricOracle(paper).chain_certificates("c2g4") == ()


@pytest.mark.slow
def test_fd_solves_the_paper_scenario_with_a_reference_chain(paper: Problem) -> None:
    result = plan(paper, "fd", PlannerConfig(time_limit_s=60))
    assert result.success and result.plan is not None, result.reason
    assert validate_plan(paper, result.plan).valid
    # eager certification: one round whatever the machine; the plan's length (17 sets here)
    # is a search outcome, bounded by the heuristic planner's on the same problem
    assert result.stats["rounds"] == 1
    heuristic = plan(paper, "heuristic")
    assert heuristic.plan is not None
    assert len(result.plan.action_sets) <= len(heuristic.plan.action_sets)

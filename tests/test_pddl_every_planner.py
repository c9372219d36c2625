"""Plans of every planner speak PDDL (issue 22): a heuristic or tamp plan is written as the
symbolic steps its action sets realise (domain.symbolic.realise), unified-planning's
sequential validator (and, on two_cables, pyperplan's grounded task) accepts them on the
files ``dlotamp pddl`` writes, and ``dlotamp
validate`` reads them back to a geometrically valid plan. A plan outside the abstraction
has no steps, and says which set."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest
from pyperplan import grounding
from pyperplan.pddl.parser import Parser
from unified_planning.environment import get_environment
from unified_planning.io import PDDLReader
from unified_planning.plans import ActionInstance, SequentialPlan

from domain import load_problem, validate_plan
from domain.model import Problem
from domain.plan import ClampCable, GraspCable, Plan
from domain.symbolic.operators import Step
from domain.symbolic.plan_text import format_pddl_plan
from domain.symbolic.realise import plan_steps
from tamp import PlannerConfig, PlanResult, plan
from tamp.cli.main import main
from tamp.symbolic.action_sets import load_pddl_plan, plan_steps_of
from tamp.symbolic.certify import export_pddl
from tamp.symbolic.rules import heuristic_oracle

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = sorted((ROOT / "problems").glob("*.yaml"))


def _up_validates(domain: Path, problem: Path, text: str) -> bool:
    # UP's sequential validator grounds actions in its global environment (it ignores the
    # problem's), so the files are read into that one here
    env = get_environment()
    env.credits_stream = None
    read = PDDLReader(environment=env).parse_problem(str(domain), str(problem))
    actions = []
    for line in text.splitlines():
        if line.startswith(";"):
            continue
        name, *values = line.strip("()").split()
        objects = [env.expression_manager.ObjectExp(read.object(v)) for v in values]
        actions.append(ActionInstance(read.action(name), objects))
    with env.factory.PlanValidator(name="sequential_plan_validator") as validator:
        return bool(validator.validate(read, SequentialPlan(actions, env)).status.name == "VALID")


def _pyperplan_validates(domain: Path, problem: Path, text: str) -> bool:
    """Replay the plan in pyperplan's own grounded task (an independent PDDL semantics)."""
    parser = Parser(str(domain), str(problem))
    task = grounding.ground(parser.parse_problem(parser.parse_domain()), False, False)
    ops = {op.name.strip("()"): op for op in task.operators}
    state = task.initial_state
    for line in text.splitlines():
        if line.startswith(";"):
            continue
        op = ops.get(line.strip("()"))  # grounding drops instances whose static facts are false
        if op is None or not op.applicable(state):
            return False
        state = op.apply(state)
    return task.goal_reached(state)


def _speaks_pddl(
    problem: Problem, path: Path, result: PlanResult, tmp_path: Path, pyperplan: bool = False
) -> None:
    """The steps of ``result``'s plan pass UP's validator on ``dlotamp pddl``'s files, and
    ``dlotamp validate`` accepts them; the read-back plan has the same actions."""
    assert result.plan is not None
    steps = plan_steps_of(problem, result.plan)
    assert not isinstance(steps, str), steps
    text = format_pddl_plan(problem, steps)
    written = tmp_path / "plan.pddl"
    written.write_text(text)
    files = export_pddl(problem, tmp_path / "pddl", heuristic_oracle(problem, PlannerConfig()))
    assert _up_validates(*files, text)
    assert not pyperplan or _pyperplan_validates(*files, text)
    assert main(["-q", "validate", str(path), str(written)]) == 0
    back = load_pddl_plan(problem, written)
    assert len(back.action_sets) <= len(result.plan.action_sets)  # neutral steps may fold
    assert Counter(str(a) for s in back.action_sets for a in s) == Counter(
        str(a) for s in result.plan.action_sets for a in s
    )
    assert validate_plan(problem, back).valid


@pytest.mark.parametrize("planner", ["heuristic", "tamp"])
def test_a_plan_of_two_cables_speaks_pddl(planner: str, tmp_path: Path) -> None:
    path = ROOT / "problems" / "two_cables.yaml"
    problem = load_problem(path)
    result = plan(problem, planner, PlannerConfig())
    _speaks_pddl(problem, path, result, tmp_path, pyperplan=True)


def test_cli_writes_a_tamp_plan_as_pddl_that_validate_reads(tmp_path: Path) -> None:
    path = ROOT / "problems" / "two_cables.yaml"
    out = tmp_path / "two.plan.pddl"
    args = ["-q", "plan", str(path), "--planner", "tamp", "--format", "pddl", "-o", str(out)]
    assert main(args) == 0
    assert out.read_text().startswith("; plan of two-cables by tamp")
    assert main(["-q", "validate", str(path), str(out)]) == 0


def test_a_set_outside_the_abstraction_has_no_steps() -> None:
    problem = load_problem(ROOT / "problems" / "ring3.yaml")
    grasps = tuple(
        GraspCable(m, c, f"{c}g1") for m, c in (("m1", "c1"), ("m2", "c2"), ("m3", "c3"))
    )
    clamps = tuple(
        ClampCable(m, c, f"k{c}r1") for m, c in (("m1", "c1"), ("m2", "c2"), ("m3", "c3"))
    )
    three = Plan(problem.name, (grasps, clamps))
    found = plan_steps(problem, three, lambda cert: True, lambda step, closer: None)
    assert isinstance(found, str)
    assert found.startswith("set 2 (") and "at most two references" in found
    # the grasps alone are three grasp steps
    steps = plan_steps(problem, Plan(problem.name, (grasps,)), lambda c: True, lambda s, c: None)
    assert steps == tuple(Step.of("grasp", [a.manipulator, a.cable, a.grip]) for a in grasps)


def test_certificates_decide_the_steps() -> None:
    # two_cables' two clamps in one set are clamp_first + clamp_second: without the pair
    # certificates there are no steps
    problem = load_problem(ROOT / "problems" / "two_cables.yaml")
    result = plan(problem, "heuristic", PlannerConfig())
    assert result.plan is not None
    found = plan_steps(problem, result.plan, lambda c: True, lambda s, c: None)
    assert not isinstance(found, str)
    assert {"clamp_first", "clamp_second"} <= {s.operator for s in found}
    no_pair = plan_steps(
        problem, result.plan, lambda c: not c.stream.startswith("safe_pair"), lambda s, c: None
    )
    assert isinstance(no_pair, str)


@pytest.mark.slow
@pytest.mark.parametrize("path", PROBLEMS, ids=lambda p: p.stem)
@pytest.mark.parametrize("planner", ["heuristic", "tamp"])
def test_every_shipped_plan_speaks_pddl_or_says_why_not(
    path: Path, planner: str, tmp_path: Path
) -> None:
    problem = load_problem(path)
    result = plan(problem, planner, PlannerConfig(time_limit_s=60))
    if result.plan is None:
        pytest.skip(f"{planner} finds no plan of {path.stem}")
    steps = plan_steps_of(problem, result.plan)
    if isinstance(steps, str):
        assert steps.startswith("set ") and " is no sequence of operators: " in steps
        return
    _speaks_pddl(problem, path, result, tmp_path)

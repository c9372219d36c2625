"""The PDDL export stands alone: FD and pyperplan solve it, validators accept the plans, the
written files read back to an equivalent problem, and the plans are geometrically valid."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest
from pyperplan import grounding, search
from pyperplan.heuristics.relaxation import hFFHeuristic
from pyperplan.pddl.parser import Parser
from unified_planning.environment import get_environment
from unified_planning.io import PDDLReader
from unified_planning.model import FNode
from unified_planning.plans import ActionInstance, SequentialPlan

from domain import InputError, load_problem, validate_plan
from domain.model import Problem
from domain.plan import Plan
from domain.symbolic import Step, build_up_problem, symbolic_environment
from domain.symbolic.pddl import write_pddl
from tamp.symbolic.action_sets import to_action_sets
from tamp.symbolic.certify import certified_facts, export_pddl
from tamp.symbolic.oracle import GeometricOracle

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def two_cables() -> Problem:
    return load_problem(ROOT / "problems" / "two_cables.yaml")


@pytest.fixture(scope="module")
def written(two_cables: Problem, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    return export_pddl(two_cables, tmp_path_factory.mktemp("pddl"))


def _pyperplan_plan(domain: Path, problem: Path) -> list[str]:
    parser = Parser(str(domain), str(problem))
    task = grounding.ground(parser.parse_problem(parser.parse_domain()))
    solution = search.greedy_best_first_search(task, hFFHeuristic(task))
    assert solution is not None
    return [op.name.strip("()") for op in solution]


def _fd_plan(domain: Path, problem: Path, workdir: Path) -> list[str]:
    spec = importlib.util.find_spec("up_fast_downward")
    assert spec is not None and spec.origin is not None
    driver = Path(spec.origin).parent / "downward" / "fast-downward.py"
    plan_file = workdir / "sas_plan"
    subprocess.run(
        [sys.executable, str(driver), "--plan-file", str(plan_file), "--alias", "lama-first"]
        + [str(domain), str(problem)],
        cwd=workdir,
        check=True,
        capture_output=True,
        timeout=120,
    )
    lines = plan_file.read_text().splitlines()
    return [ln.strip("()") for ln in lines if ln.startswith("(")]


def _steps(lines: list[str]) -> tuple[Step, ...]:
    out = []
    for line in lines:
        name, *values = line.split()
        out.append(Step.of(name, values))
    return tuple(out)


def _up_validates(domain: Path, problem: Path, lines: list[str]) -> bool:
    # UP's sequential validator grounds actions in its global environment (it ignores the
    # problem's), so the files are read into that one here
    env = get_environment()
    env.credits_stream = None
    read = PDDLReader(environment=env).parse_problem(str(domain), str(problem))
    actions = []
    for line in lines:
        name, *values = line.split()
        objects = [env.expression_manager.ObjectExp(read.object(v)) for v in values]
        actions.append(ActionInstance(read.action(name), objects))
    with env.factory.PlanValidator(name="sequential_plan_validator") as validator:
        return bool(validator.validate(read, SequentialPlan(actions, env)).status.name == "VALID")


def _pyperplan_validates(domain: Path, problem: Path, lines: list[str]) -> bool:
    """Replay the plan in pyperplan's own grounded task (an independent PDDL semantics)."""
    parser = Parser(str(domain), str(problem))
    task = grounding.ground(parser.parse_problem(parser.parse_domain()), False, False)
    ops = {op.name.strip("()"): op for op in task.operators}
    state = task.initial_state
    for line in lines:
        op = ops.get(line.lower())  # grounding drops instances whose static facts are false
        if op is None or not op.applicable(state):
            return False
        state = op.apply(state)
    return task.goal_reached(state)


def test_files_are_typed_strips(written: tuple[Path, Path]) -> None:
    domain = written[0].read_text()
    assert "(:requirements :strips :typing)" in domain
    assert "(:action grasp" in domain and "(:action clamp" in domain
    assert "safe_pair" in written[1].read_text()


@pytest.mark.parametrize("engine", ["pyperplan", "fd"])
def test_engines_solve_the_files_and_validators_accept(
    two_cables: Problem, written: tuple[Path, Path], tmp_path: Path, engine: str
) -> None:
    domain, problem = written
    lines = (
        _pyperplan_plan(domain, problem)
        if engine == "pyperplan"
        else _fd_plan(domain, problem, tmp_path)
    )
    assert lines
    assert _up_validates(domain, problem, lines)
    assert _pyperplan_validates(domain, problem, lines)
    # with every fact certified by the oracle, the symbolic plan is geometrically valid
    converted = to_action_sets(_steps(lines), GeometricOracle(two_cables))
    assert not isinstance(converted, str)
    report = validate_plan(two_cables, Plan(two_cables.name, converted.sets))
    assert report.valid, [str(v) for v in report.violations]


def test_validators_reject_a_plan_that_tears_the_interlink(written: tuple[Path, Path]) -> None:
    # aligning c1r1 alone is not certified: the plain clamp's safe(c1r1) is missing
    lines = ["grasp m1 c1 c1g1", "clamp m1 c1 c1g1 c1r1 k1"]
    assert not _up_validates(*written, lines)
    assert not _pyperplan_validates(*written, lines)


def test_round_trip_through_the_pddl_reader(
    two_cables: Problem, written: tuple[Path, Path]
) -> None:
    original = build_up_problem(two_cables, certified_facts(two_cables))
    read = PDDLReader(environment=symbolic_environment()).parse_problem(*map(str, written))

    def objects(p: object) -> set[tuple[str, str]]:
        return {(o.name, o.type.name) for o in p.all_objects}  # type: ignore[attr-defined]

    def actions(p: object) -> dict[str, tuple[str, ...]]:
        return {
            a.name: tuple(q.type.name for q in a.parameters)
            for a in p.actions  # type: ignore[attr-defined]
        }

    def true_facts(p: object) -> set[str]:
        return {
            str(f)
            for f, v in p.explicit_initial_values.items()  # type: ignore[attr-defined]
            if v.bool_constant_value()
        }

    def conjuncts(conditions: list[FNode]) -> set[str]:
        return {str(x) for c in conditions for x in (c.args if c.is_and() else (c,))}

    def conditions(p: object) -> dict[str, tuple[set[str], set[str]]]:
        return {
            a.name: (conjuncts(a.preconditions), {str(e) for e in a.effects})
            for a in p.actions  # type: ignore[attr-defined]
        }

    assert objects(read) == objects(original)
    assert actions(read) == actions(original)
    assert true_facts(read) == true_facts(original)
    assert conditions(read) == conditions(original)
    assert conjuncts(read.goals) == conjuncts(original.goals)


def test_unwritable_directory_is_bad_input(two_cables: Problem, tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(InputError, match="cannot write PDDL"):
        write_pddl(two_cables, blocker / "sub", facts=())


@pytest.mark.slow
def test_cli_pddl_of_the_paper_scenario_stands_alone(tmp_path: Path) -> None:
    """`dlotamp pddl` certifies with the planner's oracle (reposition targets and reference
    chains), so Fast Downward and pyperplan solve the written files with no help."""
    root = Path(__file__).parents[1]
    out = tmp_path / "pddl"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "tamp",
            "pddl",
            str(root / "problems" / "paper_3x2.yaml"),
            "-o",
            str(out),
        ],
        cwd=root,
        check=True,
        capture_output=True,
        timeout=300,
    )
    domain, problem = out / "domain.pddl", out / "problem.pddl"
    for lines in (_fd_plan(domain, problem, tmp_path), _pyperplan_plan(domain, problem)):
        assert len(lines) >= 20  # 23 steps: 17 action sets of the paper scenario
        assert any(ln.startswith("release_listed") for ln in lines)
        assert _pyperplan_validates(domain, problem, lines)

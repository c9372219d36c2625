"""``dlotamp generate``: deterministic, loadable problems; metadata; the constructed verdicts
hold by geometry; the shipped suites are what their index commands make."""

from __future__ import annotations

import pickle
import shlex
from pathlib import Path

import numpy as np
import pytest
import yaml

from domain import load_problem
from domain.goal import goal_state
from domain.initial import check_initial_state
from domain.model import Metadata
from domain.problem_io import problem_from_data
from domain.state import interlink_status
from domain.validate import MOTION_SAMPLES, validate_plan
from tamp import plan
from tamp.cli.main import main
from tamp.generate import FAMILIES, GenerationError, Options, generate_problem
from tamp.generate.needs_two import kind_of, witness
from tamp.generate.writer import problem_text
from tamp.planning import PlannerConfig, PlanStatus

ROOT = Path(__file__).parents[1]
SUITES = ROOT / "problems" / "suites"
SMALL = [f for f in FAMILIES if f != "scale"]


def text(family: str, seed: int, cables: int | None = None) -> str:
    return problem_text(generate_problem(family, seed, Options(cables)))


@pytest.mark.parametrize("family", SMALL)
def test_same_seed_same_bytes_other_seed_other_bytes(family: str) -> None:
    assert text(family, 3) == text(family, 3)
    assert text(family, 3) != text(family, 4)


@pytest.mark.parametrize("family", SMALL)
@pytest.mark.parametrize("seed", [0, 1, 7])
def test_every_family_loads_with_its_initial_state_checked(
    family: str, seed: int, tmp_path: Path
) -> None:
    path = tmp_path / "p.yaml"
    path.write_text(text(family, seed))
    problem = load_problem(path)  # raises on a taut interlink or segment
    assert problem.metadata is not None
    assert (problem.metadata.family, problem.metadata.seed) == (family, seed)
    assert problem.name == f"{family}-{seed}"


def test_scale_has_the_asked_cables_and_many_interlinks() -> None:
    generated = generate_problem("scale", 0, Options(cables=10))
    problem = problem_from_data(generated.data)
    check_initial_state(problem)
    assert len(problem.cables) == 10
    assert 4 <= len(problem.manipulators) <= 8
    assert len(problem.interlinks) >= 18  # 9 neighbour pairs x 2 bays at least


def test_metadata_round_trips_through_the_file(tmp_path: Path) -> None:
    generated = generate_problem("bay", 2)
    path = tmp_path / "bay.yaml"
    path.write_text(problem_text(generated))
    problem = load_problem(path)
    assert problem.metadata is not None
    assert problem.metadata.to_data() == generated.metadata
    assert problem.metadata == Metadata.from_data(yaml.safe_load(path.read_text())["metadata"])
    assert pickle.loads(pickle.dumps(problem)) == problem
    assert problem.metadata.parameter("cables") == len(problem.cables)


def test_a_problem_without_metadata_has_none() -> None:
    assert load_problem(ROOT / "problems" / "tutorial.yaml").metadata is None


def test_bad_metadata_is_refused_at_its_field(tmp_path: Path) -> None:
    data = generate_problem("hanging", 0).data
    data["metadata"] = {**data["metadata"], "expected": "maybe"}
    with pytest.raises(Exception, match=r"metadata\.expected"):
        problem_from_data(data, "x.yaml")


def infeasible_problems(count: int) -> dict[str, list]:
    """Generated infeasible problems by kind."""
    by_kind: dict[str, list] = {}
    for seed in range(count):
        generated = generate_problem("infeasible", seed)
        problem = problem_from_data(generated.data)
        by_kind.setdefault(str(problem.metadata.parameter("kind")), []).append(problem)
    return by_kind


def test_the_infeasible_reasons_hold_by_geometry() -> None:
    by_kind = infeasible_problems(12)
    assert set(by_kind) == {"ring", "torn-goal", "out-of-reach"}
    for problem in by_kind["torn-goal"]:
        assert problem.metadata.expected == "infeasible"
        # the interlink's ends are reference points; in the goal they sit in their clamps
        link = problem.interlinks[0]
        ends = []
        for end in link.ends:
            ref = next(r for r in problem.cable(end.cable).reference_points if r.s == end.s)
            ends.append(problem.clamp(ref.clamp).pose.position)
        assert np.linalg.norm(ends[0] - ends[1]) >= link.length
        status = interlink_status(problem, goal_state(problem).shapes)
        assert not status[0].slack
    for problem in by_kind["out-of-reach"]:
        reachable = [
            k.id
            for k in problem.clamps
            if any(m.can_reach(k.pose.position) for m in problem.manipulators)
        ]
        assert len(reachable) < len(problem.clamps)
        assert all(m.reach is not None for m in problem.manipulators)
    for problem in by_kind["ring"]:
        assert len(problem.manipulators) < len(problem.cables)
        rest = check_initial_state(problem)
        for link in problem.interlinks:
            for end, other in (link.ends, link.ends[::-1]):
                (ref,) = problem.cable(end.cable).reference_points
                assert ref.s == end.s
                clamp = problem.clamp(ref.clamp).pose.position
                gap = np.linalg.norm(clamp - rest.shapes[other.cable].point(other.s))
                assert gap >= link.length


def test_needs_two_witness_validates_and_no_proper_subset_of_clamps_does() -> None:
    problem = problem_from_data(generate_problem("needs-two", 1).data)
    assert problem.metadata.expected == "feasible"
    assert validate_plan(problem, witness(problem)).valid
    refs = [g.reference for g in problem.goal]
    for ref in refs:
        others = [r for r in refs if r != ref]
        status = interlink_status(problem, goal_state(problem, references=others).shapes)
        assert not all(st.slack for st in status)


@pytest.mark.parametrize("seed", [0, 2])
def test_the_heuristic_planner_does_not_solve_needs_two(seed: int) -> None:
    problem = problem_from_data(generate_problem("needs-two", seed).data)
    result = plan(problem, "heuristic")
    assert result.status is not PlanStatus.SOLVED


def test_needs_two_kind_follows_the_seed_block() -> None:
    kinds = {seed: kind_of(seed) for seed in (-3, 0, 999, 1000, 1999, 2000, 2999, 3000, 4100)}
    assert kinds == {
        -3: "ring",
        0: "ring",
        999: "ring",
        1000: "two-on-one",
        1999: "two-on-one",
        2000: "hold-part-way",
        2999: "hold-part-way",
        3000: "ring",
        4100: "two-on-one",
    }


NEW_KINDS = {"two-on-one": 1100, "hold-part-way": 2100}
"""A shipped seed (problems/suites/needs-two) of each planner-checked needs-two kind."""


@pytest.mark.parametrize("kind", NEW_KINDS)
def test_new_needs_two_kinds_are_deterministic(kind: str) -> None:
    seed = NEW_KINDS[kind]
    generated = generate_problem("needs-two", seed)
    assert generated.metadata["parameters"]["kind"] == kind
    assert generated.metadata["expected"] == "feasible"
    shipped = SUITES / "needs-two" / f"needs-two-{seed}.yaml"
    assert problem_text(generated).encode() == shipped.read_bytes()


@pytest.mark.parametrize("kind", NEW_KINDS)
def test_new_needs_two_kinds_defeat_the_heuristic_and_their_witness_replays(kind: str) -> None:
    problem = load_problem(SUITES / "needs-two" / f"needs-two-{NEW_KINDS[kind]}.yaml")
    assert problem.metadata is not None and problem.metadata.parameter("kind") == kind
    assert plan(problem, "heuristic").status is not PlanStatus.SOLVED
    found = plan(problem, "tamp", PlannerConfig(time_limit_s=120))  # a busy CI machine
    assert found.status is PlanStatus.SOLVED and found.plan is not None
    assert validate_plan(problem, found.plan, motion_samples=MOTION_SAMPLES).valid
    # the witness's length is a search outcome: not in the file, not pinned here
    assert "witness_action_sets" not in dict(problem.metadata.parameters)


def test_two_on_one_needs_c2_lifted_in_both_bays_by_the_short_arms() -> None:
    problem = load_problem(SUITES / "needs-two" / f"needs-two-{NEW_KINDS['two-on-one']}.yaml")
    c2 = problem.cable("c2")
    assert len(c2.supports) == 3
    # clamping c1 alone tears both links to c2 at rest
    status = interlink_status(problem, goal_state(problem, references=["c1r1"]).shapes)
    assert [st.slack for st in status] == [False, False]
    # only m1 reaches the clamps; m2 and m3 reach one end grip of c2 each
    short = [m for m in problem.manipulators if m.reach is not None]
    assert len(short) == 2
    assert not any(m.can_reach(k.pose.position) for m in short for k in problem.clamps)
    rest = check_initial_state(problem).shapes["c2"]
    reached = [{g.id for g in c2.grip_points if m.can_reach(rest.point(g.s))} for m in short]
    assert all(len(r) == 1 for r in reached) and reached[0] != reached[1]


def test_hold_part_way_tears_a_link_whichever_cable_is_clamped_alone() -> None:
    path = SUITES / "needs-two" / f"needs-two-{NEW_KINDS['hold-part-way']}.yaml"
    problem = load_problem(path)
    assert len(problem.manipulators) == 2 < len(problem.goal)
    for item in problem.goal:
        status = interlink_status(problem, goal_state(problem, references=[item.reference]).shapes)
        assert not all(st.slack for st in status), item.reference
    assert all(st.slack for st in interlink_status(problem, goal_state(problem).shapes))


def test_a_fixed_structure_family_refuses_cables() -> None:
    with pytest.raises(GenerationError, match="--cables"):
        generate_problem("needs-two", 0, Options(cables=3))


def test_chain_has_the_asked_links_per_pair_bays_and_manipulators() -> None:
    options = Options(cables=4, bays=2, links_per_pair=3, manipulators=3)
    generated = generate_problem("chain", 0, options)
    problem = problem_from_data(generated.data)
    check_initial_state(problem)
    assert generated.name == "chain-0-k4-b2-l3-m3"
    assert (len(problem.cables), len(problem.manipulators)) == (4, 3)
    assert all(len(c.supports) == 3 for c in problem.cables)  # 2 bays
    pairs = [frozenset(e.cable for e in link.ends) for link in problem.interlinks]
    neighbours = [frozenset((f"c{i}", f"c{i + 1}")) for i in range(1, 4)]
    assert set(pairs) <= set(neighbours)
    assert all(pairs.count(p) <= 3 for p in neighbours)
    assert len(pairs) >= 3  # the shortest interlinks are skipped only when too long
    assert "--links-per-pair 3" in problem_text(generated).splitlines()[0]


def test_an_option_leaves_the_other_draws_alone() -> None:
    assert text("chain", 3) == problem_text(generate_problem("chain", 3, Options()))
    many = problem_from_data(generate_problem("chain", 3, Options(cables=5, manipulators=4)).data)
    assert len(many.manipulators) == 4


def test_scale_has_the_asked_bays_and_at_most_the_asked_interlinks() -> None:
    options = Options(cables=10, bays=3, interlinks=30, manipulators=4)
    problem = problem_from_data(generate_problem("scale", 0, options).data)
    assert len(problem.manipulators) == 4
    assert all(len(c.supports) == 4 for c in problem.cables)
    assert 18 <= len(problem.interlinks) <= 30


@pytest.mark.parametrize(
    ("family", "options", "flag"),
    [
        ("hanging", Options(links_per_pair=2), "--links-per-pair"),
        ("bay", Options(interlinks=20), "--interlinks"),
        ("chain", Options(bays=0), "--bays"),
        ("chain", Options(manipulators=99), "--manipulators"),
    ],
)
def test_an_option_a_family_does_not_take_or_out_of_range_is_refused(
    family: str, options: Options, flag: str
) -> None:
    with pytest.raises(GenerationError, match=flag):
        generate_problem(family, 0, options)


def test_cli_writes_index_and_refuses_to_overwrite(tmp_path: Path, capsys) -> None:
    out = tmp_path / "suite"
    assert main(["-q", "generate", "hanging", "-n", "2", "--seed", "5", "-o", str(out)]) == 0
    index = yaml.safe_load((out / "index.yaml").read_text())
    assert index["format"] == "dlotamp-suite/1"
    assert [p["file"] for p in index["problems"]] == ["hanging-5.yaml", "hanging-6.yaml"]
    assert [p["seed"] for p in index["problems"]] == [5, 6]
    before = (out / "hanging-5.yaml").read_bytes()
    assert main(["-q", "generate", "hanging", "--seed", "5", "-o", str(out)]) == 2
    assert "exists" in capsys.readouterr().err
    assert main(["-q", "generate", "hanging", "--seed", "5", "-o", str(out), "--force"]) == 0
    assert (out / "hanging-5.yaml").read_bytes() == before
    assert len(yaml.safe_load((out / "index.yaml").read_text())["commands"]) == 2


@pytest.mark.parametrize(
    "argv",
    [
        ["nope"],
        ["bay", "-n", "0"],
        ["bay", "--cables", "0"],
        ["chain", "--links-per-pair", "0"],
        ["chain", "--interlinks", "20"],
        ["scale", "--bays", "9"],
        ["needs-two", "--manipulators", "3"],
    ],
)
def test_cli_bad_arguments_exit_2_with_one_line(argv: list[str], tmp_path: Path, capsys) -> None:
    assert main(["generate", *argv, "-o", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("dlotamp: error:") and "\n" not in err
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize(
    "suite",
    [
        "smoke",
        pytest.param("scale", marks=pytest.mark.slow),
        pytest.param("needs-two", marks=pytest.mark.slow),
        pytest.param("families", marks=pytest.mark.slow),
    ],
)
def test_shipped_suite_is_what_its_index_commands_make(suite: str, tmp_path: Path) -> None:
    index = yaml.safe_load((SUITES / suite / "index.yaml").read_text())
    assert index["format"] == "dlotamp-suite/1"
    for command in index["commands"]:
        words = shlex.split(command)
        assert words[:2] == ["dlotamp", "generate"]
        words[words.index("-o") + 1] = str(tmp_path)
        assert main(["-q", *words[1:], "--force"]) == 0
    shipped = {e["file"] for e in index["problems"]}
    assert shipped == {p.name for p in (SUITES / suite).glob("*.yaml")} - {"index.yaml"}
    for name in shipped:
        assert (tmp_path / name).read_bytes() == (SUITES / suite / name).read_bytes(), name


def test_families_suite_covers_every_family_with_its_expected_verdicts() -> None:
    index = yaml.safe_load((SUITES / "families" / "index.yaml").read_text())
    entries = index["problems"]
    assert {e["family"] for e in entries} == set(FAMILIES)
    assert 25 <= len(entries) <= 40
    for e in entries:
        md = load_problem(SUITES / "families" / e["file"], geometry=False).metadata
        assert md is not None and (md.family, md.seed, md.expected) == (
            e["family"],
            e["seed"],
            e["expected"],
        )


def test_families_suite_has_the_dense_networks_of_issue_19() -> None:
    problems = {
        e["name"]: load_problem(SUITES / "families" / e["file"], geometry=False)
        for e in yaml.safe_load((SUITES / "families" / "index.yaml").read_text())["problems"]
    }
    chain = problems["chain-0-k5-b1-l2-m4"]
    assert (len(chain.cables), len(chain.manipulators)) == (5, 4)
    assert len(chain.interlinks) <= 8
    grid = problems["scale-0-k10-b3-i40-m4"]
    assert (len(grid.cables), len(grid.manipulators), len(grid.interlinks)) == (10, 4, 40)
    bays = problems["chain-0-k4-b2-l4-m3"]
    assert (len(bays.cables), len(bays.manipulators)) == (4, 3)
    assert all(len(c.supports) == 3 for c in bays.cables)


def test_paper_suite_holds_copies_of_the_shipped_problems() -> None:
    index = yaml.safe_load((SUITES / "paper" / "index.yaml").read_text())
    for e in index["problems"]:
        copy = SUITES / "paper" / e["file"]
        assert copy.read_bytes() == (ROOT / "problems" / e["file"]).read_bytes()
        assert load_problem(copy, geometry=False).name == e["name"]

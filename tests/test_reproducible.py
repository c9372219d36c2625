"""Same answers on every machine: the facts the tests require (statuses, validity with motion
samples, bounds) hold when every physical parameter and pose is moved by a relative 1e-12,
a stand-in on one machine for another machine's last bits (CPU, libm, compiler)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from domain import load_problem, validate_plan
from domain.perturb import perturbed
from domain.validate import MOTION_SAMPLES
from tamp import plan
from tamp.planning import PlannerConfig, PlanStatus
from tamp.search.successors import RANK_DIGITS, rank

ROOT = Path(__file__).resolve().parent.parent
SUITES = ROOT / "problems" / "suites"
REL = 1e-12


def _suite_files(*names: str) -> list[Path]:
    return sorted(p for n in names for p in (SUITES / n).glob("*.yaml") if p.name != "index.yaml")


def test_perturbed_moves_every_parameter_and_pose_by_at_most_rel() -> None:
    nominal = load_problem(ROOT / "problems" / "paper_3x2.yaml")
    moved = perturbed(nominal, REL)
    assert moved != nominal
    pairs = [
        (a, b)
        for c0, c1 in zip(nominal.cables, moved.cables, strict=True)
        for a, b in [
            (c0.bending_stiffness, c1.bending_stiffness),
            (c0.torsional_stiffness, c1.torsional_stiffness),
            (c0.weight, c1.weight),
        ]
    ]
    pairs += [
        (a.length, b.length) for a, b in zip(nominal.interlinks, moved.interlinks, strict=True)
    ]
    poses = [
        (s0.pose, s1.pose)
        for c0, c1 in zip(nominal.cables, moved.cables, strict=True)
        for s0, s1 in zip(c0.supports, c1.supports, strict=True)
    ]
    poses += [(a.pose, b.pose) for a, b in zip(nominal.clamps, moved.clamps, strict=True)]
    poses += [
        (a.pose, b.pose) for a, b in zip(nominal.manipulators, moved.manipulators, strict=True)
    ]
    for a, b in pairs:
        assert a != b and abs(b - a) <= 2 * REL * abs(a)
    for p0, p1 in poses:
        assert not np.array_equal(p0.position, p1.position)
        assert np.allclose(p0.position, p1.position, rtol=2 * REL, atol=0)
        assert np.allclose(p0.tangent, p1.tangent, rtol=0, atol=4 * REL)
    assert perturbed(nominal, REL, seed=3) == perturbed(nominal, REL, seed=3)


def test_priorities_that_differ_in_their_last_bits_tie() -> None:
    base = rank(1.0, (0.0, 0.0, 0.7310000000000001, -2.0), 2.0, 1.5)
    noisy = rank(1.0 + 4e-16, (0.0, 0.0, 0.731 - 3e-16, -2.0), 2.0, 1.5)
    assert base == noisy
    # a real difference at the resolution still orders them
    assert rank(1.0, (0.0, 0.0, 0.731 + 10 ** -(RANK_DIGITS - 1), -2.0), 2.0, 1.5) > base


def _facts_hold(path: Path, planner: str, limit: float) -> None:
    """The facts the other tests require of ``planner`` on ``path``, as shipped and moved:
    the same status; a plan of the TAMP search valid with motion samples, a heuristic plan
    valid at its set ends."""
    nominal = load_problem(path)
    samples = MOTION_SAMPLES if planner == "tamp" else 0
    outcomes = []
    for problem in (nominal, perturbed(nominal, REL)):
        result = plan(problem, planner, PlannerConfig(time_limit_s=limit))
        if result.plan is not None:
            report = validate_plan(problem, result.plan, motion_samples=samples)
            assert report.valid, (path.name, planner, [v.message for v in report.violations])
        outcomes.append(result.status)
    assert outcomes[0] is outcomes[1], (path.name, planner, outcomes)
    expected = nominal.metadata.expected if nominal.metadata is not None else None
    if expected == "infeasible":
        assert outcomes[1] is not PlanStatus.SOLVED
    elif expected == "feasible" and planner == "tamp":
        assert outcomes[1] is PlanStatus.SOLVED


@pytest.mark.parametrize(
    ("name", "planner"),
    [("needs-two/needs-two-1100.yaml", "tamp"), ("paper/paper_3x2.yaml", "tamp")],
)
def test_facts_survive_last_bit_changes(name: str, planner: str) -> None:
    _facts_hold(SUITES / name, planner, 60.0)


@pytest.mark.slow
@pytest.mark.parametrize("planner", ["heuristic", "tamp"])
@pytest.mark.parametrize(
    "path", _suite_files("paper", "smoke", "needs-two"), ids=lambda p: f"{p.parent.name}/{p.stem}"
)
def test_facts_survive_last_bit_changes_on_every_suite_problem(path: Path, planner: str) -> None:
    _facts_hold(path, planner, 60.0)

"""The shape memo of ``Mechanics``: bounded (LRU), counted, and replay re-solves only the
cables an action set touches (issue 12)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from domain import GraspCable, RepositionManipulator, load_problem
from domain.actions import apply_set
from domain.model import Problem
from domain.shapes import BC, MEMO_SIZE, BCKind, Mechanics
from domain.state import initial_state
from geometry import Pose

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def paper() -> Problem:
    return load_problem(ROOT / "problems" / "paper_3x2.yaml")


def _held_end(cable_id: str, dz: float) -> tuple[BC, BC]:
    return (
        BC(0.0, Pose([0.0, 0.0, 1.0], [1, 0, 0]), BCKind.SUPPORT, "0"),
        BC(2.0, Pose([1.6, 0.0, 1.0 + dz], [1, 0, 0]), BCKind.GRASP, cable_id),
    )


def test_memo_is_bounded_and_counts_evictions_and_hits(paper: Problem) -> None:
    mech = Mechanics(paper, memo_size=3)
    cable = paper.cables[0]
    for k in range(5):  # five distinct BCs: five solves, the two oldest entries evicted
        mech.cable_shape(cable, _held_end(cable.id, 0.01 * k))
    stats = mech.stats()
    assert stats["shape_memo_size"] == 3 and stats["shape_memo_evictions"] > 0
    assert len(mech._memo) <= 3
    solves = mech.solves
    mech.cable_shape(cable, _held_end(cable.id, 0.04))  # the newest: still in the memo
    assert mech.solves == solves and mech.stats()["shape_memo_hits"] > 0
    mech.cable_shape(cable, _held_end(cable.id, 0.0))  # the oldest: evicted, solved again
    assert mech.solves > solves


def test_memo_default_bound_and_bad_sizes(paper: Problem) -> None:
    assert Mechanics(paper).memo_size == MEMO_SIZE == 50_000
    with pytest.raises(ValueError, match="memo_size"):
        Mechanics(paper, memo_size=0)
    with pytest.raises(TypeError, match="memo_size"):
        Mechanics(paper, memo_size=1.5)  # type: ignore[arg-type]


def _moved(pose: Pose, dz: float) -> Pose:
    return Pose(np.asarray(pose.position) + [0.0, 0.0, dz], pose.tangent, pose.roll)


def test_replay_resolves_only_the_cables_a_set_touches(paper: Problem) -> None:
    mech = Mechanics(paper)
    state = initial_state(paper, mech)
    grasp = (GraspCable("m1", "c1", "c1g2"), GraspCable("m2", "c2", "c2g2"))
    out = apply_set(paper, mech, state, grasp)
    assert out.state is not None
    state = out.state
    before = dict(mech.cable_solves)
    pose1 = state.manipulators["m1"].pose
    out = apply_set(paper, mech, state, (RepositionManipulator("m1", _moved(pose1, 0.02)),))
    assert out.state is not None
    touched = {c for c in mech.cable_solves if mech.cable_solves[c] != before.get(c, 0)}
    assert touched == {"c1"}
    state, before = out.state, dict(mech.cable_solves)
    pose1, pose2 = state.manipulators["m1"].pose, state.manipulators["m2"].pose
    both = (
        RepositionManipulator("m1", _moved(pose1, 0.02)),
        RepositionManipulator("m2", _moved(pose2, 0.02)),
    )
    out = apply_set(paper, mech, state, both)
    assert out.state is not None
    touched = {c for c in mech.cable_solves if mech.cable_solves[c] != before.get(c, 0)}
    assert touched == {"c1", "c2"}
    # each touched cable re-solves only the pieces next to the moved grasp (two segments)
    assert all(mech.cable_solves[c] - before.get(c, 0) <= 2 for c in touched)

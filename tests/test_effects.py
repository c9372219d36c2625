"""What an action set does to the boundary conditions (domain.effects), read by the
transition, the search's conflict keys and its preview alike."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from domain import load_problem
from domain.actions import apply_set
from domain.effects import effects
from domain.plan import ClampCable, GraspCable, ReleaseManipulator, RepositionManipulator
from domain.shapes import Mechanics
from domain.state import initial_state
from geometry import Pose

PROBLEM = Path(__file__).parents[1] / "problems" / "two_cables.yaml"


def test_each_action_adds_drops_or_moves_what_docs_format_says() -> None:
    problem = load_problem(PROBLEM)
    mech = Mechanics(problem)
    rest = initial_state(problem, mech)
    grasp = (GraspCable("m1", "c1", "c1g1"),)
    (took,) = effects(problem, rest, grasp)
    assert took.cable == "c1" and took.adds == 1.5 and took.drops is None and took.moves is None
    # a manipulator that holds nothing changes nothing, unless a clamp is previewed
    clamp = (ClampCable("m1", "c1", "k1"),)
    assert effects(problem, rest, clamp) == []
    (previewed,) = effects(problem, rest, clamp, previewed=True)
    assert previewed.drops is None and previewed.moves is not None
    assert previewed.moves.start is None  # from where the reference is now
    held = apply_set(problem, mech, rest, grasp, 0).state
    assert held is not None
    grip = next(b for b in held.bcs["c1"] if b.kind == "grasp")
    (clamped,) = effects(problem, held, clamp)
    assert clamped.drops is grip and clamped.moves is not None
    assert (clamped.moves.s, clamped.moves.kind, clamped.moves.owner) == (1.5, "clamp", "k1")
    assert np.allclose(clamped.moves.end.position, [1.0, 0.0, 1.2])
    (released,) = effects(problem, held, (ReleaseManipulator("m1"),))
    assert released.drops is grip and released.adds is None and released.moves is None
    up = Pose(grip.pose.position + [0.0, 0.0, 0.1], grip.pose.tangent, grip.pose.roll)
    (moved,) = effects(problem, held, (RepositionManipulator("m1", up),))
    assert moved.drops is grip and moved.moves is not None
    assert moved.moves.start is grip.pose and moved.moves.end is up
    assert (moved.moves.s, moved.moves.kind, moved.moves.owner) == (1.5, "grasp", "m1")

"""The successor function shared by the best-first and the exhaustive search.

A candidate is one action set from a node: one choice per manipulator (stay, or an action
of :data:`tamp.search.macros.MACROS`), at least one non-stay. Its symbolic child — clamped
references, holdings and held poses — follows from the actions without geometry, so its
duplicate key and admissible estimate are known before the oracle judges it. Repair
candidates come from a rejected candidate: the same set with held cables moved by a repair
sampler, evaluated lazily when the search gets to them.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass, replace

from domain.model import Problem
from domain.plan import (
    Action,
    ActionSet,
    ClampCable,
    GraspCable,
    ReleaseManipulator,
    RepositionManipulator,
)
from domain.state import State
from geometry import Pose
from tamp.search.estimate import remaining_sets, serving_refs
from tamp.search.macros import Expansion, manipulator_options
from tamp.search.node import Key, Node, state_key
from tamp.search.options import SearchOptions
from tamp.search.preview import PointOf, risk

Sampler = Callable[[], tuple[ActionSet | None, str]]


@dataclass(frozen=True, slots=True)
class Candidate:
    """An action set from ``parent`` waiting for the oracle.

    ``labels``: the macro (or sampler) behind each action. ``h``: the estimate of the
    symbolic child; ``key`` and ``reps`` its duplicate key and reposition counts (None for
    a repair whose sampler has not run). ``order``: the preview (taut now, taut after the
    held grips are clamped, worst ratio) that orders equal estimates. ``sampler``: a
    deferred repair producing the set, or None with why it produced nothing.
    """

    parent: Node
    actions: ActionSet | None
    labels: tuple[str, ...]
    h: int
    key: Key | None
    reps: tuple[tuple[str, int], ...]
    order: tuple[float, ...]
    sampler: Sampler | None = None


def child_of(
    problem: Problem,
    node: Node,
    actions: ActionSet,
    resolution: float,
    pose_of: Callable[[str, float], Pose] | None = None,
) -> tuple[int, Key, tuple[tuple[str, int], ...]]:
    """(estimate, duplicate key, reposition counts) of the state ``actions`` reach from
    ``node``, computed without solving shapes (``pose_of`` memoises the node's poses)."""
    state = node.state
    if pose_of is None:
        pose_of = lambda c, s: state.shapes[c].pose(s)  # noqa: E731
    clamped = set(state.clamped)
    holding = {m.id: m.holding for m in state.manipulators.values() if m.holding is not None}
    poses: dict[str, Pose] = {m: state.manipulators[m].pose for m in holding}
    reps = dict(node.reps)
    for a in actions:
        if isinstance(a, GraspCable):
            holding[a.manipulator] = (a.cable, a.grip)
            poses[a.manipulator] = pose_of(a.cable, problem.cable(a.cable).grip(a.grip).s)
            reps[a.manipulator] = 0
        elif isinstance(a, ClampCable):
            clamped.add(problem.clamp_owner(a.clamp)[1].id)
            holding.pop(a.manipulator, None)
            reps.pop(a.manipulator, None)
        elif isinstance(a, ReleaseManipulator):
            holding.pop(a.manipulator, None)
            reps.pop(a.manipulator, None)
        elif isinstance(a, RepositionManipulator):
            poses[a.manipulator] = a.pose
            reps[a.manipulator] = reps.get(a.manipulator, 0) + 1
    h = remaining_sets(problem, clamped, holding)
    key = state_key(problem, clamped, holding, {m: poses[m] for m in holding}, resolution)
    return h, key, tuple(sorted(reps.items()))


def preview_order(
    problem: Problem, state: State, actions: ActionSet, point: PointOf
) -> tuple[float, ...]:
    """(taut now, taut once the held serving grips are clamped, worst ratio now, actions)."""
    now, worst = risk(problem, state, actions, point)
    acting = {a.manipulator for a in actions}
    later = list(actions)
    holding = {a.manipulator: (a.cable, a.grip) for a in actions if isinstance(a, GraspCable)}
    for m in state.manipulators.values():
        if m.holding is not None and m.id not in acting:
            holding[m.id] = m.holding
    for m_id, (cable_id, grip_id) in holding.items():
        refs = serving_refs(problem, cable_id, grip_id, state.clamped)
        if refs:
            clamp = problem.cable(cable_id).reference(refs[0]).clamp
            later = [a for a in later if a.manipulator != m_id]
            later.append(ClampCable(m_id, cable_id, clamp))
    after, _ = risk(problem, state, later, point)
    return float(now), float(after), worst, -float(len(actions))


def candidates(problem: Problem, node: Node, options: SearchOptions) -> list[Candidate]:
    """Every candidate action set from ``node`` (at least one manipulator acts; no grip or
    clamp taken twice; repositions only beside a grasp or clamp), with its symbolic child."""
    exp = Expansion(problem, node, options)
    per_m = [[("stay", None)] + manipulator_options(exp, m.id) for m in problem.manipulators]
    out = []
    for combo in itertools.product(*per_m):
        chosen = [(label, a) for label, a in combo if a is not None]
        if not chosen:
            continue
        grips = [(a.cable, a.grip) for _, a in chosen if isinstance(a, GraspCable)]
        clamps = [a.clamp for _, a in chosen if isinstance(a, ClampCable)]
        if len(set(grips)) < len(grips) or len(set(clamps)) < len(clamps):
            continue
        if (
            not grips
            and not clamps
            and any(isinstance(a, RepositionManipulator) for _, a in chosen)
        ):
            continue  # a move serves the grasp or clamp it accompanies; alone it only wanders
        if any(label == "support-grasp" for label, _ in chosen) and not _clamp_partner(
            problem, node, chosen
        ):
            continue  # a support holds a cable while another clamps; with no one to clamp, idle
        actions: ActionSet = tuple(a for _, a in chosen if a is not None)
        h, key, reps = child_of(problem, node, actions, options.pose_resolution, exp.pose)
        order = preview_order(problem, node.state, actions, exp.point)
        labels = tuple(label for label, _ in chosen)
        out.append(Candidate(node, actions, labels, h, key, reps, order))
    return out


def _clamp_partner(problem: Problem, node: Node, chosen: list[tuple[str, Action]]) -> bool:
    """True when, after ``chosen``, some manipulator holds a grip serving a reference (one
    that can clamp beside the supports)."""
    holding = {m.id: m.holding for m in node.state.manipulators.values() if m.holding}
    for _, a in chosen:
        if isinstance(a, GraspCable):
            holding[a.manipulator] = (a.cable, a.grip)
        elif isinstance(a, ClampCable | ReleaseManipulator):
            holding.pop(a.manipulator, None)
    clamped = node.state.clamped
    return any(serving_refs(problem, c, g, clamped) for c, g in holding.values())


def resolved(problem: Problem, cand: Candidate, options: SearchOptions) -> Candidate | None:
    """A repair candidate with its sampler run: its set, key and counts filled in; None when
    the sampler found no set."""
    if cand.sampler is None:
        return cand
    actions, _ = cand.sampler()
    if actions is None:
        return None
    h, key, reps = child_of(problem, cand.parent, actions, options.pose_resolution)
    return replace(cand, actions=actions, h=h, key=key, reps=reps, sampler=None)

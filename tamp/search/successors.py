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
import math
from collections.abc import Callable, Iterable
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
from tamp.search.beam import Choice, Chosen, beam_sets, identities, set_signature
from tamp.search.estimate import (
    blended,
    child_facts,
    relaxed_sets,
    remaining_sets,
    serving_refs,
)
from tamp.search.index import GoalIndex
from tamp.search.macros import Expansion, manipulator_options
from tamp.search.node import Key, Node, pose_key, state_key
from tamp.search.options import SearchOptions
from tamp.search.preview import PointOf, risk
from tamp.search.scoring import Scorer

AFTER = 0.0
"""Weight, relative to ``guide``, of the interlinks the preview predicts taut once the held
grips are clamped (the first search's order; it ranks equal candidates in any case)."""

RANK_DIGITS = 6
"""Decimals to which every component of a priority is rounded before the frontier (and the
beam) compares it. Priorities are sums of counts and of the preview's distance ratios; two
that differ only in their last bits (another machine's libm, CPU or compiler) then tie, and
the tie goes to the candidate generated first, an order fixed by the symbols alone (the
manipulators' order and their macros' order), not by floating-point noise."""

Sampler = Callable[[], tuple[ActionSet | None, str]]


@dataclass(frozen=True, slots=True)
class Candidate:
    """An action set from ``parent`` waiting for the oracle.

    ``labels``: the macro (or sampler) behind each action. ``h``: the estimate of the
    symbolic child, ``relaxed`` its unrounded form (which orders the first search);
    ``key`` and ``reps`` its duplicate key and reposition counts (None for a repair whose
    sampler has not run). ``order``: the preview (taut now, taut after the
    held grips are clamped, worst ratio) that orders equal estimates. ``sampler``: a
    deferred repair producing the set, or None with why it produced nothing.
    """

    parent: Node
    actions: ActionSet | None
    labels: tuple[str, ...]
    h: int
    relaxed: float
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
    index: GoalIndex | None = None,
    rounded: Callable[[Pose], tuple[int, ...]] | None = None,
) -> tuple[int, float, Key, tuple[tuple[str, int], ...]]:
    """(estimate, relaxed estimate, duplicate key, reposition counts) of the state
    ``actions`` reach from ``node``, computed without solving shapes (``pose_of`` memoises
    the node's poses, ``rounded`` their :func:`~tamp.search.node.pose_key`; ``index``, the
    search's tables, spares the problem's scans)."""
    state = node.state
    if pose_of is None:
        pose_of = lambda c, s: state.shapes[c].pose(s)  # noqa: E731
    clamped, holding = symbolic_child(problem, state, actions)
    poses: dict[str, Pose] = {}
    reps = dict(node.reps)
    for m in holding:
        poses[m] = state.manipulators[m].pose
    for a in actions:
        if isinstance(a, GraspCable):
            poses[a.manipulator] = pose_of(a.cable, problem.grip_owner(a.grip)[1].s)
            reps[a.manipulator] = 0
        elif isinstance(a, ClampCable | ReleaseManipulator):
            reps.pop(a.manipulator, None)
        elif isinstance(a, RepositionManipulator):
            poses[a.manipulator] = a.pose
            reps[a.manipulator] = reps.get(a.manipulator, 0) + 1
    held_poses = {m: poses[m] for m in holding}
    if index is None:
        h = remaining_sets(problem, clamped, holding)
        relaxed = relaxed_sets(problem, clamped, holding)
        key = state_key(problem, clamped, holding, held_poses, resolution)
    else:
        h, relaxed = index.bounds(clamped, holding)
        key = state_key(problem, clamped, holding, held_poses, resolution, index.reach, rounded)
    return h, relaxed, key, tuple(sorted(reps.items()))


def symbolic_child(
    problem: Problem, state: State, actions: Iterable[Action]
) -> tuple[set[str], dict[str, tuple[str, str]]]:
    """(clamped references, manipulator id → held (cable, grip)) after ``actions`` from
    ``state``: the part of the child that needs neither shapes nor poses."""
    holding = {m.id: m.holding for m in state.manipulators.values() if m.holding is not None}
    return child_facts(state.clamped, holding, actions, lambda k: problem.clamp_owner(k)[1].id)


def preview_order(
    problem: Problem,
    state: State,
    actions: ActionSet,
    point: PointOf,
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


def expansion(
    problem: Problem,
    node: Node,
    options: SearchOptions,
    index: GoalIndex | None = None,
    blend: float = 0.0,
    doomed: Callable[[ActionSet], bool] | None = None,
) -> tuple[list[Candidate], bool]:
    """The candidate action sets from ``node`` (at least one manipulator acts; no grip or
    clamp taken twice; repositions only beside a grasp or clamp), with their symbolic
    children, one per set up to swapping interchangeable manipulators.

    Every such set when there are at most ``options.enumerate_limit`` combinations of the
    manipulators' choices; otherwise the ``options.beam_width`` best ones built one
    manipulator at a time (:mod:`tamp.search.beam`), ranked as :func:`priority` with
    ``blend`` ranks them, plus the :func:`finishing_set` when it reaches the goal; the
    beam passes over the sets ``doomed`` says are known to fail (the oracle's conflict
    memo), so that a node whose best sets all failed can be expanded again with others.
    ``index``: the search's tables of ``problem`` (built here when None).

    Returns (the candidates, whether the beam built them)."""
    if index is None:
        index = GoalIndex.of(problem)
    exp = Expansion(problem, node, options)
    per_m = [(m.id, manipulator_options(exp, m.id)) for m in problem.manipulators]
    ident = identities(problem, node.state)
    scorer = Scorer(index, node.state, exp.point)
    rounded_poses: dict[int, tuple[Pose, tuple[int, ...]]] = {}

    def rounded(pose: Pose) -> tuple[int, ...]:
        # the poses of one expansion are few (held, grasped grips, sampled moves) and each
        # is in many sets; the pose is kept beside its key, so its id stays its own
        hit = rounded_poses.get(id(pose))
        if hit is None or hit[0] is not pose:
            hit = rounded_poses[id(pose)] = (pose, pose_key(pose, options.pose_resolution))
        return hit[1]

    def evaluate(chosen: Chosen) -> Candidate:
        actions: ActionSet = tuple(a for _, a in chosen)
        h, relaxed, key, reps = child_of(
            problem, node, actions, options.pose_resolution, exp.pose, index, rounded
        )
        order = scorer.preview_order(actions)
        labels = tuple(label for label, _ in chosen)
        return Candidate(node, actions, labels, h, relaxed, key, reps, order)

    def complete(chosen: Chosen) -> bool:
        return admissible(problem, node, chosen, index)

    if math.prod(1 + len(opts) for _, opts in per_m) > options.enumerate_limit:

        def score(chosen: Chosen) -> tuple[float, ...]:
            # the beam's order is priority() of the evaluated candidate; a partial set
            # needs only its two inputs (no duplicate key, no rounded estimate)
            actions = [a for _, a in chosen]
            h = scorer.estimate(actions, blend)
            return rank(h, scorer.preview_order(actions), options.weight, options.guide)

        skip = None
        if doomed is not None:
            skip = lambda chosen: doomed(tuple(a for _, a in chosen))  # noqa: E731
        beam = beam_sets(node.state, per_m, ident, options.beam_width, score, complete, skip)
        out = [evaluate(chosen) for chosen in beam]
        last = finishing_set(node.state, per_m)
        if last and complete(last):
            sigs = {set_signature(chosen, ident) for chosen in beam}
            cand = evaluate(last) if set_signature(last, ident) not in sigs else None
            if cand is not None and cand.h == 0:
                out.append(cand)
        return out, True
    out = []
    seen: set[tuple[object, ...]] = set()
    per_choice = [[None, *opts] for _, opts in per_m]
    for combo in itertools.product(*per_choice):
        chosen: Chosen = tuple(c for c in combo if c is not None)
        if not chosen or not admissible(problem, node, chosen, index):
            continue
        sig = set_signature(chosen, ident)
        if sig not in seen:
            seen.add(sig)
            out.append(evaluate(chosen))
    return out, False


def finishing_set(state: State, per_m: Iterable[tuple[str, list[Choice]]]) -> Chosen:
    """The set in which every holding manipulator clamps (its first ``align-clamp`` whose
    clamp no earlier one takes) or, holding a grip that serves nothing, releases; empty
    when some holding manipulator can do neither or nobody holds anything.

    The beam can miss it: its partial sets all keep something held, so their estimate is
    the floor 1 whatever they clamp, and the preview's worst ratio prefers fewer clamps.
    When it reaches the goal it is the one-set end of the plan (:func:`candidates`)."""
    chosen: list[Choice] = []
    taken: set[str] = set()
    for m_id, opts in per_m:
        if state.manipulators[m_id].holding is None:
            continue
        pick: Choice | None = next(
            (
                (label, a)
                for label, a in opts
                if label == "align-clamp" and isinstance(a, ClampCable) and a.clamp not in taken
            ),
            None,
        )
        if pick is None:
            pick = next(((label, a) for label, a in opts if label == "release"), None)
        if pick is None:
            return ()
        if isinstance(pick[1], ClampCable):
            taken.add(pick[1].clamp)
        chosen.append(pick)
    return tuple(chosen)


def priority(
    cand: Candidate, weight: float, guide: float, relaxed: bool = True, blend: float = 0.0
) -> tuple[float, ...]:
    """The frontier's order of ``cand``, less its depth g: (w·h + guide·(interlinks the
    preview predicts taut now + :data:`AFTER` · those taut once the held grips are
    clamped), h, *preview), with h the relaxed estimate moved ``blend`` of the way to the
    rounded one (:func:`tamp.search.estimate.blended`) when ``relaxed`` is set, else the
    rounded one."""
    h = blended(cand.relaxed, cand.h, blend) if relaxed else cand.h
    return rank(h, cand.order, weight, guide)


def rank(h: float, order: tuple[float, ...], weight: float, guide: float) -> tuple[float, ...]:
    """:func:`priority` from its inputs: the estimate ``h`` and the preview ``order``, each
    component rounded to :data:`RANK_DIGITS` decimals (``-0.0`` becomes ``0.0``)."""
    raw = (weight * h + guide * (order[0] + AFTER * order[1]), h, *order)
    return tuple(round(x, RANK_DIGITS) + 0.0 for x in raw)


def admissible(
    problem: Problem, node: Node, chosen: Chosen, index: GoalIndex | None = None
) -> bool:
    """The successor function's rules for a complete set: no grip or clamp taken twice; a
    reposition only beside a grasp or a clamp; a support grasp only when some manipulator
    will hold a grip that can clamp."""
    grips = [(a.cable, a.grip) for _, a in chosen if isinstance(a, GraspCable)]
    clamps = [a.clamp for _, a in chosen if isinstance(a, ClampCable)]
    if len(set(grips)) < len(grips) or len(set(clamps)) < len(clamps):
        return False
    if not grips and not clamps and any(isinstance(a, RepositionManipulator) for _, a in chosen):
        return False  # a move serves the grasp or clamp it accompanies; alone it only wanders
    if any(label == "support-grasp" for label, _ in chosen):
        return _clamp_partner(problem, node, list(chosen), index)  # no one to clamp: idle
    return True


def _clamp_partner(
    problem: Problem, node: Node, chosen: list[tuple[str, Action]], index: GoalIndex | None
) -> bool:
    """True when, after ``chosen``, some manipulator holds a grip serving a reference (one
    that can clamp beside the supports)."""
    holding = {m.id: m.holding for m in node.state.manipulators.values() if m.holding}
    for _, a in chosen:
        if isinstance(a, GraspCable):
            holding[a.manipulator] = (a.cable, a.grip)
        elif isinstance(a, ClampCable | ReleaseManipulator):
            holding.pop(a.manipulator, None)
    clamped = node.state.clamped
    if index is not None:
        return any(index.serves(c, g, clamped) for c, g in holding.values())
    return any(serving_refs(problem, c, g, clamped) for c, g in holding.values())


def resolved(
    problem: Problem, cand: Candidate, options: SearchOptions, index: GoalIndex | None = None
) -> Candidate | None:
    """A repair candidate with its sampler run: its set, key and counts filled in; None when
    the sampler found no set. ``index``: the search's tables (spares the problem's scans)."""
    if cand.sampler is None:
        return cand
    actions, _ = cand.sampler()
    if actions is None:
        return None
    h, relaxed, key, reps = child_of(
        problem, cand.parent, actions, options.pose_resolution, index=index
    )
    return replace(cand, actions=actions, h=h, relaxed=relaxed, key=key, reps=reps, sampler=None)

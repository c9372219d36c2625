"""The admissible estimate of the action sets a state still needs.

Facts the estimate rests on (docs/format.md): a manipulator appears at most once in a set; a clamp
needs the clamping manipulator to hold a grip of that cable, so its grasp is in an earlier
set; clamping frees the manipulator; a plan ends with every manipulator free. So in T more
sets a manipulator clamps at most ⌊(T + b)/2⌋ references, with b = 1 when it already holds
a grip that serves an unclamped goal reference, b = 0 when it is free and b = −1 when it
holds a grip that serves none (it must release before it grasps again). The estimate is the
least T with Σ_m max(0, ⌊(T + b_m)/2⌋) ≥ R (R the unclamped goal references), and at least
1 while anything is held.

Reach: a clamp needs the clamping manipulator to reach the clamp. For a set S of
manipulators, the references whose clamps only members of S reach are clamped by S alone,
so T must also satisfy Σ_{m ∈ S} max(0, ⌊(T + b_m)/2⌋) ≥ R_S (:func:`reach_groups` names
the sets S checked). Each such condition is necessary, so the bound stays a lower bound;
with unlimited reach there is no group and the bound is the one above.
Repositions and geometry only add sets, so it never exceeds the true remainder
(``tests/test_tamp_search.py`` checks it along optimal plans).
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Callable, Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass

from domain.model import Problem
from domain.plan import Action, ClampCable, GraspCable, ReleaseManipulator


def serving_refs(
    problem: Problem, cable_id: str, grip_id: str, clamped: Collection[str]
) -> list[str]:
    """Ids of the unclamped goal references of ``cable_id`` that grip ``grip_id`` can clamp
    (within ``tolerances.grip_to_reference``), nearest first; empty if none."""
    tol = problem.tolerances.grip_to_reference + 1e-12
    cable = problem.cable(cable_id)
    s_g = cable.grip(grip_id).s
    near = [r for r in cable.reference_points if abs(r.s - s_g) <= tol and r.id not in clamped]
    if not near:
        return []  # most grips serve nothing: no scan of the goal for them
    goal = {g.reference for g in problem.goal if g.cable == cable_id}
    refs = [r for r in near if r.id in goal]
    return [r.id for r in sorted(refs, key=lambda r: (abs(r.s - s_g), r.s))]


def unreachable_refs(problem: Problem) -> list[str]:
    """Goal references with no grip point within ``grip_to_reference``: no plan clamps them."""
    tol = problem.tolerances.grip_to_reference + 1e-12
    out = []
    for g in problem.goal:
        cable = problem.cable(g.cable)
        s_r = cable.reference(g.reference).s
        if not any(abs(gp.s - s_r) <= tol for gp in cable.grip_points):
            out.append(g.reference)
    return out


GROUP_UNIONS = 4
"""Up to this many distinct sets of manipulators reaching a clamp, every union of them is a
group of :func:`reach_groups`; beyond it, only the sets themselves."""


@dataclass(frozen=True, slots=True)
class ReachGroup:
    """A set of manipulators (``members``, ids) and the goal references (``refs``) whose
    clamps no manipulator outside it reaches: the members clamp them alone."""

    members: tuple[str, ...]
    refs: frozenset[str]


def reach_groups(problem: Problem) -> tuple[ReachGroup, ...]:
    """The groups whose condition the estimate adds to the all-manipulator one: for each
    union S of the distinct sets of manipulators reaching a goal reference's clamp (each
    such set alone when there are more than :data:`GROUP_UNIONS`), S and the references
    whose clamp only members of S reach. Empty when every manipulator reaches every goal
    clamp. A reference no manipulator reaches is left out (no plan clamps it; any bound is
    admissible there, and :mod:`tamp.search.necessary` says so before the search)."""
    reaching: dict[str, frozenset[str]] = {}
    everyone = frozenset(m.id for m in problem.manipulators)
    for g in problem.goal:
        at = problem.clamp(problem.cable(g.cable).reference(g.reference).clamp).pose.position
        who = frozenset(m.id for m in problem.manipulators if m.can_reach(at))
        if who:
            reaching[g.reference] = who
    distinct = sorted({w for w in reaching.values() if w != everyone}, key=sorted)
    unions = set(distinct)
    if len(distinct) <= GROUP_UNIONS:
        for k in range(2, len(distinct) + 1):
            for combo in itertools.combinations(distinct, k):
                unions.add(frozenset().union(*combo))
    unions.discard(everyone)
    order = [m.id for m in problem.manipulators]
    out = []
    for members in sorted(unions, key=lambda u: (len(u), sorted(u))):
        refs = frozenset(r for r, who in reaching.items() if who <= members)
        if refs:
            out.append(ReachGroup(tuple(m for m in order if m in members), refs))
    return tuple(out)


Terms = Sequence[tuple[int, Sequence[int], int]]
"""The counts of each reach group: (unclamped references, the bonuses b_m of its members
that hold something, its members)."""


def group_terms(
    groups: Sequence[ReachGroup], clamped: Collection[str], bonus_of: Mapping[str, int]
) -> list[tuple[int, list[int], int]]:
    """:data:`Terms` of ``groups`` with ``clamped`` clamped and the holding manipulators'
    b_m in ``bonus_of`` (free ones left out)."""
    out = []
    for group in groups:
        left = sum(1 for r in group.refs if r not in clamped)
        if left:
            bonus = [bonus_of[m] for m in group.members if m in bonus_of]
            out.append((left, bonus, len(group.members)))
    return out


def _bonuses(
    problem: Problem, clamped: Collection[str], holding: Mapping[str, tuple[str, str]]
) -> list[int]:
    """b_m of each manipulator: 1 holding a serving grip, 0 free, −1 holding another."""
    out = []
    for m in problem.manipulators:
        held = holding.get(m.id)
        if held is None:
            out.append(0)
        else:
            out.append(1 if serving_refs(problem, held[0], held[1], clamped) else -1)
    return out


def relaxed_sets(
    problem: Problem, clamped: Collection[str], holding: Mapping[str, tuple[str, str]]
) -> float:
    """The bound of :func:`remaining_sets` without its rounding: (2R − Σ_m b_m) / M, or
    (2R_S − Σ_{m ∈ S} b_m) / |S| of a reach group if larger, at least 1 while anything is
    held (0 at a goal state). Never above ``remaining_sets``
    (⌊(T + b)/2⌋ ≤ (T + b)/2), so admissible too, but it falls with every clamp and every
    serving grasp where the rounded bound stays flat for several sets: the first search
    orders by it (a plateau of equal rounded estimates is otherwise explored breadth first).
    """
    left, bonus, terms = _counts(problem, clamped, holding)
    return relaxed_bound(left, bonus, len(problem.manipulators), bool(holding), terms)


def remaining_sets(
    problem: Problem, clamped: Collection[str], holding: Mapping[str, tuple[str, str]]
) -> int:
    """A lower bound on the action sets that still reach the goal from a state where the
    references ``clamped`` are clamped and manipulator m holds ``holding[m]`` = (cable, grip).

    Returns 0 exactly at a goal state. The bound ignores the shapes (of the geometry it uses
    only which manipulators reach which clamps); a reference no grip can serve is not its
    concern (:func:`unreachable_refs` finds those before the search).
    """
    left, bonus, terms = _counts(problem, clamped, holding)
    return rounded_bound(left, bonus, len(problem.manipulators), bool(holding), terms)


def _counts(
    problem: Problem, clamped: Collection[str], holding: Mapping[str, tuple[str, str]]
) -> tuple[int, list[int], list[tuple[int, list[int], int]]]:
    left = sum(1 for g in problem.goal if g.reference not in clamped)
    if not left:
        return 0, [], []
    bonus = _bonuses(problem, clamped, holding)
    held = {m.id: b for m, b in zip(problem.manipulators, bonus, strict=True) if m.id in holding}
    return left, bonus, group_terms(reach_groups(problem), clamped, held)


def relaxed_bound(
    left: int, bonus: Sequence[int], arms: int, holding: bool, terms: Terms = ()
) -> float:
    """:func:`relaxed_sets` from its counts: ``left`` unclamped goal references, the
    manipulators' ``bonus`` b_m (free ones, b = 0, may be left out), ``arms`` manipulators
    in all, ``holding`` whether any holds a grip; ``terms`` the same counts of each reach
    group (:func:`group_terms`), whose bounds it takes the largest of."""
    if left == 0:
        return 1.0 if holding else 0.0
    if not arms:
        return 2.0 * left
    return max(1.0, *((2 * n - sum(b)) / m for n, b, m in [(left, bonus, arms), *terms]))


def rounded_bound(
    left: int, bonus: Sequence[int], arms: int, holding: bool, terms: Terms = ()
) -> int:
    """:func:`remaining_sets` from the counts of :func:`relaxed_bound`."""
    if left == 0:
        return 1 if holding else 0
    if not arms:
        return 2 * left  # unsolvable anyway; any finite bound is admissible here
    # the bound over every manipulator, then over each reach group (free ones have b = 0)
    return max(
        least_sets(n, [*b, *[0] * (m - len(b))]) for n, b, m in [(left, bonus, arms), *terms]
    )


def child_facts(
    clamped: Collection[str],
    holding: Mapping[str, tuple[str, str]],
    actions: Iterable[Action],
    reference_of: Callable[[str], str],
) -> tuple[set[str], dict[str, tuple[str, str]]]:
    """(clamped references, manipulator id → held (cable, grip)) after ``actions`` from
    ``clamped`` and ``holding``: the facts the estimate is counted from (a clamp at clamp k
    clamps ``reference_of(k)``)."""
    after = set(clamped)
    held = dict(holding)
    for a in actions:
        if isinstance(a, GraspCable):
            held[a.manipulator] = (a.cable, a.grip)
        elif isinstance(a, ClampCable):
            after.add(reference_of(a.clamp))
            held.pop(a.manipulator, None)
        elif isinstance(a, ReleaseManipulator):
            held.pop(a.manipulator, None)
    return after, held


def least_sets(left: int, bonus: Sequence[int]) -> int:
    """The least T ≥ 1 with Σ_m max(0, ⌊(T + b_m)/2⌋) ≥ ``left`` for the manipulators'
    ``bonus`` b_m (non-empty; ``left`` ≥ 1): the bound of :func:`remaining_sets`."""
    return _least_sets(left, tuple(sorted(bonus)))


@functools.lru_cache(maxsize=4096)
def _least_sets(left: int, bonus: tuple[int, ...]) -> int:
    # every term is at most (T + max(b, 0)) / 2, so no T below (2·left − Σ b⁺) / m
    # meets the sum: the count starts there (the beam asks this for every partial set)
    t = max(1, -(-(2 * left - sum(max(b, 0) for b in bonus)) // len(bonus)))
    while sum(max(0, (t + b) // 2) for b in bonus) < left:
        t += 1
    return t


def blended(relaxed: float, rounded: int, blend: float) -> float:
    """The first search's estimate: ``relaxed`` moved the fraction ``blend`` (in [0, 1])
    of the way to ``rounded``. Both bounds are admissible, so the blend is too, and it
    lies between them.

    The relaxed bound spreads the remaining clamps over every manipulator, so with many
    manipulators and few references left it is about 1 whatever is held: the states after
    a set that clamps all it can and after one that repositions some holders instead look
    alike, and one more set costs more than the estimate gains, so a weighted search
    expands every sibling of such a plateau before going deeper. The rounded bound counts
    whole clamps and falls by one per set along such a plan."""
    return relaxed + blend * (rounded - relaxed)

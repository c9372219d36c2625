"""Planning a problem by its interlink components, and merging their plans into shared sets.

Interlinks carry no load and cables do not touch each other (docs/model.md), so a cable can
only be torn by an action on a cable an interlink chain reaches. The cables of two components
of the interlink graph (:func:`domain.graph.components`) are mechanically independent: a
plan of one component is valid whatever the other components do at the same time, provided
no manipulator is asked to do two things at once. So each component is planned alone, as a
sub-problem with every manipulator (:func:`component_problem`), and the plans are merged
(:func:`merge_plans`): each component's sets keep their order, and a component's whole plan
is shifted to the earliest set index from which none of its manipulators is busy with
another component (acting in a set, or holding a grip between its grasp and its clamp or
release). Components whose plans use disjoint manipulators therefore run side by side, and
the merged plan has fewer sets than their concatenation.

Planners only ever see one component: a small problem is planned as fast as it would be
alone, and one component's plan does not depend on the others (a test checks both).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from domain.graph import components
from domain.model import Problem
from domain.plan import Action, ActionSet, Plan, held_spans
from domain.validate import validate_plan
from tamp.planning import Deadline, Planner, PlannerConfig, PlanResult, PlanStatus

log = logging.getLogger(__name__)

FOREVER = math.inf
"""The end of a busy interval of a manipulator still holding at the end of its plan."""

_NOT_ADDITIVE: dict[str, str] = {
    "seed": "first",
    "shape_memo_size": "max",
    "planner": "first",
    "lower_bound": "max",
    "motion_samples": "max",
    "gap": "max",
}
"""Stats keys that are not summed over components: how each is combined instead (a merged
plan needs at least as many sets as its hardest component; its ``gap`` is recomputed)."""


def component_problem(problem: Problem, cables: frozenset[str]) -> Problem:
    """The sub-problem of ``problem`` made of the cables ``cables`` (one component).

    Returns a :class:`Problem` with the same name, tolerances and manipulators, the given
    cables in file order, the interlinks between them, the goal items on them and the clamps
    their reference points name (clamps no reference names are kept too: they constrain
    nothing). Raises ValueError when an interlink joins a cable of ``cables`` to one outside
    it (``cables`` is not a union of components).
    """
    own = [c for c in problem.cables if c.id in cables]
    links = []
    for link in problem.interlinks:
        inside = [end.cable in cables for end in link.ends]
        if all(inside):
            links.append(link)
        elif any(inside):
            raise ValueError(f"interlink {link.id} leaves the component {sorted(cables)}")
    named = {r.clamp for c in problem.cables for r in c.reference_points}
    mine = {r.clamp for c in own for r in c.reference_points}
    clamps = tuple(k for k in problem.clamps if k.id in mine or k.id not in named)
    goal = tuple(g for g in problem.goal if g.cable in cables)
    return replace(
        problem,
        cables=tuple(own),
        clamps=clamps,
        interlinks=tuple(links),
        goal=goal,
        metadata=None,
    )


@dataclass(frozen=True, slots=True)
class Busy:
    """When manipulator ``manipulator`` is busy in a plan: set indices ``start`` to ``end``
    inclusive (``end`` is :data:`FOREVER` when it still holds at the end of the plan)."""

    manipulator: str
    start: int
    end: float


def busy_intervals(sets: Sequence[ActionSet]) -> list[Busy]:
    """The intervals in which the manipulators of ``sets`` are busy: from a grasp to the
    clamp or release that frees the manipulator (:func:`domain.plan.held_spans`), and every
    set a free manipulator acts in.

    Returns one :class:`Busy` per such interval, in order of their start.
    """
    spans = held_spans(sets)
    out = [Busy(h.manipulator, h.start, FOREVER if h.end is None else h.end) for h in spans]
    for i, actions in enumerate(sets):
        for a in actions:
            if not any(b.manipulator == a.manipulator and b.start <= i <= b.end for b in out):
                out.append(Busy(a.manipulator, i, i))  # a reposition of a free manipulator
    return sorted(out, key=lambda b: (b.start, b.manipulator))


def reach_needs(problem: Problem, plan: Plan) -> dict[str, list[np.ndarray]]:
    """Where each manipulator of ``plan`` goes: manipulator id → the positions (3,) [m] it
    holds at the end of every set it acts in (a grip, a clamp, a reposition target), from a
    replay of ``plan`` on ``problem``. Empty when no manipulator of ``problem`` has a limited
    reach (then any manipulator can do any other's part, and nothing is replayed)."""
    if all(m.reach is None for m in problem.manipulators):
        return {}
    states = validate_plan(problem, plan).states
    out: dict[str, list[np.ndarray]] = {}
    for k, actions in enumerate(plan.action_sets):
        for a in actions:
            pose = states[k + 1].manipulators[a.manipulator].pose
            out.setdefault(a.manipulator, []).append(pose.position)
    return out


def _conflicts(intervals: Sequence[Busy], offset: int, taken: Sequence[Busy]) -> bool:
    for b in intervals:
        lo, hi = b.start + offset, b.end + offset
        if any(lo <= t.end and t.start <= hi for t in taken):
            return True
    return False


def _assignment(
    problem: Problem,
    intervals: dict[str, list[Busy]],
    needs: dict[str, list[np.ndarray]],
    offset: int,
    taken: dict[str, list[Busy]],
) -> dict[str, str] | None:
    """Manipulator of the plan → manipulator that does its part, when the plan is placed at
    ``offset``: each must reach what the other reached and be idle when it is busy. The
    identity when it fits, else a maximum bipartite matching; None when none covers all."""

    def fits(m: str, other: str) -> bool:
        if _conflicts(intervals[m], offset, taken.get(other, ())):
            return False
        man = problem.manipulator(other)
        return all(man.can_reach(p) for p in needs.get(m, ()))

    used = list(intervals)
    if all(fits(m, m) for m in used):
        return {m: m for m in used}
    can = {m: [o.id for o in problem.manipulators if fits(m, o.id)] for m in used}
    return matching(used, can)


def matching(left: Sequence[str], options: dict[str, list[str]]) -> dict[str, str] | None:
    """A matching of every id of ``left`` to one of its ``options``, no option taken twice
    (Kuhn's augmenting paths, a free option first, tried in the given orders, so every run
    gives the same one; networkx's Hopcroft–Karp walks sets, whose order changes with the
    hash seed); None when no matching covers them all."""
    owner: dict[str, str] = {}  # option → the id of left it serves

    def augment(m: str, seen: set[str]) -> bool:
        for other in options[m]:  # a free option first: the identity stays where it can
            if other not in owner and other not in seen:
                seen.add(other)
                owner[other] = m
                return True
        for other in options[m]:
            if other in seen:
                continue
            seen.add(other)
            if augment(owner[other], seen):
                owner[other] = m
                return True
        return False

    for m in left:
        if not augment(m, set()):
            return None
    served = {m: other for other, m in owner.items()}
    return {m: served[m] for m in left}


def merge_plans(problem: Problem, parts: Sequence[tuple[Problem, Plan]]) -> Plan | None:
    """One plan of ``problem`` from the plans of its independent components: ``parts`` are
    (component problem, its plan) pairs.

    The longest plan is placed first, each next one at the smallest set offset at which
    every manipulator it uses (or one that can stand in for it: one that reaches every
    position it reached, :func:`reach_needs`) is idle through its busy intervals
    (:func:`busy_intervals`); a stand-in does exactly the part it takes over. Returns the
    merged :class:`Plan` (a set holds the actions of the plans placed there, in placement
    order), or None when a plan cannot be placed (another component's plan leaves a
    manipulator holding for good).
    """
    plans = [plan for _, plan in parts]
    order = sorted(range(len(plans)), key=lambda i: (-len(plans[i].action_sets), i))
    taken: dict[str, list[Busy]] = {}
    merged: list[list[Action]] = []
    for i in order:
        sets = plans[i].action_sets
        intervals: dict[str, list[Busy]] = {}
        for b in busy_intervals(sets):
            intervals.setdefault(b.manipulator, []).append(b)
        needs = reach_needs(*parts[i]) if len(parts) > 1 else {}
        placed = None
        for offset in range(len(merged) + 1):
            rename = _assignment(problem, intervals, needs, offset, taken)
            if rename is not None:
                placed = offset, rename
                break
        if placed is None:
            return None
        offset, rename = placed
        for m, busy in intervals.items():
            taken.setdefault(rename[m], []).extend(
                Busy(rename[m], b.start + offset, b.end + offset) for b in busy
            )
        merged += [[] for _ in range(offset + len(sets) - len(merged))]
        for k, actions in enumerate(sets):
            merged[offset + k].extend(
                replace(a, manipulator=rename[a.manipulator]) for a in actions
            )
    return Plan(problem.name, tuple(tuple(s) for s in merged if s))


def combined_stats(per_component: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The planners' stats of every component as one dict: numbers summed, except the keys
    of :data:`_NOT_ADDITIVE` (the first value, or the largest); lists concatenated in order
    (a symbolic plan: the components' plans one after the other are a sequential plan of the
    whole); other values from the first component that has them."""
    out: dict[str, Any] = {}
    for stats in per_component:
        for key, value in stats.items():
            how = _NOT_ADDITIVE.get(key)
            if key not in out:
                out[key] = value
            elif how == "max":
                out[key] = max(out[key], value)
            elif how is None and isinstance(value, int | float) and not isinstance(value, bool):
                out[key] = out[key] + value
            elif how is None and isinstance(value, list | tuple):
                out[key] = [*out[key], *value]
    return out


def plan_by_components(
    problem: Problem, planner: Planner, config: PlannerConfig, deadline: Deadline | None = None
) -> PlanResult:
    """Plan ``problem`` with ``planner`` one interlink component at a time and merge, by
    ``deadline`` (default: ``config.time_limit_s`` from now).

    A problem of one component is planned as it is. Otherwise each component is planned
    alone (:func:`component_problem`), smallest first, with the time left of the run's
    deadline (with ``config.optimize``, an equal share of what is left, so that every
    component can improve its plan). Returns the merged plan; the first component that is
    not solved ends the run with its status and its reason (prefixed with its cables). When
    the plans cannot be merged (:func:`merge_plans`), the whole problem is planned as one.
    With ``config.optimize`` the time the components leave (at least 1 s) goes to the
    whole problem, and the better plan is kept (``optimize_whole`` in the stats says which).
    The merged plan is replayed once; should it not validate, the plans are concatenated
    instead (``merge_fallbacks`` 1 in the stats). ``stats`` are the components' combined
    (:func:`combined_stats`), with ``components``, the number of components, ``time_s``
    the wall time of the whole run and the merged plan's ``action_sets`` and ``actions``.
    """
    deadline = config.deadline() if deadline is None else deadline
    parts = components(problem)
    if len(parts) == 1:
        return planner(problem, config, deadline=deadline)
    if config.optimize:
        return _optimized(problem, planner, config, parts, deadline)
    return _by_parts(problem, planner, config, parts, deadline)


def _optimized(
    problem: Problem,
    planner: Planner,
    config: PlannerConfig,
    parts: list[frozenset[str]],
    deadline: Deadline,
) -> PlanResult:
    """``config.optimize``: the components first, with the whole time limit; what they
    leave (an anytime planner that proves its plans optimal stops early) goes to the whole
    problem, since searched whole a planner can interleave the networks set by set, which
    optimal plans of each network merged need not do. The better solved plan (fewest sets,
    then actions) is returned, ``stats['optimize_whole']`` 1 when it is the whole one."""
    first = _by_parts(problem, planner, config, parts, deadline)
    if first.status is not PlanStatus.SOLVED:
        return first  # a component without a plan, or out of time
    if deadline.remaining() < 1.0:
        return _marked(first, len(parts), 0)
    whole = planner(problem, config, deadline=deadline)
    best = first
    if whole.plan is not None and (
        first.plan is None
        or (len(whole.plan.action_sets), whole.plan.n_actions)
        < (len(first.plan.action_sets), first.plan.n_actions)
    ):
        best = whole
    bounds = [r.stats["lower_bound"] for r in (first, whole) if "lower_bound" in r.stats]
    marked = _marked(best, len(parts), int(best is whole), max(bounds, default=None))
    if best is whole and "first_plan_ms" in first.stats:
        # the first whole plan was the components' (whole's own counts from its start)
        _first_plan(marked.stats, first.stats, 0)
    return marked


def _marked(
    result: PlanResult, n_parts: int, whole: int, lower_bound: int | None = None
) -> PlanResult:
    stats = {**result.stats, "components": n_parts, "optimize_whole": whole}
    if lower_bound is not None and result.plan is not None:
        stats["lower_bound"] = lower_bound
        stats["gap"] = len(result.plan.action_sets) - lower_bound
    plan = None if result.plan is None else replace(result.plan, stats=stats)
    return PlanResult(plan, result.status, result.reason, stats, result.trace, result.proof)


def _by_parts(
    problem: Problem,
    planner: Planner,
    config: PlannerConfig,
    parts: list[frozenset[str]],
    deadline: Deadline,
) -> PlanResult:
    t0 = time.perf_counter()
    plans: list[tuple[Problem, Plan]] = []
    stats: list[dict[str, Any]] = []
    trace: list[str] = []
    # smallest first: a component without a plan is usually found out soonest there
    by_size = sorted(range(len(parts)), key=lambda i: (len(parts[i]), i))
    last_start = t0
    for done, k in enumerate(by_size):
        last_start = time.perf_counter()
        cables = parts[k]
        share = 1.0 / (len(parts) - done) if config.optimize else 1.0
        sub = component_problem(problem, cables)
        names = ", ".join(c.id for c in sub.cables)
        log.info("%s: component %d/%d (%s)", problem.name, k + 1, len(parts), names)
        result = planner(sub, config, deadline=deadline.share(share))
        stats.append(result.stats)
        if config.trace:
            trace += [f"component {k + 1}/{len(parts)}: {names}", *result.trace]
        if result.status is not PlanStatus.SOLVED or result.plan is None:
            combined = _finish(combined_stats(stats), len(parts), t0, None)
            _first_plan(combined, {}, 0)  # no whole plan
            reason = f"component {k + 1}/{len(parts)} ({names}): {result.reason}"
            return PlanResult(None, result.status, reason, combined, tuple(trace), result.proof)
        plans.append((sub, result.plan))
    merged = merge_plans(problem, plans)
    if merged is None:
        log.info("%s: component plans cannot be merged; planning it whole", problem.name)
        return planner(problem, config, deadline=deadline)
    fallback = 0
    if not validate_plan(problem, merged).valid:
        # not expected (a network replays as alone); the concatenation has one component
        # per set, so each set is exactly a set of that component's own plan
        log.warning("%s: the merged plan does not validate; concatenating", problem.name)
        merged = Plan(problem.name, tuple(s for _, p in plans for s in p.action_sets))
        fallback = 1
    combined = _finish(combined_stats(stats), len(parts), t0, merged)
    combined["merge_fallbacks"] = fallback
    _first_plan(combined, stats[-1], round(1000 * (last_start - t0)))
    return PlanResult(
        Plan(problem.name, merged.action_sets, combined),
        PlanStatus.SOLVED,
        "",
        combined,
        tuple(trace),
    )


def _first_plan(combined: dict[str, Any], last: dict[str, Any], before_ms: int) -> None:
    """Set ``combined['first_plan_ms']``: a whole plan exists once the last component has its
    first plan, ``before_ms`` after the run started (the components run one after the
    other). The components' own ``incumbent_ms`` and ``search_plan_ms`` count from their own
    starts, so a sum of them means nothing: they are dropped."""
    for key in ("first_plan_ms", "incumbent_ms", "search_plan_ms"):
        combined.pop(key, None)
    if "first_plan_ms" in last:
        combined["first_plan_ms"] = before_ms + last["first_plan_ms"]


def _finish(stats: dict[str, Any], n: int, t0: float, plan: Plan | None) -> dict[str, Any]:
    stats["components"] = n
    stats["time_s"] = round(time.perf_counter() - t0, 4)
    stats["action_sets"] = 0 if plan is None else len(plan.action_sets)
    stats["actions"] = 0 if plan is None else plan.n_actions
    if plan is not None and "lower_bound" in stats:
        stats["gap"] = len(plan.action_sets) - stats["lower_bound"]
    return stats

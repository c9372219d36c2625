"""``plan_tamp``: the hybrid search registered as planner ``tamp``.

Anytime: the first plan comes from a weighted best-first search (g + w·h); with
``optimize`` the search continues as A* (w = 1) bounded by the incumbent until the time
limit, for fewer action sets, then fewer actions. Every plan it returns has been replayed
by :func:`domain.validate.validate_plan` with a fresh oracle, at the set ends and along
the motion, and is valid.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace

from domain.checks import describe, state_violations
from domain.model import Problem
from domain.plan import Plan
from domain.shapes import Mechanics
from domain.state import initial_state
from domain.validate import validate_plan
from tamp.bookkeeping import run_stats
from tamp.heuristic import plan_heuristic
from tamp.planning import Deadline, PlannerConfig, PlanResult, PlanStatus, Proof
from tamp.search.best_first import Bound, best_first
from tamp.search.context import Search
from tamp.search.estimate import unreachable_refs
from tamp.search.necessary import refutation
from tamp.search.node import Node
from tamp.search.options import SearchOptions, search_options
from tamp.search.oracle import Oracle
from tamp.search.space import TampSpace

Strategy = Callable[[Search, Node, Callable[[Node], bool]], "Node | None"]
"""A search from the root that returns a goal node the acceptance test took, or None."""


def plan_tamp(
    problem: Problem,
    config: PlannerConfig,
    options: SearchOptions | None = None,
    *,
    deadline: Deadline | None = None,
) -> PlanResult:
    """Plan ``problem`` with the hybrid search (weighted best-first, then with ``optimize``
    A* bounded by the incumbent).

    Returns a :class:`PlanResult`: SOLVED with a valid plan; INFEASIBLE when the initial
    state breaks a rule; NO_PLAN ("no plan within the strategy set") with what blocks when
    a necessary condition fails before the search (:mod:`tamp.search.necessary`, with
    ``options.prove_no_plan``) or the search space is exhausted; TIMEOUT when the time
    limit comes first.
    """
    opts = search_options(options, config)
    optimize = opts.optimize if opts.optimize is not None else config.optimize
    t0 = time.perf_counter()
    deadline = config.deadline() if deadline is None else deadline
    use_incumbent = opts.portfolio and opts.robust is None  # the heuristic plans nominally
    incumbent = heuristic_incumbent(problem, config, opts, deadline) if use_incumbent else None
    incumbent_ms = round(1000 * (time.perf_counter() - t0))  # the heuristic's plan in hand
    first_bound = None
    search_deadline = deadline
    if incumbent is not None:
        first_bound = Bound(len(incumbent.action_sets), incumbent.n_actions)
        if not optimize:
            took = time.perf_counter() - t0
            patience = opts.patience * took + opts.patience_floor_s
            search_deadline = deadline.within(patience)

    def strategy(search: Search, root: Node, accept: Callable[[Node], bool]) -> Node | None:
        if first_bound is not None:
            search.counters.incumbent_ms = incumbent_ms
            search.counters.first_plan_ms = incumbent_ms
        if opts.prove_no_plan:
            search.proof = refutation(problem, root.state, search.oracle.mech)
            if search.proof is not None:
                search.note(f"proved before searching: {search.proof[1]}")
                return None
        if first_bound is not None and first_bound.sets <= root.h and not optimize:
            search.lower_bound = first_bound.sets  # the incumbent has the fewest sets
            search.note("the heuristic's plan meets the lower bound: no search")
            return None
        blend = opts.blend if len(problem.manipulators) >= opts.blend_from else 0.0
        greedy = TampSpace(
            search, root, accept, weight=opts.weight, guide=opts.guide, relaxed=True, blend=blend
        )
        found = best_first(search, greedy, first_bound)
        if found is None:
            if first_bound is not None and _exhausted(search):
                search.lower_bound = first_bound.sets  # nothing beats the incumbent
            return None
        search.counters.plans_found += 1
        search.counters.search_plan_ms = round(1000 * (time.perf_counter() - search.started))
        if search.counters.first_plan_ms is None:
            search.counters.first_plan_ms = search.counters.search_plan_ms
        search.note(f"first plan: {found.g} action sets, {found.n_actions} actions")
        best = found
        while optimize and not search.out_of_time() and best.g > search.lower_bound:
            better = best_first(
                search, TampSpace(search, root, accept), Bound(best.g, best.n_actions)
            )
            if better is None:
                if _exhausted(search):
                    # the bounded A* exhausted every node with g + h <= best.g: no plan of
                    # the strategy set has fewer sets (at the search's resolution)
                    search.lower_bound = best.g
                break
            search.counters.plans_found += 1
            search.note(f"better plan: {better.g} action sets, {better.n_actions} actions")
            best = better
        return best

    result = run_search(problem, config, opts, strategy, search_deadline, t0)
    if incumbent is None or result.status is PlanStatus.SOLVED:
        return result
    return _incumbent_result(problem, incumbent, result, t0)


def heuristic_incumbent(
    problem: Problem, config: PlannerConfig, options: SearchOptions, deadline: Deadline
) -> Plan | None:
    """The heuristic planner's plan of ``problem`` (run with ``options.portfolio_share`` of
    the time ``deadline`` leaves), when it is valid with ``options.motion_samples``; None
    otherwise (no plan, out of time, or a plan that breaks a rule inside a motion)."""
    found = plan_heuristic(
        problem, replace(config, trace=False), deadline=deadline.share(options.portfolio_share)
    )
    if found.plan is None:
        return None
    if recheck(problem, found.plan, options.motion_samples):
        return None
    return found.plan


def _exhausted(search: Search) -> bool:
    """True when the last best-first pass ran out of candidates having enumerated every set
    of every node it expanded: neither given up (:func:`_gave_up`) nor pruned by the beam,
    which keeps a few sets of many, so its failure proves no bound."""
    return not _gave_up(search) and not search.counters.beam_expansions


def _gave_up(search: Search) -> bool:
    """True when the last best-first pass stopped at the time limit or the expansion cap
    (so its failure proves nothing)."""
    return bool(search.counters.timed_out or search.counters.expansion_cap)


def _incumbent_result(
    problem: Problem, incumbent: Plan, searched: PlanResult, t0: float
) -> PlanResult:
    """SOLVED with the heuristic's ``incumbent`` plan, which the search did not beat
    (``searched``: how the search ended; its counters are kept). Its lower bound is the
    search's: the incumbent's length when the search exhausted every shorter plan (or the
    root's estimate already equals it), else the root's estimate."""
    stats = dict(searched.stats)
    sets = len(incumbent.action_sets)
    bound = stats.get("lower_bound", 0)
    stats.update(
        time_s=round(time.perf_counter() - t0, 4),
        action_sets=sets,
        actions=incumbent.n_actions,
        incumbent="heuristic",
        lower_bound=min(bound, sets),
        gap=sets - min(bound, sets),
    )
    return PlanResult(
        Plan(problem.name, incumbent.action_sets, stats), PlanStatus.SOLVED, "", stats
    )


def run_search(
    problem: Problem,
    config: PlannerConfig,
    options: SearchOptions | None,
    strategy: Strategy,
    deadline: Deadline | None = None,
    t0: float | None = None,
) -> PlanResult:
    """Set up a search (oracle, root, early verdicts), run ``strategy`` until ``deadline``
    (the config's when None) and report; ``t0``: when the run started (now when None)."""
    t0 = time.perf_counter() if t0 is None else t0
    options = search_options(options, config)
    mech = Mechanics(problem)
    oracle = Oracle(problem, mech, options.motion_samples, robust=options.robust)
    deadline = config.deadline() if deadline is None else deadline
    search = Search.create(problem, config, options, oracle, deadline, t0)
    state = initial_state(problem, mech)
    broken = state_violations(problem, state)
    if broken:
        reason = f"the initial state breaks a rule: {describe(broken)}"
        return _result(search, None, PlanStatus.INFEASIBLE, reason, t0)
    lost = unreachable_refs(problem)
    if lost:
        reason = f"no plan within the strategy set: no grip point serves {', '.join(lost)}"
        search.proof = (Proof.NO_GRIP, reason)
        return _result(search, None, PlanStatus.NO_PLAN, reason, t0)
    root = search.root(state)
    search.lower_bound = root.h
    search.note(
        f"plan {problem.name}: {len(problem.goal)} references, {len(problem.manipulators)} "
        f"manipulators; estimate {root.h} action sets"
    )

    def accept(node: Node) -> bool:
        plan = Plan(problem.name, node.sets())
        why = recheck(problem, plan, options.motion_samples)
        if why:
            search.counters.rejected_on_replay += 1
            search.note(f"plan of {node.g} sets rejected on replay: {why}")
            return False
        return True

    found = strategy(search, root, accept)
    if found is None:
        return _failure(search, t0)
    return _result(search, Plan(problem.name, found.sets()), PlanStatus.SOLVED, "", t0)


def recheck(problem: Problem, plan: Plan, motion_samples: int) -> str:
    """Why ``plan`` fails a fresh replay with ``motion_samples``, or ''. The replay checks the
    set ends too, in the states a replay without samples reaches (samples never change
    them), so it is the verdict of both."""
    report = validate_plan(problem, plan, motion_samples=motion_samples)
    return "" if report.valid else describe(report.violations)


def _failure(search: Search, t0: float) -> PlanResult:
    if search.counters.timed_out:
        reason = f"time limit of {search.config.time_limit_s:g} s reached"
        return _result(search, None, PlanStatus.TIMEOUT, reason, t0)
    if search.counters.expansion_cap:
        reason = f"expansion cap of {search.options.max_expansions} reached"
        return _result(search, None, PlanStatus.TIMEOUT, reason, t0)
    blocks = search.blocking_reason()
    if search.proof is not None:
        blocks = "; ".join([search.proof[1], *search.blockers()])
        search.counters.proved_before_search = 1
    reason = f"no plan within the strategy set: {blocks}"
    search.note(reason)
    return _result(search, None, PlanStatus.NO_PLAN, reason, t0)


def _result(
    search: Search, plan: Plan | None, status: PlanStatus, reason: str, t0: float
) -> PlanResult:
    oracle = search.oracle
    stats = run_stats(
        "tamp",
        plan,
        t0,
        oracle.mech.stats(),
        search.counters,
        motion_samples=search.options.motion_samples,
        pruned_by_oracle=dict(sorted(oracle.pruned.items())),
        oracle_calls=oracle.calls,
        oracle_memo_hits=oracle.memo_hits,
        conflict_hits=oracle.conflicts.hits,
        **(oracle.corners.stats() if oracle.corners is not None else {}),
    )
    stats["lower_bound"] = search.lower_bound
    if plan is not None:
        stats["gap"] = len(plan.action_sets) - search.lower_bound
        plan = Plan(plan.problem, plan.action_sets, stats)
    proof = search.proof[0] if search.proof is not None and plan is None else None
    return PlanResult(plan, status, reason, stats, tuple(search.trace), proof)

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
from typing import Any

from domain.checks import state_violations
from domain.model import Problem
from domain.plan import Plan
from domain.shapes import Mechanics
from domain.state import initial_state
from domain.validate import validate_plan
from tamp.heuristic.memory import describe
from tamp.planner import PlannerConfig, PlanResult, PlanStatus
from tamp.search.best_first import Bound, best_first
from tamp.search.context import Search
from tamp.search.estimate import unreachable_refs
from tamp.search.necessary import no_plan_reason
from tamp.search.node import Node
from tamp.search.options import SearchOptions
from tamp.search.oracle import Oracle

Strategy = Callable[[Search, Node, Callable[[Node], bool]], "Node | None"]
"""A search from the root that returns a goal node the acceptance test took, or None."""


def plan_tamp(
    problem: Problem, config: PlannerConfig, options: SearchOptions | None = None
) -> PlanResult:
    """Plan ``problem`` with the hybrid search (weighted best-first, then with ``optimize``
    A* bounded by the incumbent).

    Returns a :class:`PlanResult`: SOLVED with a valid plan; INFEASIBLE when the initial
    state breaks a rule; NO_PLAN ("no plan within the strategy set") with what blocks when
    a necessary condition fails before the search (:mod:`tamp.search.necessary`, with
    ``options.prove_no_plan``) or the search space is exhausted; TIMEOUT when the time
    limit comes first.
    """
    opts = options if options is not None else SearchOptions()
    optimize = opts.optimize if opts.optimize is not None else config.optimize

    def strategy(search: Search, root: Node, accept: Callable[[Node], bool]) -> Node | None:
        if opts.prove_no_plan:
            search.proof = no_plan_reason(problem, root.state)
            if search.proof:
                search.note(f"proved before searching: {search.proof}")
                return None
        blend = opts.blend if len(problem.manipulators) >= opts.blend_from else 0.0
        found = best_first(
            search, root, opts.weight, accept, guide=opts.guide, relaxed=True, blend=blend
        )
        if found is None:
            return None
        search.counters["plans_found"] += 1
        search.counters["first_plan_ms"] = round(1000 * (time.perf_counter() - search.started))
        search.note(f"first plan: {found.g} action sets, {found.n_actions} actions")
        best = found
        while optimize and not search.out_of_time() and best.g > root.h:
            better = best_first(search, root, 1.0, accept, Bound(best.g, best.n_actions))
            if better is None:
                break
            search.counters["plans_found"] += 1
            search.note(f"better plan: {better.g} action sets, {better.n_actions} actions")
            best = better
        return best

    return run_search(problem, config, opts, strategy)


def run_search(
    problem: Problem, config: PlannerConfig, options: SearchOptions | None, strategy: Strategy
) -> PlanResult:
    """Set up a search (oracle, root, early verdicts), run ``strategy`` and report."""
    t0 = time.perf_counter()
    options = options if options is not None else SearchOptions()
    mech = Mechanics(problem)
    oracle = Oracle(problem, mech, options.motion_samples, robust=options.robust)
    search = Search(problem, config, options, oracle, config.deadline(), started=t0)
    state = initial_state(problem, mech)
    broken = state_violations(problem, state)
    if broken:
        reason = f"the initial state breaks a rule: {describe(broken)}"
        return _result(search, None, PlanStatus.INFEASIBLE, reason, t0)
    lost = unreachable_refs(problem)
    if lost:
        reason = f"no plan within the strategy set: no grip point serves {', '.join(lost)}"
        return _result(search, None, PlanStatus.NO_PLAN, reason, t0)
    root = search.root(state)
    search.note(
        f"plan {problem.name}: {len(problem.goal)} references, {len(problem.manipulators)} "
        f"manipulators; estimate {root.h} action sets"
    )

    def accept(node: Node) -> bool:
        plan = Plan(problem.name, node.sets())
        why = recheck(problem, plan, options.motion_samples)
        if why:
            search.counters["rejected_on_replay"] += 1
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
    if search.counters["timed_out"]:
        reason = f"time limit of {search.config.time_limit_s:g} s reached"
        return _result(search, None, PlanStatus.TIMEOUT, reason, t0)
    if search.counters["expansion_cap"]:
        reason = f"expansion cap of {search.options.max_expansions} reached"
        return _result(search, None, PlanStatus.TIMEOUT, reason, t0)
    blocks = search.blocking_reason()
    if search.proof:
        blocks = search.proof + ("" if blocks.startswith("no candidate") else f"; {blocks}")
        search.counters["proved_before_search"] = 1
    reason = f"no plan within the strategy set: {blocks}"
    search.note(reason)
    return _result(search, None, PlanStatus.NO_PLAN, reason, t0)


def _result(
    search: Search, plan: Plan | None, status: PlanStatus, reason: str, t0: float
) -> PlanResult:
    oracle = search.oracle
    stats: dict[str, Any] = {
        "planner": "tamp",
        "success": plan is not None,
        "time_s": round(time.perf_counter() - t0, 4),
        "action_sets": len(plan.action_sets) if plan else 0,
        "actions": plan.n_actions if plan else 0,
        "expansions": search.counters["expansions"],
        "generated": search.counters["generated"],
        "pruned_by_oracle": dict(sorted(oracle.pruned.items())),
        "oracle_calls": oracle.calls,
        "oracle_memo_hits": oracle.memo_hits,
        "conflict_hits": oracle.conflicts.hits,
        **oracle.mech.stats(),
        **(oracle.corners.stats() if oracle.corners is not None else {}),
        "cache_hits": oracle.mech.memo_hits,
        **{
            k: v for k, v in sorted(search.counters.items()) if k not in ("expansions", "generated")
        },
    }
    if plan is not None:
        plan = Plan(plan.problem, plan.action_sets, stats)
    return PlanResult(plan, status, reason, stats, tuple(search.trace))

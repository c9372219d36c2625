"""The heuristic planner of paper §V as a registered planner: ``plan_heuristic``.

It aligns the goal's reference points in order with Algorithm 1 from the initial state.
Every alignment accepted at the top level is replayed exactly as the validator replays a
plan (a fresh shape oracle that sees only the committed sets), so every plan it returns is
valid; sets that cannot interact are merged when the merged plan validates too.
"""

from __future__ import annotations

import time

from domain.checks import describe, state_violations
from domain.model import Problem
from domain.plan import ActionSet, Plan
from domain.progress import stage
from domain.validate import end_violations, validate_plan
from tamp.bookkeeping import run_stats
from tamp.heuristic.align_list import align_reference_point_list
from tamp.heuristic.compact import compact_sets
from tamp.heuristic.memory import Context, Memory, Replay
from tamp.planning import Deadline, PlannerConfig, PlanResult, PlanStatus


def plan_heuristic(
    problem: Problem, config: PlannerConfig, *, deadline: Deadline | None = None
) -> PlanResult:
    """Plan ``problem`` with the paper's heuristic planner (Algorithms 1–5).

    Returns a :class:`PlanResult` with a valid plan (``SOLVED``), or with plan None and the
    reason: ``NO_PLAN`` when every reference point left failed (with what was tried),
    ``TIMEOUT`` at the time limit, ``INFEASIBLE`` when the initial state already breaks a
    rule.
    """
    t0 = time.perf_counter()
    deadline = config.deadline() if deadline is None else deadline
    ctx = Context.create(problem, config, deadline)
    refs = [(g.cable, g.reference) for g in problem.goal]
    with stage("aligning reference points", total=len(refs)) as advance:
        replay = Replay.create(problem, deadline, advance)
        memory = Memory(replay.state)
        ctx.note(
            f"plan {problem.name}: align {len(refs)} reference points "
            f"with {len(problem.manipulators)} manipulators"
        )
        broken = state_violations(problem, memory.state)
        if broken:
            reason = f"the initial state breaks a rule: {describe(broken)}"
            return _result(ctx, None, reason, t0, memory, replay, PlanStatus.INFEASIBLE)
        result = align_reference_point_list(ctx, memory, memory.free(), (), refs, replay)
    if result.memory is None:
        ctx.note(f"no plan: {result.reason}")
        status = PlanStatus.TIMEOUT if ctx.out_of_time() else PlanStatus.NO_PLAN
        return _result(ctx, None, result.reason, t0, memory, replay, status)
    final = result.memory
    sets = final.sets
    if config.compact:
        sets = _compacted(ctx, problem, sets, replay.elapsed_s)
    broken = end_violations(problem, final.state)
    if broken:
        reason = f"internal error: the plan ends with {describe(broken)}"
        return _result(ctx, None, reason, t0, final, replay, PlanStatus.ERROR)
    plan = Plan(problem.name, sets)
    ctx.note(f"plan found: {len(plan.action_sets)} action sets, {plan.n_actions} actions")
    return _result(ctx, plan, "", t0, final, replay, PlanStatus.SOLVED)


def _compacted(
    ctx: Context, problem: Problem, sets: tuple[ActionSet, ...], cost_s: float
) -> tuple[ActionSet, ...]:
    """``sets`` merged by :func:`compact_sets` when the merged plan validates; unmerged when
    it does not or when the time left is below ``cost_s``, what replaying the plan took
    (about what validating the merged plan costs)."""
    merged = compact_sets(sets)
    if len(merged) == len(sets):
        return sets
    if ctx.time_left() < cost_s:
        ctx.note("time limit reached: action sets kept unmerged")
        return sets
    with stage("replay/validate"):
        valid = validate_plan(problem, Plan(problem.name, merged)).valid
    if not valid:
        ctx.note("merging action sets breaks the plan: kept unmerged")
        return sets
    ctx.note(f"merged {len(sets)} action sets into {len(merged)}")
    return merged


def _result(
    ctx: Context,
    plan: Plan | None,
    reason: str,
    t0: float,
    memory: Memory,
    replay: Replay,
    status: PlanStatus,
) -> PlanResult:
    replayed = replay.mech.stats()
    stats = run_stats(
        "heuristic",
        plan,
        t0,
        # the planner's own oracle and the replay of committed sets, counted together
        {k: v + replayed[k] for k, v in ctx.mech.stats().items()},
        ctx.counters,
        resolutions={
            "single_step": memory.single_steps if plan else 0,
            "reposition": memory.repositions if plan else 0,
        },
        seed=ctx.config.seed,
    )
    if plan is not None:
        plan = Plan(plan.problem, plan.action_sets, stats)
    return PlanResult(plan, status, reason, stats, tuple(ctx.trace))

"""Algorithm 1 of the paper, ``AlignReferencePointList``, with its fail list and backtracking.

Reference points are aligned in queue order. An alignment that makes interlinks taut is
handed to ``ResolveInterlinkConflict`` (Algorithm 2); if that fails, the state is backtracked
and the point goes to the end of the queue. Meeting a point that already failed with no
success in between ends the run with a failure.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable

from domain.checks import describe
from tamp.heuristic.align import align_reference_point
from tamp.heuristic.memory import Attempt, Context, Memory, Replay, simulate
from tamp.heuristic.resolve import resolve_interlink_conflict


def align_reference_point_list(
    ctx: Context,
    memory: Memory,
    free: Iterable[str],
    occupied: Iterable[str],
    refs: Iterable[tuple[str, str]],
    replay: Replay | None = None,
) -> Attempt:
    """Paper Algorithm 1: align every (cable, reference) of ``refs`` from ``memory``.

    ``free``: the manipulators this call may use (they must be free in ``memory``);
    ``occupied``: manipulators holding cables, which stay holding (they may be used to
    reposition their cable). Returns an :class:`Attempt` with the final memory, or with
    None and the reasons every remaining point failed (memory of the caller unchanged).
    With ``replay`` (the outermost call), every accepted alignment is also replayed as the
    validator will replay it, and rejected if that replay breaks a rule.
    """
    free = tuple(free)
    occupied = tuple(occupied)
    remaining = deque(refs)
    fail_list: dict[str, str] = {}
    while remaining:
        if ctx.out_of_time():
            return Attempt(None, ctx.time_reason())
        cable_id, ref_id = remaining.popleft()
        if ref_id in memory.state.clamped:
            continue
        if ref_id in fail_list:
            reasons = "; ".join(f"{why}" for why in fail_list.values())
            ctx.note(f"{ref_id} failed again with no success in between: give up this list")
            return Attempt(None, reasons)
        available = [m for m in free if m in memory.free()]
        alignment = align_reference_point(ctx, memory, available, cable_id, ref_id)
        if alignment.step is None:
            fail_list[ref_id] = f"cannot align {ref_id}: {alignment.reason}"
            ctx.note(fail_list[ref_id])
            remaining.append((cable_id, ref_id))
            continue
        ctx.counters.alignments_tried += 1
        trial = simulate(ctx, memory, alignment.step.sets())
        taut = trial.taut_links()
        if trial.ok and trial.memory is not None:
            accepted, why = _commit(replay, memory, trial.memory)
            if accepted is not None:
                ctx.note(f"align {ref_id} with {alignment.manipulator} (grip {alignment.grip}): ok")
                memory = accepted
                fail_list.clear()
                continue
            fail_list[ref_id] = f"aligning {ref_id} fails on replay: {why}"
            ctx.note(fail_list[ref_id])
            remaining.append((cable_id, ref_id))
            continue
        if trial.memory is None or trial.other_faults() or not taut:
            why = describe(trial.other_faults() or trial.violations)
            fail_list[ref_id] = f"aligning {ref_id} fails: {why}"
            ctx.note(fail_list[ref_id])
            remaining.append((cable_id, ref_id))
            continue
        ctx.note(f"align {ref_id} with {alignment.manipulator}: makes {', '.join(taut)} taut")
        ctx.depth += 1
        try:
            resolved = resolve_interlink_conflict(
                ctx,
                memory,
                alignment.step,
                trial,
                tuple(m for m in available if m != alignment.manipulator),
                occupied,
                (cable_id, alignment.manipulator),
            )
        finally:
            ctx.depth -= 1
        reason = resolved.reason
        if resolved.memory is not None:
            accepted, why = _commit(replay, memory, resolved.memory)
            if accepted is not None:
                memory = accepted
                fail_list.clear()
                continue
            reason = f"the resolution fails on replay: {why}"
            ctx.note(reason)
        fail_list[ref_id] = f"aligning {ref_id} makes {', '.join(taut)} taut; {reason}"
        ctx.counters.backtracks += 1
        ctx.note(f"backtrack before {ref_id}; retry it at the end of the list")
        remaining.append((cable_id, ref_id))
    return Attempt(memory)


def _commit(replay: Replay | None, before: Memory, after: Memory) -> tuple[Memory | None, str]:
    if replay is None:
        return after, ""
    return replay.commit(before, after)

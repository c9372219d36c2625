"""Algorithm 4 of the paper, ``DetermineRefPointsToAlign``, with the priority of eq. (14).

In planner memory only (nothing is emitted), the reference points of each corresponding
cable are clamped in ascending priority until the cable's taut interlinks are slack. They
are the points that must be aligned before the repositioning manipulators may let go. If
such an alignment makes other interlinks taut, the cables at their far ends are treated
the same way, recursively.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from domain.state import interlink_status
from tamp.heuristic.align import align_reference_point
from tamp.heuristic.corresponding import CorrespondingCable, corresponding_cables, priority
from tamp.heuristic.memory import Context, Memory, simulate


@dataclass(frozen=True, slots=True)
class RefList:
    """The reference points to align, in order, with the memory state after clamping them
    all; ``refs`` None with a ``reason`` when no list resolves the interlinks."""

    refs: tuple[tuple[str, str], ...] | None
    memory: Memory | None = None
    reason: str = ""


def determine_ref_points_to_align(
    ctx: Context,
    memory: Memory,
    corresponding: Iterable[CorrespondingCable],
    initial: Iterable[tuple[str, str]],
    visited: frozenset[str] = frozenset(),
) -> RefList:
    """Paper Algorithm 4: the list ``initial`` extended by (cable, reference) pairs whose
    alignment, simulated from ``memory``, makes every taut interlink of ``corresponding``
    slack without any manipulator holding those cables.

    ``visited`` holds the cables already handled up the recursion (each cable is handled
    once, which bounds the depth by the number of cables). Returns a :class:`RefList`;
    refs None when a cable runs out of reference points with its interlinks still taut.
    """
    problem = ctx.problem
    goal = [g.reference for g in problem.goal]
    final = list(initial)
    current = memory
    corresponding = tuple(corresponding)
    visited = visited | {cc.cable for cc in corresponding}
    for cc in corresponding:
        links = set(cc.links)
        taut = set(_taut(ctx, current))
        if not links & taut:
            continue
        cable = problem.cable(cc.cable)
        listed = {r for _, r in final}
        candidates = sorted(
            (
                r
                for r in cable.reference_points
                if r.id in goal and r.id not in current.state.clamped and r.id not in listed
            ),
            key=lambda r: (priority(problem, cc.cable, cc.links, r.s), r.s),
        )
        for ref in candidates:
            if ctx.out_of_time():
                return RefList(None, reason=ctx.time_reason())
            al = align_reference_point(ctx, current, current.free(), cc.cable, ref.id)
            if al.step is None:
                continue
            trial = simulate(ctx, current, al.step.sets())
            if trial.memory is None:
                continue
            ctx.counters.memory_alignments += 1
            current = trial.memory
            final.append((cc.cable, ref.id))
            now = set(trial.taut_links())
            new = {
                link.id
                for link in problem.interlinks_of(cc.cable)
                if link.id in now and link.id not in links and link.id not in taut
            }
            f_r = priority(problem, cc.cable, cc.links, ref.s)
            ctx.note(
                f"in memory: clamp {ref.id} (eq. 14 priority {f_r:.2f} m): "
                f"{', '.join(sorted(links & now)) or 'no'} original link taut"
                + (f", new taut {', '.join(sorted(new))}" if new else "")
            )
            if new:
                others = tuple(
                    c
                    for c in corresponding_cables(problem, current.state, new, cc.cable)
                    if c.cable not in visited
                )
                if not others:
                    return RefList(
                        None, reason=f"clamping {ref.id} makes {', '.join(sorted(new))} taut"
                    )
                ctx.depth += 1
                try:
                    sub = determine_ref_points_to_align(ctx, current, others, final, visited)
                finally:
                    ctx.depth -= 1
                if sub.refs is None or sub.memory is None:
                    return sub
                final, current = list(sub.refs), sub.memory
            if not links & set(_taut(ctx, current)):
                break
        else:
            still = ", ".join(sorted(links & set(_taut(ctx, current))))
            return RefList(
                None,
                reason=f"clamping every reference point of {cc.cable} leaves {still} taut",
            )
    return RefList(tuple(final), current)


def _taut(ctx: Context, memory: Memory) -> list[str]:
    return [st.id for st in interlink_status(ctx.problem, memory.state.shapes) if not st.slack]

"""Algorithm 2 of the paper, ``ResolveInterlinkConflict``.

An alignment made interlinks taut. The cables at their other ends (the corresponding cables,
Fig. 3) get a manipulator each; if there are not enough free manipulators the conflict
cannot be resolved. Each corresponding cable with a newly assigned manipulator first tries a
single-step resolution — clamping one of its reference points {r} in the same action sets as
the alignment — independently of the others; the cables left over are repositioned
(Algorithm 3).
"""

from __future__ import annotations

from collections.abc import Iterable

from domain.checks import ViolationKind, describe
from domain.model import Problem
from domain.state import State
from tamp.heuristic.align import Alignment, align_reference_point
from tamp.heuristic.corresponding import CorrespondingCable, corresponding_cables
from tamp.heuristic.memory import Attempt, Context, Memory, Step, Trial, simulate
from tamp.heuristic.reposition import attempt_reposition_resolution


def resolve_interlink_conflict(
    ctx: Context,
    memory: Memory,
    step: Step,
    trial: Trial,
    free: Iterable[str],
    occupied: Iterable[str],
    clamped: tuple[str, str],
) -> Attempt:
    """Paper Algorithm 2: resolve the interlinks that ``step`` (an alignment from ``memory``,
    simulated in ``trial``) makes taut.

    ``free``: manipulators that may be assigned (the clamping one excluded); ``occupied``:
    manipulators holding cables, which may reposition them; ``clamped``: (cable, manipulator)
    of the alignment. Returns an :class:`Attempt` whose memory ends with the alignment and
    its resolution, or None with the reason (Alg. 2 lines 4–5, 25–27).
    """
    assert trial.memory is not None
    problem = ctx.problem
    free = list(free)
    taut = trial.taut_links()
    ccs = corresponding_cables(problem, trial.memory.state, taut, clamped[0])
    if not ccs:
        return Attempt(None, f"{', '.join(taut)} have no corresponding cable")
    holder_of = {hold[0]: m for m, hold in memory.holders().items() if m in occupied}
    needing = [cc.cable for cc in ccs if cc.cable not in holder_of]
    if len(needing) > len(free):
        ctx.counters.manipulator_shortage += 1
        reason = (
            f"resolving needs {len(needing)} more manipulator(s) for {', '.join(needing)}, "
            f"{len(free)} free"
        )
        ctx.note(f"corresponding cables {', '.join(cc.cable for cc in ccs)}: {reason}")
        return Attempt(None, reason)
    assigned = []
    for cc in ccs:
        if cc.cable in holder_of:
            assigned.append(cc.assigned(holder_of[cc.cable], True))
        else:
            pick = _reaching(problem, trial.memory.state, cc, free)
            assigned.append(cc.assigned(free.pop(pick), False))
    for cc in assigned:
        ctx.note(
            f"corresponding cable {cc.cable} ({', '.join(cc.links)} taut) -> {cc.manipulator}"
            f"{' (holding it)' if cc.occupied else ''}; refs {{{', '.join(cc.refs)}}}, "
            f"grips {{{', '.join(cc.grips)}}}"
        )
    singles: list[tuple[CorrespondingCable, Alignment]] = []
    reposition = [cc for cc in assigned if cc.occupied]
    why: list[str] = []
    for cc in assigned:
        if cc.occupied:
            continue
        found, reason = single_step(ctx, memory, step, cc)
        if found is None:
            why.append(reason)
            reposition.append(cc)
        else:
            singles.append((cc, found))
    combined = step
    for _, al in singles:
        assert al.step is not None
        combined = combined.plus(al.step.grasps, al.step.moves)
    if singles and not reposition:
        done = simulate(ctx, memory, combined.sets())
        if done.ok and done.memory is not None:
            names = ", ".join(al.ref for _, al in singles)
            ctx.note(f"single-step resolution: align {names} in the same action sets: ok")
            return Attempt(done.memory.counted(single_steps=1))
        still = set(done.taut_links())
        ctx.note(f"single-step alignments together leave {describe(done.last)}")
        for cc, al in list(singles):
            if still & set(cc.links) or any(v.ids and v.ids[0] == cc.cable for v in done.last):
                singles.remove((cc, al))
                reposition.append(cc)
                why.append(f"single-step {al.ref} conflicts with the other single-step moves")
        combined = step
        for _, al in singles:
            assert al.step is not None
            combined = combined.plus(al.step.grasps, al.step.moves)
        if not reposition:
            return Attempt(None, f"single-step resolution leaves {describe(done.last)}")
    names = ", ".join(cc.cable for cc in reposition)
    ctx.note(f"reposition {names}")
    ctx.depth += 1
    try:
        result = attempt_reposition_resolution(
            ctx, memory, combined, tuple(assigned), tuple(cc.cable for cc in reposition)
        )
    finally:
        ctx.depth -= 1
    prefix = "; ".join(why)
    if result.memory is None:
        return Attempt(None, f"{prefix}; {result.reason}" if prefix else result.reason)
    return Attempt(result.memory.counted(single_steps=1 if singles else 0))


def _reaching(problem: Problem, state: State, cc: CorrespondingCable, free: list[str]) -> int:
    """The index in ``free`` of the first manipulator that reaches a grip of ``cc`` where
    the cable is in ``state`` (the paper assigns any free one; one out of reach could do
    nothing); 0 when none does."""
    cable = problem.cable(cc.cable)
    points = [state.shapes[cc.cable].point(cable.grip(g).s) for g in cc.grips]
    for i, m_id in enumerate(free):
        man = problem.manipulator(m_id)
        if man.reach is None or any(man.can_reach(p) for p in points):
            return i
    return 0


def single_step(
    ctx: Context, memory: Memory, step: Step, cc: CorrespondingCable
) -> tuple[Alignment | None, str]:
    """Find a reference point of ``cc`` that, clamped by its manipulator in the same sets as
    ``step``, leaves every interlink on the cable slack and the cable not taut (Alg. 2 line 14).

    Returns the alignment, or None with the reason no reference point of {r} works.
    """
    if not cc.refs:
        return None, f"{cc.cable} has no unclamped reference point near {', '.join(cc.links)}"
    links_here = {link.id for link in ctx.problem.interlinks_of(cc.cable)}
    tried = []
    for ref in cc.refs:
        if ctx.out_of_time():
            return None, ctx.time_reason()
        al = align_reference_point(ctx, memory, [cc.manipulator], cc.cable, ref)
        if al.step is None:
            tried.append(f"{ref} is not clampable with {cc.manipulator} ({al.reason})")
            continue
        ctx.counters.single_step_tried += 1
        trial = simulate(ctx, memory, step.plus(al.step.grasps, al.step.moves).sets())
        if trial.memory is None:
            tried.append(f"{ref}: {describe(trial.violations)}")
            continue
        bad = [
            v
            for v in trial.last
            if (v.kind is ViolationKind.INTERLINK and v.ids[0] in links_here)
            or (v.kind is not ViolationKind.INTERLINK and cc.cable in v.ids)
        ]
        if not bad:
            ctx.note(f"single-step on {cc.cable}: {ref} resolves {', '.join(cc.links)}")
            return al, ""
        tried.append(f"{ref} leaves {describe(bad, 2)}")
        ctx.note(f"single-step on {cc.cable}: {tried[-1]}")
    return None, f"single-step on {cc.cable} fails: {'; '.join(tried)}"

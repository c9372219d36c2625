"""Algorithm 3 of the paper, ``AttemptRepositionResolution``.

The cables that single-step resolution could not serve are grasped by their free
manipulators at sampled grip points and moved by the control law of Algorithm 5 until their
interlinks are slack. The reference points found by Algorithm 4 are then aligned (Algorithm
1, with the repositioning manipulators occupied) and the repositioning manipulators
released. A failure at any stage retries with the next grip points.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from domain.checks import describe
from domain.plan import GraspCable, ReleaseManipulator
from tamp.heuristic.corresponding import CorrespondingCable, attachment
from tamp.heuristic.geometric import compute_geometric_resolution
from tamp.heuristic.memory import Attempt, Context, Memory, Step, simulate
from tamp.heuristic.ref_points import determine_ref_points_to_align


def attempt_reposition_resolution(
    ctx: Context,
    memory: Memory,
    step: Step,
    ccm: Iterable[CorrespondingCable],
    reposition: Iterable[str],
) -> Attempt:
    """Paper Algorithm 3: resolve by repositioning the cables ``reposition``.

    ``step`` is the alignment (with any single-step alignments) from ``memory``; ``ccm`` the
    corresponding cables with their manipulators. Manipulators that already held their cable
    (``occupied``) only reposition it, once; newly assigned ones try grip after grip.
    Returns the memory after alignment, repositioning, the extra alignments and the
    releases, or None with the reason the last attempt failed.
    """
    reposition = set(reposition)
    movers = [cc for cc in ccm if cc.cable in reposition]
    new = [cc for cc in movers if not cc.occupied]
    ref_list: tuple[tuple[str, str], ...] = ()
    if new:
        after = simulate(ctx, memory, step.sets())
        if after.memory is None:
            return Attempt(None, describe(after.violations))
        found = determine_ref_points_to_align(ctx, after.memory, new, ())
        if found.refs is None:
            return Attempt(None, found.reason)
        ref_list = found.refs
        holders = ", ".join(cc.manipulator for cc in new)
        ctx.note(
            f"before releasing {holders}, align {{{', '.join(r for _, r in ref_list)}}} "
            "(Algorithm 4)"
        )
    pools = {cc.cable: sample_grips(ctx, cc, ref_list) for cc in new}
    for cc in new:
        if not pools[cc.cable]:
            return Attempt(None, f"{cc.cable} has no free grip point between the slack interlinks")
    chosen: dict[str, str] = {}
    reasons: list[str] = []
    while True:
        if ctx.out_of_time():
            return Attempt(None, ctx.time_reason())
        fresh = False
        for cc in new:
            if pools[cc.cable]:
                chosen[cc.cable] = pools[cc.cable].pop(0)
                fresh = True
        if not fresh and (new or reasons):
            return Attempt(None, "; ".join(dict.fromkeys(reasons)))
        grasps = [GraspCable(cc.manipulator, cc.cable, chosen[cc.cable]) for cc in new]
        if grasps:
            ctx.note(
                "grasp " + ", ".join(f"{g.cable} at {g.grip} with {g.manipulator}" for g in grasps)
            )
        ctx.counters.reposition_tried += 1
        geo = compute_geometric_resolution(ctx, memory, step.plus(grasps=grasps), movers)
        if geo.memory is None:
            reasons.append(geo.reason)
            ctx.note(geo.reason)
            continue
        result = geo.memory
        if ref_list:
            occupied = tuple(result.holders())
            ctx.depth += 1
            try:
                sub = align_list(ctx, result, result.free(), occupied, ref_list)
            finally:
                ctx.depth -= 1
            if sub.memory is None:
                reasons.append(f"aligning the extra list fails: {sub.reason}")
                ctx.note(reasons[-1])
                continue
            result = sub.memory
        for cc in new:
            if result.state.manipulators[cc.manipulator].holding is None:
                ctx.note(f"{cc.manipulator} let go of {cc.cable} by clamping a listed point itself")
        release = tuple(
            ReleaseManipulator(cc.manipulator)
            for cc in new
            if result.state.manipulators[cc.manipulator].holding is not None
        )
        if release:
            done = simulate(ctx, result, [release])
            if not done.ok or done.memory is None:
                names = ", ".join(a.manipulator for a in release)
                reasons.append(f"releasing {names} leaves {describe(done.violations)}")
                ctx.note(reasons[-1])
                continue
            ctx.note(f"release {', '.join(a.manipulator for a in release)}: ok")
            result = done.memory
        return Attempt(result.counted(repositions=1))


def align_list(
    ctx: Context,
    memory: Memory,
    free: tuple[str, ...],
    occupied: tuple[str, ...],
    refs: tuple[tuple[str, str], ...],
) -> Attempt:
    """Algorithm 1 on the extra list (imported here: Algorithms 1–3 are mutually recursive)."""
    from tamp.heuristic.align_list import align_reference_point_list

    return align_reference_point_list(ctx, memory, free, occupied, refs)


def sample_grips(
    ctx: Context, cc: CorrespondingCable, ref_list: Iterable[tuple[str, str]] = ()
) -> list[str]:
    """The grip points {g} of ``cc`` in sampling order (Alg. 3 line 11).

    Sampling is without replacement, with probability proportional to the rigidity factor
    w = exp(−k·d) of eq. (18), d the distance to the nearest taut attachment: grips that
    move the attachments most are tried first. Grips serving a reference point of
    ``ref_list`` (Algorithm 4's list) come before the others: holding one, the repositioning
    manipulator clamps that point itself instead of another manipulator grasping the lifted
    cable next to it. Seeded by ``PlannerConfig.seed``.
    """
    problem = ctx.problem
    cable = problem.cable(cc.cable)
    tol = problem.tolerances.grip_to_reference
    listed = [cable.reference(r).s for c, r in ref_list if c == cc.cable]
    s_links = [attachment(problem, link, cc.cable) for link in cc.links]
    keyed = []
    for g_id in cc.grips:
        s_g = cable.grip(g_id).s
        serves = any(abs(s_g - s_r) <= tol + 1e-12 for s_r in listed)
        w = math.exp(-ctx.config.rigidity * min(abs(s_g - s) for s in s_links))
        keyed.append((serves, ctx.rng.random() ** (1.0 / max(w, 1e-12)), g_id))
    return [g for *_, g in sorted(keyed, reverse=True)]

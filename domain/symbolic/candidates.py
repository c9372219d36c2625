"""The candidate certificates of a problem: every fact the symbolic model of it may use.

Pure functions of the problem data; which of them hold is the oracle's to say
(:mod:`tamp.symbolic.oracle`), as are the reference-chain facts ``safe_next`` /
``safe_done``, which only the oracle can order (:func:`tamp.symbolic.certify.all_candidates`).
"""

from __future__ import annotations

from collections.abc import Callable

from domain.model import Problem
from domain.symbolic.streams import Certificate
from domain.symbolic.topology import flank_refs, graspable_grips, neighbours


def candidate_certificates(
    problem: Problem, stop: Callable[[], bool] | None = None
) -> tuple[Certificate, ...]:
    """Every certificate the domain may use for ``problem`` but the reference chains, sorted.
    Once ``stop()`` is true (checked per reference) generation ends early, with the
    certificates found so far, unsorted: the caller whose deadline it is must check it.

    Pairs, ``safe_after``, ``safe_beside`` and ``safe_lifting`` are generated only between a
    cable and its interlinked neighbours (``safe_after`` also within one cable): those are the
    cables whose interlinks an alignment can make taut. The premise of ``safe_pair_after`` is a
    reference of the pair's cables or of their neighbours.
    """
    out: set[Certificate] = set()
    grips = {c.id: graspable_grips(c) for c in problem.cables}
    for m in problem.manipulators:
        for c in problem.cables:
            for g in grips[c.id]:
                out.add(Certificate("reach_grip", (m.id, g)))
                out.add(Certificate("reach_lift", (m.id, g)))
        for k in problem.clamps:
            out.add(Certificate("reach_clamp", (m.id, k.id)))
    for c in problem.cables:
        around = neighbours(problem, c.id)
        for g in grips[c.id]:
            out.add(Certificate("safe_lift", (g,)))
        for r in c.reference_points:
            if stop is not None and stop():
                return tuple(out)
            out.add(Certificate("safe", (r.id,)))
            for other in c.reference_points:
                if other.id != r.id:
                    out.add(Certificate("safe_after", (r.id, other.id)))
            for d_id in around:
                d = problem.cable(d_id)
                premises = sorted(
                    q.id
                    for e_id in {c.id, d_id, *around, *neighbours(problem, d_id)}
                    for q in problem.cable(e_id).reference_points
                )
                for r2 in d.reference_points:
                    pair = Certificate.of("safe_pair", (r.id, r2.id))
                    out.add(pair)
                    out.add(Certificate("safe_after", (r.id, r2.id)))
                    for r0 in premises:
                        if r0 not in pair.args:
                            out.add(Certificate("safe_pair_after", (*pair.args, r0)))
                for g2 in grips[d_id]:
                    out.add(Certificate("safe_beside", (r.id, g2)))
                    out.add(Certificate("safe_lifting", (r.id, g2)))
                    out.update(_held_certificates(problem, r.id, d_id, g2))
    return tuple(sorted(out))


def _held_certificates(problem: Problem, r0: str, cable_id: str, grip: str) -> set[Certificate]:
    """The certificates of the episode in which ``grip`` of ``cable_id`` is held at its
    target beside ``r0``: aligning a reference of the cable or of a neighbour meanwhile, and
    releasing the grip (when references flank it)."""
    out = set()
    for e_id in (cable_id, *neighbours(problem, cable_id)):
        for r in problem.cable(e_id).reference_points:
            if r.id != r0:
                out.add(Certificate("safe_held", (r.id, grip, r0)))
    if flank_refs(problem, problem.cable(cable_id), grip) is not None:
        out.add(Certificate("safe_release", (grip, r0)))
    return out

"""Repair candidates: a rejected set retried with its held cables moved by a sampler.

When the oracle rejects a set because interlinks went taut, every manipulator that holds a
cable with an end of such an interlink in its grip's free span (and only stays or moves in
that set) may move that cable instead: the ``partner`` sampler (each mover's grip shifted
so its interlink ends come within reach of their partners) and the ``control-law`` sampler
(paper Algorithm 5, deferred until the search pops it: it is the expensive one).
"""

from __future__ import annotations

from dataclasses import replace

from domain.checks import ViolationKind
from domain.plan import ActionSet, ClampCable, ReleaseManipulator, RepositionManipulator
from domain.shapes import Mechanics
from tamp.planning import Deadline, PlannerConfig
from tamp.search.options import SearchOptions
from tamp.search.oracle import Judgement
from tamp.search.samplers import control_law_set, influenced_links, partner_pose
from tamp.search.successors import Candidate, child_of

MAX_REPAIR_DEPTH = 2
"""A repair of a repair of a repair is not tried: the control law iterates properly."""


def repair_candidates(
    cand: Candidate,
    verdict: Judgement,
    options: SearchOptions,
    config: PlannerConfig,
    mech: Mechanics,
    deadline: Deadline,
    depth: int,
) -> list[tuple[Candidate, int]]:
    """The repairs of rejected ``cand`` (with their repair depth), partner ones first; empty
    when no interlink went taut, nothing held can move it, or ``depth`` is the limit."""
    reached = verdict.reached
    if reached is None or cand.actions is None or depth >= MAX_REPAIR_DEPTH:
        return []
    problem = mech.problem
    taut = [v.ids[0] for v in verdict.violations if v.kind is ViolationKind.INTERLINK]
    if not taut:
        return []
    node = cand.parent
    acting = {a.manipulator: a for a in cand.actions}
    movers: dict[str, tuple[str, ...]] = {}
    for ms in node.state.manipulators.values():
        a = acting.get(ms.id)
        if ms.holding is None or isinstance(a, ClampCable | ReleaseManipulator):
            continue
        if node.repositions(ms.id) >= options.max_repositions:
            continue
        s = problem.cable(ms.holding[0]).grip(ms.holding[1]).s
        mine = set(influenced_links(problem, reached, ms.holding[0], s)) & set(taut)
        if mine:
            movers[ms.id] = tuple(sorted(mine))
    if not movers:
        return []
    others: ActionSet = tuple(a for a in cand.actions if a.manipulator not in movers)
    labels = {a.manipulator: lab for a, lab in zip(cand.actions, cand.labels, strict=True)}
    out: list[tuple[Candidate, int]] = []
    moves = []
    for m_id, links in movers.items():
        pose = partner_pose(problem, reached, m_id, links)
        if pose is not None and problem.manipulator(m_id).can_reach(pose.position):
            moves.append(RepositionManipulator(m_id, pose))
    if moves:
        actions = others + tuple(moves)
        h, relaxed, key, reps = child_of(problem, node, actions, options.pose_resolution)
        new_labels = tuple(labels[a.manipulator] for a in others) + ("partner",) * len(moves)
        fix = replace(
            cand, actions=actions, labels=new_labels, h=h, relaxed=relaxed, key=key, reps=reps
        )
        out.append((fix, depth + 1))
    if depth == 0:
        state = node.state

        def sample() -> tuple[ActionSet | None, str]:
            return control_law_set(problem, config, mech, deadline, state, others, movers)

        law_labels = tuple(labels[a.manipulator] for a in others) + ("control-law",) * len(movers)
        out.append(
            (
                replace(cand, actions=None, labels=law_labels, key=None, sampler=sample),
                MAX_REPAIR_DEPTH,
            )
        )
    return out

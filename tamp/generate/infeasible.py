"""The ``infeasible`` family: scenarios with no valid plan, by construction, each with its
reason recorded in ``metadata.reason``. Kinds:

- ``ring``: a ring of 3 or 4 cables (every pair interlinked at the midpoints, as in
  ``needs-two``) with fewer manipulators than cables. Each clamped midpoint is farther than
  its interlink from every other midpoint at rest, so the set of the first clamp must hold
  every cable of the ring: one manipulator per cable.
- ``torn-goal``: two cables whose interlinked reference points have clamps farther apart
  than the interlink: the goal state itself tears it.
- ``out-of-reach``: every manipulator has a reach ball and one clamp lies outside all of
  them; a clamp action leaves its manipulator at the clamp, out of reach.
"""

from __future__ import annotations

import random
from typing import Any

import numpy as np

from domain.checks import ViolationKind
from domain.model import Problem
from domain.state import State
from tamp.generate import Draft, Options
from tamp.generate.builder import (
    SUPPORT_Z,
    GenerationError,
    ProblemData,
    Reject,
    goal_violations,
    load,
    r,
    uniform,
)
from tamp.generate.needs_two import ring, ring_params

KINDS = ("ring", "torn-goal", "out-of-reach")


def infeasible(rng: random.Random, name: str, options: Options, seed: int) -> Draft:
    """An infeasible scenario of a drawn kind (:data:`KINDS`), expected ``infeasible`` with
    the reason. Raises Reject for a draw whose initial state breaks a rule or whose reason
    does not hold; GenerationError for ``options.cables``."""
    if options.cables is not None:
        raise GenerationError("infeasible has a fixed number of cables; drop --cables")
    kind = rng.choice(KINDS)
    data = ProblemData(name)
    if kind == "ring":
        n = rng.choice((3, 4))
        params = {"kind": kind, **ring_params(rng, n), "manipulators": rng.randint(1, n - 1)}
        ring(data, params, params["manipulators"])
        problem, initial = load(data)
        reason = ring_reason(problem, initial)
    elif kind == "torn-goal":
        params = _two_cables(rng, data, kind)
        reason = _torn_goal(rng, data, params)
        problem, initial = load(data)
    else:
        params = _two_cables(rng, data, kind)
        reason = _out_of_reach(rng, data, params)
        problem, initial = load(data)
    if reason is None:
        raise Reject(f"the {kind} construction does not hold for this draw")
    return Draft(data, params, "infeasible", reason)


def ring_reason(problem: Problem, initial: State) -> str | None:
    """Why a ring with fewer manipulators than cables is infeasible, or None when it is not
    one: fewer manipulators than cables, every pair of cables interlinked at their only
    references, and every clamp farther from each other cable's link point at rest than the
    link is long."""
    n = len(problem.cables)
    if len(problem.manipulators) >= n or len(problem.interlinks) != n * (n - 1) // 2:
        return None
    for link in problem.interlinks:
        for end, other in (link.ends, link.ends[::-1]):
            refs = problem.cable(end.cable).reference_points
            if len(refs) != 1 or abs(refs[0].s - end.s) > 1e-9:
                return None
            clamp = problem.clamp(refs[0].clamp).pose.position
            rest = initial.shapes[other.cable].point(other.s)
            if np.linalg.norm(clamp - rest) < link.length - problem.tolerances.interlink_margin:
                return None
    return (
        f"a ring of {n} cables, every pair interlinked, with {len(problem.manipulators)} "
        f"manipulator(s): each clamped midpoint tears its link to any cable at rest, so the "
        f"first clamp needs all {n} cables held in one set"
    )


def _two_cables(rng: random.Random, data: ProblemData, kind: str) -> dict[str, Any]:
    """Two parallel cables in one bay each with their midpoint as reference and a grip on
    it, clamped 0.1–0.3 m above the sag; returns the drawn parameters."""
    params: dict[str, Any] = {
        "kind": kind,
        "length": uniform(rng, "length"),
        "bending_stiffness": uniform(rng, "bending_stiffness"),
        "weight": uniform(rng, "weight"),
        "spacing": uniform(rng, (0.15, 0.3)),
        "lift": uniform(rng, (0.1, 0.3)),
        "manipulators": rng.randint(1, 4),
    }
    length = params["length"]
    span = r(0.8 * length)
    for i in range(2):
        y = r(i * params["spacing"])
        ends = [(0.0, (0.0, y, SUPPORT_Z), (1, 0, 0)), (length, (span, y, SUPPORT_Z), (1, 0, 0))]
        data.cable(length, params["bending_stiffness"], params["weight"], ends)
    return params


def _torn_goal(rng: random.Random, data: ProblemData, params: dict[str, Any]) -> str | None:
    """Clamps of the two midpoints pushed apart sideways beyond the interlink between them;
    the reason, or None when the goal state has a fault other than that interlink."""
    _, initial = load(data)
    mid, sp = r(params["length"] / 2), params["spacing"]
    rest = initial.shapes["c1"].point(mid)
    link = r(sp + rng.uniform(0.05, 0.15))
    apart = link + rng.uniform(0.05, 0.2)
    z = float(rest[2]) + params["lift"]
    positions = [(rest[0], (sp - apart) / 2, z), (rest[0], (sp + apart) / 2, z)]
    for cid, position in zip(("c1", "c2"), positions, strict=True):
        data.reference(cid, mid, position, (1, 0, 0))
    lid = data.interlink("c1", mid, "c2", mid, link)
    for i in range(params["manipulators"]):
        data.manipulator((rest[0], -0.6 if i % 2 == 0 else sp + 0.6, SUPPORT_Z + 0.5))
    problem, _ = load(data)
    found = goal_violations(problem)
    if [v.kind for v in found] != [ViolationKind.INTERLINK]:
        return None
    gap = float(np.linalg.norm(np.subtract(positions[0], positions[1])))
    return (
        f"interlink {lid} ties c1r1 to c2r1, whose clamps are {gap:.3f} m apart, more than "
        f"its length {link} m: the goal state itself tears it"
    )


def _out_of_reach(rng: random.Random, data: ProblemData, params: dict[str, Any]) -> str | None:
    """Both midpoints clamped above the sag; every manipulator's reach ball holds c1's
    midpoint, its clamp and its own pose, and stops short of c2's clamp. The reason, or
    None when a ball would hold that clamp."""
    _, initial = load(data)
    mid, sp = r(params["length"] / 2), params["spacing"]
    for cid, y in (("c1", 0.0), ("c2", sp)):
        rest = initial.shapes[cid].point(mid)
        data.reference(cid, mid, (rest[0], y, rest[2] + params["lift"]), (1, 0, 0))
    far = np.array(data.clamps[1]["pose"]["position"])
    near = [np.array(data.clamps[0]["pose"]["position"]), initial.shapes["c1"].point(mid)]
    for i in range(params["manipulators"]):
        centre = near[0] + np.array([rng.uniform(-0.1, 0.1), -0.3 - 0.1 * i, 0.2])
        radius = max(float(np.linalg.norm(p - centre)) for p in near) + 0.05
        if np.linalg.norm(far - centre) <= radius + 0.05:
            return None
        data.manipulator(centre, (centre, radius))
    problem, _ = load(data)
    if goal_violations(problem):
        return None
    return (
        "clamp kc2r1 lies outside every manipulator's reach ball: a clamp action leaves its "
        "manipulator at the clamp, out of reach, so c2r1 can never be clamped"
    )

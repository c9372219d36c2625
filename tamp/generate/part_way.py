"""The ``hold-part-way`` kind of ``needs-two``: holding a cable part-way while another is
clamped, seeded perturbations of ``problems/hold_part_way.yaml``.

Three cables side by side in one bay (c1, c2, c3, ``spacing`` apart); the middle one, c2, is
tied to each neighbour at the midpoints; two manipulators. Every clamp lifts its midpoint
``lift`` above the sag, more than a link's vertical ``play`` with a neighbour at rest and
less than twice it: clamping c1 or c3 while c2 hangs tears a link, clamping c2 while c1 or
c3 hangs tears the other, and two arms cannot clamp all three in one set. c2 must be held
between rest and clamp (slack to a neighbour at rest and to one clamped) while c1 is
clamped, then c2 and c3 are clamped together.
"""

from __future__ import annotations

import itertools
import random
from typing import Any

from domain.checks import ViolationKind, state_violations
from domain.goal import goal_state
from tamp.generate import Draft
from tamp.generate.builder import (
    SUPPORT_Z,
    ProblemData,
    Reject,
    load,
    r,
    require_goal_state,
    uniform,
)
from tamp.generate.witness import planner_witness

SPAN_RATIO = 0.8
"""Span over cable length of every cable's bay (as in the template)."""


def part_way_params(rng: random.Random) -> dict[str, Any]:
    """The drawn parameters: cable ``length`` [m], EI [N·m²] and w [N/m] (all three cables),
    ``spacing`` [m], the links' vertical ``play`` [m] (a link is sqrt(spacing² + play²)
    long) and ``lift_ratio``, the clamps' lift above the sag over ``play``."""
    return {
        "kind": "hold-part-way",
        "length": uniform(rng, (1.9, 2.1)),
        "bending_stiffness": uniform(rng, (0.8, 1.25)),
        "weight": uniform(rng, (0.8, 1.25)),
        "spacing": uniform(rng, (0.27, 0.33)),
        "play": uniform(rng, (0.11, 0.13)),
        "lift_ratio": uniform(rng, (1.35, 1.65)),
        "manipulators": 2,
    }


def hold_part_way(rng: random.Random, name: str) -> Draft:
    """A hold-part-way scenario (module docstring), expected feasible with the TAMP search's
    plan as witness (its length is a search outcome, so it is not recorded). Raises Reject
    when the draw breaks a loader rule, the goal state has a fault, clamping one cable with
    the others at rest tears no link, the heuristic planner solves it or the witness fails
    (:func:`~tamp.generate.witness.planner_witness`)."""
    params = part_way_params(rng)
    data = ProblemData(name)
    build(data, params)
    problem, _ = load(data)
    require_goal_state(problem)
    for ref in (item.reference for item in problem.goal):
        state = goal_state(problem, references=[ref])
        if not any(
            v.kind is ViolationKind.INTERLINK for v in state_violations(problem, state, None)
        ):
            raise Reject(f"clamping only {ref} tears no interlink")
    planner_witness(problem)
    reason = (
        "clamping any one cable with the others at rest tears an interlink and two "
        "manipulators cannot clamp all three at once, so c2 must be held part-way up while "
        "c1 is clamped; the heuristic planner fails, the TAMP search's plan validates"
    )
    return Draft(data, params, "feasible", reason)


def build(data: ProblemData, params: dict[str, Any]) -> None:
    """Three cables ``spacing`` apart in one bay, the middle one tied to each neighbour at
    the midpoints, clamps ``lift_ratio · play`` above the sag, two manipulators on either
    side, into ``data``."""
    length, sp = params["length"], params["spacing"]
    span, mid, x = r(SPAN_RATIO * length), r(length / 2), (1, 0, 0)
    ids = []
    for i in range(3):
        ends = [(0.0, (0.0, i * sp, SUPPORT_Z), x), (length, (span, i * sp, SUPPORT_Z), x)]
        ids.append(data.cable(length, params["bending_stiffness"], params["weight"], ends))
    _, initial = load(data)
    rest_z = float(initial.shapes[ids[0]].point(mid)[2])
    z = rest_z + params["lift_ratio"] * params["play"]
    for i, cid in enumerate(ids):
        data.reference(cid, mid, (span / 2, i * sp, z), x)
    link = (sp**2 + params["play"] ** 2) ** 0.5
    for a, b in itertools.pairwise(ids):
        data.interlink(a, mid, b, mid, link)
    data.manipulator((span / 2, -0.5, SUPPORT_Z + 0.5))
    data.manipulator((span / 2, 2 * sp + 0.5, SUPPORT_Z + 0.5))

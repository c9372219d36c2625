"""The ``two-on-one`` kind of ``needs-two``: two manipulators on one cable (paper §VII's open
case), seeded perturbations of ``problems/two_on_one.yaml``.

c1 hangs in one long bay and its midpoint is clamped high; c2 hangs beside it in two bays
split by a support at its midpoint, and its quarter points are clamped lower. Interlinks tie
c1's quarter points to c2's. Only m1 reaches the clamps; m2 and m3 are short arms whose
reach balls hold c2 near its end supports only. Clamping c1 lifts both of its quarter points
and tears both links unless c2 is lifted in both bays at once, and the middle support means
no single grasp of c2 does that: two manipulators must hold c2 while c1 is clamped.
"""

from __future__ import annotations

import random
from typing import Any

import numpy as np

from tamp.generate import Draft
from tamp.generate.builder import ProblemData, load, r, require_goal_state, uniform
from tamp.generate.witness import planner_witness

TEMPLATE_LENGTH = 4.0
"""Length [m] of c2 in the template; the draw scales the template's x coordinates by
``length / TEMPLATE_LENGTH``."""

REACH_RADIUS = 0.3
"""Radius [m] of the reach balls of the short arms m2 and m3."""


def two_on_one_params(rng: random.Random) -> dict[str, Any]:
    """The drawn parameters: c2's ``length`` [m] (x scale), c1's length over c2's
    (``length_ratio``), the span over c2's length (``span_ratio``), EI [N·m²] and w [N/m] of
    both cables, ``spacing`` [m] between them, the clamp heights ``high_z`` (c1) and
    ``low_z`` (c2) [m] and the interlink length ``link`` [m]."""
    return {
        "kind": "two-on-one",
        "length": uniform(rng, (3.7, 4.3)),
        "length_ratio": uniform(rng, (0.96, 0.99)),
        "span_ratio": uniform(rng, (0.83, 0.87)),
        "bending_stiffness": uniform(rng, (0.8, 1.25)),
        "weight": uniform(rng, (0.8, 1.25)),
        "spacing": uniform(rng, (0.27, 0.33)),
        "high_z": uniform(rng, (1.35, 1.45)),
        "low_z": uniform(rng, (0.85, 0.95)),
        "link": uniform(rng, (0.37, 0.43)),
        "manipulators": 3,
    }


def two_on_one(rng: random.Random, name: str) -> Draft:
    """A two-on-one scenario (module docstring), expected feasible with the TAMP search's
    plan as witness (its length is a search outcome, so it is not recorded). Raises Reject
    when the draw breaks a loader rule, the goal state has a fault, the heuristic planner
    solves it or the witness fails (:func:`~tamp.generate.witness.planner_witness`)."""
    params = two_on_one_params(rng)
    data = ProblemData(name)
    build(data, params)
    problem, _ = load(data)
    require_goal_state(problem)
    planner_witness(problem)
    reason = (
        "clamping c1 lifts both of its interlinked points, so c2, split by a middle support, "
        "must be lifted in both bays at once: two manipulators on c2 while c1 is clamped; the "
        "heuristic planner (one manipulator per cable) fails, the TAMP search's plan validates"
    )
    return Draft(data, params, "feasible", reason)


def build(data: ProblemData, params: dict[str, Any]) -> None:
    """The template's cables, clamps, grips, interlinks and manipulators, scaled along x by
    ``params['length'] / TEMPLATE_LENGTH``, into ``data``."""
    l2 = params["length"]
    l1 = r(l2 * params["length_ratio"])
    span, sp = r(l2 * params["span_ratio"]), params["spacing"]
    ei, w, z = params["bending_stiffness"], params["weight"], 1.0
    x = (1, 0, 0)
    c1 = data.cable(l1, ei, w, [(0.0, (0.0, 0.0, z), x), (l1, (span, 0.0, z), x)])
    c2_supports = [(s * l2, (s * span, sp, z), x) for s in (0.0, 0.5, 1.0)]
    c2 = data.cable(l2, ei, w, c2_supports)
    data.reference(c1, l1 / 2, (span / 2, 0.0, params["high_z"]), x)
    for q in (0.25, 0.75):
        data.reference(c2, q * l2, (q * span, sp, params["low_z"]), x)
    for s in (0.15, 0.85):
        data.grip(c2, s * l2)
    for q in (0.25, 0.75):
        data.interlink(c1, q * l1, c2, q * l2, params["link"])
    _, initial = load(data)
    data.manipulator((span / 2, -0.6, 1.5))
    for s in (0.15 * l2, 0.85 * l2):
        rest = initial.shapes[c2].point(r(s))
        centre = np.asarray(rest) + np.array([0.0, 0.1, 0.05])
        data.manipulator(centre + np.array([0.0, 0.1, 0.05]), (centre, REACH_RADIUS))

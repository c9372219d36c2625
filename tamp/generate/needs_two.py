"""The ``needs-two`` family: scenarios the paper's strategies (one manipulator per cable, at
most one clamp per cable per set) cannot solve, with a witness that a richer strategy can.
The kind is chosen by the seed's block of :data:`KIND_BLOCK` seeds (:func:`kind_of`):

- ``ring`` (seeds 0–999, 3000–3999, …; negative seeds too): a ring of 3 or 4 cables, every
  pair interlinked at the midpoints, built so that clamping any proper subset of the
  references, the others' cables at rest, tears an interlink; the witness plan grasps every
  reference and clamps them all in one set, and it is validated before the problem is kept.
- ``two-on-one`` (1000–1999, …; :mod:`tamp.generate.two_on_one`): a taut interlink beyond a
  clamped point of a held cable needs a second manipulator on that cable (paper §VII).
- ``hold-part-way`` (2000–2999, …; :mod:`tamp.generate.part_way`): a cable tied to two
  others must be held half-way up while one of them is clamped.

The two planner-checked kinds are kept only when the heuristic planner does not solve them
and the TAMP search's plan validates with motion samples
(:func:`tamp.generate.witness.planner_witness`).
"""

from __future__ import annotations

import itertools
import random
from typing import Any

from domain.goal import goal_state
from domain.model import Problem
from domain.plan import ClampCable, GraspCable, Plan
from domain.state import interlink_status
from domain.validate import validate_plan
from tamp.generate import Draft, Options
from tamp.generate.builder import (
    SUPPORT_Z,
    GenerationError,
    ProblemData,
    Reject,
    load,
    r,
    uniform,
)

KINDS = ("ring", "two-on-one", "hold-part-way")
"""The needs-two kinds, in the order of their seed blocks."""

KIND_BLOCK = 1000
"""Seeds per block: block ``b`` (seed // KIND_BLOCK, negative seeds in block 0) makes kind
``KINDS[b % 3]``."""


def kind_of(seed: int) -> str:
    """The needs-two kind of ``seed`` (see :data:`KIND_BLOCK`)."""
    return KINDS[max(seed, 0) // KIND_BLOCK % len(KINDS)]


def needs_two(rng: random.Random, name: str, options: Options, seed: int) -> Draft:
    """A needs-two scenario of the kind of ``seed`` (:func:`kind_of`), expected feasible.
    Raises Reject when a draw misses the kind's property or its witness fails;
    GenerationError for ``options.cables``."""
    if options.cables is not None:
        raise GenerationError("needs-two has a fixed number of cables; drop --cables")
    kind = kind_of(seed)
    if kind == "two-on-one":
        from tamp.generate.two_on_one import two_on_one

        return two_on_one(rng, name)
    if kind == "hold-part-way":
        from tamp.generate.part_way import hold_part_way

        return hold_part_way(rng, name)
    return _ring_kind(rng, name)


RING_SIZES = (3, 4)
"""Cables of a ring (every pair interlinked)."""


def _ring_kind(rng: random.Random, name: str) -> Draft:
    """A ring of 3 or 4 cables of 2–3 m in one bay each, every pair tied at the midpoints,
    one manipulator per cable: every midpoint must be clamped in one set (three or four
    clamps in one set). Raises Reject when a draw misses the property or the witness fails.
    Its parameters carry no ``kind`` (``variant`` says ring3 / ring4), so the ring files
    made before the other kinds existed keep their bytes."""
    n = rng.choice(RING_SIZES)
    data = ProblemData(name)
    params = {"variant": f"ring{n}", **ring_params(rng, n)}
    ring(data, params, n)
    problem, _ = load(data)
    _require_every_subset_tears(problem)
    report = validate_plan(problem, witness(problem))
    if not report.valid:
        raise Reject(f"witness plan fails: {report.violations[0].message}")
    reason = (
        "clamping any proper subset of the references tears an interlink, so one set must "
        "clamp all of them; the witness (grasp every reference, then clamp all in one set) "
        "validates"
    )
    return Draft(data, params, "feasible", reason)


def witness(problem: Problem) -> Plan:
    """The plan that grasps every goal reference's grip (manipulators in order) in one set
    and clamps them all in the next. Raises Reject with fewer manipulators than references
    or a reference without a grip on it."""
    grasps, clamps = [], []
    refs = [problem.reference_owner(item.reference) for item in problem.goal]
    if len(refs) > len(problem.manipulators):
        raise Reject("fewer manipulators than references")
    for m, (cable, ref) in zip(problem.manipulators, refs, strict=False):
        grip = next((g for g in cable.grip_points if abs(g.s - ref.s) < 1e-9), None)
        if grip is None:
            raise Reject(f"no grip on reference {ref.id}")
        grasps.append(GraspCable(m.id, cable.id, grip.id))
        clamps.append(ClampCable(m.id, cable.id, ref.clamp))
    return Plan(problem.name, (tuple(grasps), tuple(clamps)))


def _require_every_subset_tears(problem: Problem) -> None:
    refs = [item.reference for item in problem.goal]
    for size in range(1, len(refs)):
        for subset in itertools.combinations(refs, size):
            state = goal_state(problem, references=subset)
            if all(st.slack for st in interlink_status(problem, state.shapes)):
                raise Reject(f"clamping only {', '.join(subset)} tears no interlink")


def _lift_to_tear(rest_z: float, horizontal: float, length: float, extra: float) -> float:
    """The height above ``rest_z`` [m] at which a point ``horizontal`` m beside a point at
    rest is more than ``length`` m from it, plus ``extra``."""
    return rest_z + max(length**2 - horizontal**2, 0.0) ** 0.5 + extra


def ring_params(rng: random.Random, n: int) -> dict[str, Any]:
    """The drawn parameters of a ring of ``n`` cables (3 or 4)."""
    return {
        "cables": n,
        "length": uniform(rng, (2.0, 3.0)),
        "bending_stiffness": uniform(rng, (0.5, 2.0)),
        "weight": uniform(rng, (0.5, 2.0)),
        "spacing": uniform(rng, (0.12, 0.16) if n == 4 else (0.15, 0.25)),
        "slack": uniform(rng, (0.05, 0.12)),
        "extra_lift": uniform(rng, (0.05, 0.2)),
    }


def ring(data: ProblemData, params: dict[str, Any], manipulators: int) -> None:
    """``params['cables']`` cables side by side in one bay, every pair tied at the
    midpoints, clamped high enough above the sag that any clamped midpoint is out of reach of
    a link to any cable at rest; ``manipulators`` manipulators above the bay."""
    n, length = params["cables"], params["length"]
    span, sp, mid = r(0.8 * length), params["spacing"], r(length / 2)
    ids = []
    for i in range(n):
        y = r(i * sp)
        ends = [(0.0, (0.0, y, SUPPORT_Z), (1, 0, 0)), (length, (span, y, SUPPORT_Z), (1, 0, 0))]
        ids.append(data.cable(length, params["bending_stiffness"], params["weight"], ends))
    _, initial = load(data)
    rest = float(initial.shapes[ids[0]].point(mid)[2])
    lengths = {d: r(d * sp + params["slack"]) for d in range(1, n)}
    z = max(_lift_to_tear(rest, d * sp, lengths[d], params["extra_lift"]) for d in lengths)
    for i, cid in enumerate(ids):
        data.reference(cid, mid, (span / 2, i * sp, z), (1, 0, 0))
        data.grip(cid, mid - 0.2 * length)
        data.grip(cid, mid + 0.2 * length)
    for i, j in itertools.combinations(range(n), 2):
        data.interlink(ids[i], mid, ids[j], mid, lengths[j - i])
    for i in range(manipulators):
        data.manipulator((span * (i + 0.5) / manipulators, (n - 1) * sp / 2, SUPPORT_Z + 0.6))

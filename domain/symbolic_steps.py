"""The operators of the symbolic domain, the steps of its plans and their certificates.

:data:`OPERATORS` names every operator of :mod:`domain.symbolic` with its parameters, a
:class:`Step` is one operator of a plan with the certified facts it relies on, and
:func:`candidate_certificates` lists every fact the model of a problem may use
(:func:`all_candidates` adds the reference chains, which need the oracle).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import unified_planning.model as upm

from domain.model import Problem
from domain.progress import stage
from domain.symbolic_facts import Certificate, GeometricOracle
from domain.symbolic_topology import flank_refs, graspable_grips, neighbours

PARAMETER_TYPES: dict[str, str] = {
    "m": "manipulator",
    "m2": "manipulator",
    "c": "cable",
    "g": "grip",
    "g2": "grip",
    "r": "reference",
    "r0": "reference",
    "r1": "reference",
    "r2": "reference",
    "k": "clamp_site",
}
"""Operator parameter name → its type (every operator uses these names)."""

CERTIFICATE_SIGNATURES: dict[str, tuple[str, ...]] = {
    "reach_grip": ("manipulator", "grip"),
    "reach_clamp": ("manipulator", "clamp_site"),
    "reach_lift": ("manipulator", "grip"),
    "safe": ("reference",),
    "safe_pair": ("reference", "reference"),
    "safe_after": ("reference", "reference"),
    "safe_pair_after": ("reference", "reference", "reference"),
    "safe_lift": ("grip",),
    "safe_beside": ("reference", "grip"),
    "safe_lifting": ("reference", "grip"),
    "safe_held": ("reference", "grip", "reference"),
    "safe_release": ("grip", "reference"),
    "safe_next": ("grip", "reference", "reference"),
    "safe_done": ("grip", "reference"),
}

_CLAMP = ("m", "c", "g", "r", "k")
OPERATORS: dict[str, tuple[str, ...]] = {
    "grasp": ("m", "c", "g"),
    "release": ("m", "c", "g"),
    "clamp": _CLAMP,
    "clamp_after": (*_CLAMP, "r0"),
    "clamp_first": _CLAMP,
    "clamp_second": (*_CLAMP, "r0"),
    "clamp_second_after": (*_CLAMP, "r0", "r1"),
    "reposition": ("m", "c", "g"),
    "reposition_start": ("m", "c", "g"),
    "clamp_lifting": (*_CLAMP, "g2"),
    "clamp_beside": (*_CLAMP, "g2"),
    "clamp_held": (*_CLAMP, "g2", "r0"),
    "grasp_held": ("m", "c", "g"),
    "clamp_assist": (*_CLAMP, "g2", "r0"),
    "release_held": ("m", "c", "g", "r0", "r1", "r2"),
    "clamp_next": (*_CLAMP, "g2", "r0"),
    "clamp_assist_next": (*_CLAMP, "g2", "r0"),
    "release_listed": ("m", "c", "g", "r0"),
}
"""Operator name → parameter names, in order."""


@dataclass(frozen=True, slots=True)
class Step:
    """One step of a symbolic plan: operator ``operator`` with ``args`` (parameter → id)."""

    operator: str
    args: tuple[tuple[str, str], ...]

    def __getitem__(self, name: str) -> str:
        return dict(self.args)[name]

    def __str__(self) -> str:
        return f"{self.operator}({', '.join(v for _, v in self.args)})"

    @property
    def certificates(self) -> tuple[Certificate, ...]:
        """The certified facts this step relies on (its geometric preconditions)."""
        a = dict(self.args)
        out = []
        if self.operator in ("grasp", "grasp_held"):
            out.append(Certificate("reach_grip", (a["m"], a["g"])))
        if "k" in a:
            out.append(Certificate("reach_clamp", (a["m"], a["k"])))
        if self.operator in ("reposition", "reposition_start"):
            out.append(Certificate("reach_lift", (a["m"], a["g"])))
        geometric = {
            "clamp": lambda: Certificate("safe", (a["r"],)),
            "clamp_after": lambda: Certificate("safe_after", (a["r"], a["r0"])),
            "clamp_second": lambda: Certificate("safe_pair", tuple(sorted((a["r0"], a["r"])))),
            "reposition": lambda: Certificate("safe_lift", (a["g"],)),
            "clamp_second_after": lambda: Certificate(
                "safe_pair_after", (*sorted((a["r0"], a["r"])), a["r1"])
            ),
            "clamp_lifting": lambda: Certificate("safe_lifting", (a["r"], a["g2"])),
            "clamp_beside": lambda: Certificate("safe_beside", (a["r"], a["g2"])),
            "clamp_held": lambda: Certificate("safe_held", (a["r"], a["g2"], a["r0"])),
            "clamp_assist": lambda: Certificate("safe_held", (a["r"], a["g2"], a["r0"])),
            "release_held": lambda: Certificate("safe_release", (a["g"], a["r0"])),
            "clamp_next": lambda: Certificate("safe_next", (a["g2"], a["r0"], a["r"])),
            "clamp_assist_next": lambda: Certificate("safe_next", (a["g2"], a["r0"], a["r"])),
            "release_listed": lambda: Certificate("safe_done", (a["g"], a["r0"])),
        }
        if self.operator in geometric:
            out.append(geometric[self.operator]())
        return tuple(out)


def candidate_certificates(
    problem: Problem, stop: Callable[[], bool] | None = None
) -> tuple[Certificate, ...]:
    """Every certificate the domain may use for ``problem``, sorted. Once ``stop()`` is true
    (checked per reference) generation ends early, with the certificates found so far,
    unsorted: the caller whose deadline it is must check it.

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
                    pair = tuple(sorted((r.id, r2.id)))
                    out.add(Certificate("safe_pair", pair))
                    out.add(Certificate("safe_after", (r.id, r2.id)))
                    for r0 in premises:
                        if r0 not in pair:
                            out.add(Certificate("safe_pair_after", (*pair, r0)))
                for g2 in grips[d_id]:
                    out.add(Certificate("safe_beside", (r.id, g2)))
                    out.add(Certificate("safe_lifting", (r.id, g2)))
                    out.update(_held_certificates(problem, r.id, d_id, g2))
    return tuple(sorted(out))


def all_candidates(problem: Problem, oracle: GeometricOracle) -> tuple[Certificate, ...]:
    """:func:`candidate_certificates` plus the reference-chain facts of every grip that may
    be lifted beside a neighbour (:meth:`GeometricOracle.chain_certificates`), sorted.

    The chains need the oracle (they are ordered by replaying them); computing them costs
    the lifting replays and one replay per chain step, memoised in ``oracle``, reported as
    the progress stage "ordering reference chains". Once ``oracle.stopped()`` the result is
    partial and unsorted (the caller, whose deadline it is, must check).
    """
    base = candidate_certificates(problem, oracle.stop)
    if oracle.stopped():
        return base
    grips = sorted({c.args[1] for c in base if c.stream == "safe_lifting"})
    chained: set[Certificate] = set()
    with stage("ordering reference chains", total=len(grips)) as advance:
        for g in grips:
            if oracle.stopped():
                return (*base, *chained)
            chained.update(oracle.chain_certificates(g))
            advance()
    return tuple(sorted({*base, *chained}))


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


def steps_of(up_plan: upm.Plan | object) -> tuple[Step, ...]:
    """The :class:`Step` s of a unified-planning sequential plan of this domain."""
    out = []
    for ai in getattr(up_plan, "actions", ()):
        name = ai.action.name
        values = [str(v.object().name) for v in ai.actual_parameters]
        out.append(Step(name, tuple(zip(OPERATORS[name], values, strict=True))))
    return tuple(out)

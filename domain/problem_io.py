"""Reading problem files (docs/format.md): shape checks by the schema, then the cross-field rules.

Every rule raises :class:`~domain.errors.InputError` naming the file and the field path.
The geometric rules (initial interlink slack, taut initial segments) need shape solves and
are checked by :func:`domain.initial.check_initial_state`, which :func:`load_problem` calls
unless ``geometry=False``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from domain.errors import InputError, from_validation_error
from domain.model import (
    Cable,
    CableUncertainty,
    Clamp,
    GoalItem,
    GripPoint,
    Interlink,
    InterlinkEnd,
    Manipulator,
    Metadata,
    Problem,
    Reach,
    ReferencePoint,
    Support,
    Tolerances,
    Uncertainty,
)
from domain.reading import check_plain_data, read_document
from domain.schema import PoseIn, ProblemIn, UncertaintyIn
from geometry import Pose


def load_problem(path: str | Path, *, geometry: bool = True) -> Problem:
    """Read and validate the problem file at ``path`` (YAML or JSON).

    Returns the :class:`Problem`. Raises :class:`InputError` for a file that cannot be read
    within the limits of :func:`domain.reading.read_document` (a regular file of at most
    16 MiB, nesting, integer digits, string keys, no YAML aliases) or breaks any rule of
    docs/format.md; with ``geometry=True`` (default) also when the initial state has a taut
    segment or a taut interlink (the problem is infeasible from the start).
    """
    data = read_document(path)
    problem = problem_from_data(data, str(path))
    if geometry:
        from domain.initial import check_initial_state

        check_initial_state(problem)
    return problem


def problem_from_data(data: Any, source: str = "<data>") -> Problem:
    """Validate plain data (as read from YAML) into a :class:`Problem`.

    Returns the :class:`Problem`. Raises :class:`InputError` naming ``source`` and the field
    for data beyond the limits of :func:`domain.reading.check_plain_data` or breaking a rule
    of docs/format.md.
    """
    check_plain_data(data, source)
    try:
        parsed = ProblemIn.model_validate(data)
    except ValidationError as exc:
        raise from_validation_error(source, exc) from None
    return _Builder(source).build(parsed)


def pose_from(source: str, where: str, pose: PoseIn) -> Pose:
    """A :class:`Pose` from its file form; InputError for a zero or non-finite vector."""
    for name, vec in (("position", pose.position), ("tangent", pose.tangent)):
        if not np.all(np.isfinite(vec)):
            raise InputError(source, f"{where}.{name}", f"must be finite, got {vec}")
    if np.linalg.norm(pose.tangent) < 1e-12:
        raise InputError(source, f"{where}.tangent", "zero tangent: a tangent needs a direction")
    if not np.isfinite(pose.roll):
        raise InputError(source, f"{where}.roll", f"must be finite, got {pose.roll}")
    return Pose(np.array(pose.position, float), np.array(pose.tangent, float), float(pose.roll))


class _Builder:
    """Applies the cross-field rules of docs/format.md while converting to the frozen model."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.ids: dict[str, str] = {}

    def fail(self, where: str, message: str) -> InputError:
        return InputError(self.source, where, message)

    def claim(self, ident: str, where: str) -> None:
        if ident in self.ids:
            raise self.fail(where, f"duplicate id {ident!r} (already used at {self.ids[ident]})")
        self.ids[ident] = where

    def arc(self, s: float, length: float, where: str, cable_id: str) -> float:
        if not np.isfinite(s):
            raise self.fail(where, f"must be finite, got {s}")
        if s < 0:
            raise self.fail(where, f"{s} is negative; arc lengths start at 0")
        if s > length:
            raise self.fail(where, f"{s} is beyond the cable length {length} of {cable_id}")
        return float(s)

    def build(self, p: ProblemIn) -> Problem:
        tol = Tolerances(**p.tolerances.model_dump())
        clamps = []
        for i, k in enumerate(p.clamps):
            self.claim(k.id, f"clamps[{i}].id")
            clamps.append(Clamp(k.id, pose_from(self.source, f"clamps[{i}].pose", k.pose)))
        clamp_ids = {k.id for k in clamps}
        clamp_users: dict[str, str] = {}
        cables = [self.cable(i, c, clamp_ids, clamp_users) for i, c in enumerate(p.cables)]
        manipulators = [self.manipulator(i, m) for i, m in enumerate(p.manipulators)]
        by_id = {c.id: c for c in cables}
        interlinks = [self.interlink(i, link, by_id) for i, link in enumerate(p.interlinks)]
        goal = self.goal(p, by_id)
        margin = tol.interlink_margin
        spread = 0.0 if p.uncertainty is None else p.uncertainty.interlink_length
        for i, link in enumerate(interlinks):
            if margin >= link.length:
                raise self.fail(
                    "tolerances.interlink_margin",
                    f"{margin} leaves no usable length of interlinks[{i}] ({link.id}, "
                    f"{link.length} m)",
                )
            if margin + spread >= link.length:
                raise self.fail(
                    "uncertainty.interlink_length",
                    f"{spread} m leaves no usable length of interlinks[{i}] ({link.id}, "
                    f"{link.length} m, margin {margin} m) at its shortest",
                )
        return Problem(
            name=p.name,
            tolerances=tol,
            clamps=tuple(clamps),
            cables=tuple(cables),
            manipulators=tuple(manipulators),
            interlinks=tuple(interlinks),
            goal=goal,
            metadata=None if p.metadata is None else Metadata.from_data(p.metadata.model_dump()),
            source=self.source,
            uncertainty=None if p.uncertainty is None else self.uncertainty(p.uncertainty, by_id),
        )

    def uncertainty(self, u: UncertaintyIn, cables: dict[str, Cable]) -> Uncertainty:
        """The :class:`Uncertainty` of the block: per-cable entries for known cables, each
        omitted tolerance the block's; the interlink tolerance below every usable length."""
        base = CableUncertainty(u.bending_stiffness, u.torsional_stiffness, u.weight)
        per_cable = []
        for cable_id, own in u.cables.items():
            if cable_id not in cables:
                raise self.fail(f"uncertainty.cables.{cable_id}", f"unknown cable id {cable_id!r}")
            values = {
                name: getattr(base, name) if getattr(own, name) is None else getattr(own, name)
                for name in ("bending_stiffness", "torsional_stiffness", "weight")
            }
            per_cable.append((cable_id, CableUncertainty(**values)))
        return Uncertainty(
            cables=base,
            per_cable=tuple(per_cable),
            interlink_length=u.interlink_length,
            clamp_position=u.clamp_position,
            grip_position=u.grip_position,
        )

    def cable(self, i: int, c: Any, clamp_ids: set[str], clamp_users: dict[str, str]) -> Cable:
        here = f"cables[{i}]"
        self.claim(c.id, f"{here}.id")
        grips = []
        for j, g in enumerate(c.grip_points):
            self.claim(g.id, f"{here}.grip_points[{j}].id")
            s = self.arc(g.s, c.length, f"{here}.grip_points[{j}].s", c.id)
            grips.append(GripPoint(g.id, s))
        refs = []
        for j, r in enumerate(c.reference_points):
            where = f"{here}.reference_points[{j}]"
            self.claim(r.id, f"{where}.id")
            s = self.arc(r.s, c.length, f"{where}.s", c.id)
            if r.clamp not in clamp_ids:
                raise self.fail(f"{where}.clamp", f"unknown clamp id {r.clamp!r}")
            if r.clamp in clamp_users:
                raise self.fail(
                    f"{where}.clamp", f"clamp {r.clamp!r} is already used by {clamp_users[r.clamp]}"
                )
            clamp_users[r.clamp] = r.id
            refs.append(ReferencePoint(r.id, s, r.clamp))
        if not c.supports:
            raise self.fail(f"{here}.supports", "a cable needs at least one support")
        supports = []
        for j, sup in enumerate(c.supports):
            where = f"{here}.supports[{j}]"
            s = self.arc(sup.s, c.length, f"{where}.s", c.id)
            supports.append(Support(s, pose_from(self.source, f"{where}.pose", sup.pose)))
        self.distinct_arcs(here, c.length, grips, refs, supports)
        return Cable(
            id=c.id,
            length=float(c.length),
            bending_stiffness=float(c.bending_stiffness),
            torsional_stiffness=float(c.torsional_stiffness),
            weight=float(c.weight),
            grip_points=tuple(sorted(grips, key=lambda g: g.s)),
            reference_points=tuple(sorted(refs, key=lambda r: r.s)),
            supports=tuple(sorted(supports, key=lambda sp: sp.s)),
        )

    def distinct_arcs(
        self,
        here: str,
        length: float,
        grips: list[GripPoint],
        refs: list[ReferencePoint],
        supports: list[Support],
    ) -> None:
        """Two boundary conditions never share an arc length (docs/format.md).

        Supports and reference points (clamped later) are boundary conditions; so is a grip
        point while grasped, hence a grip point may not sit on a support nor on another grip.
        """
        seen: dict[float, str] = {}
        named = [(f"{here}.supports[{j}].s", sp.s) for j, sp in enumerate(supports)] + [
            (f"{here}.reference_points[{j}].s", r.s) for j, r in enumerate(refs)
        ]
        for where, s in named:
            key = round(s, 9)
            if key in seen:
                raise self.fail(
                    where, f"arc length {s} is already a boundary condition at {seen[key]}"
                )
            seen[key] = where
        support_arcs = {round(sp.s, 9): j for j, sp in enumerate(supports)}
        grip_arcs: dict[float, int] = {}
        for j, g in enumerate(grips):
            key = round(g.s, 9)
            where = f"{here}.grip_points[{j}].s"
            if key in support_arcs:
                raise self.fail(
                    where,
                    f"grip point at {g.s} sits on supports[{support_arcs[key]}] "
                    "and could never be grasped",
                )
            if key in grip_arcs:
                raise self.fail(where, f"arc length {g.s} is already grip_points[{grip_arcs[key]}]")
            grip_arcs[key] = j

    def manipulator(self, i: int, m: Any) -> Manipulator:
        here = f"manipulators[{i}]"
        self.claim(m.id, f"{here}.id")
        pose = pose_from(self.source, f"{here}.pose", m.pose)
        reach = None
        if m.reach is not None:
            cx, cy, cz = (float(x) for x in m.reach.center)
            reach = Reach((cx, cy, cz), float(m.reach.radius))
            if not reach.contains(pose.position):
                dist = float(np.linalg.norm(pose.position - np.asarray(reach.center)))
                raise self.fail(
                    f"{here}.pose.position",
                    f"initial pose is outside the reach: {dist:.3f} m > {reach.radius} m "
                    "from the center",
                )
        return Manipulator(m.id, pose, reach)

    def interlink(self, i: int, link: Any, cables: dict[str, Cable]) -> Interlink:
        here = f"interlinks[{i}]"
        self.claim(link.id, f"{here}.id")
        ends = []
        for j, e in enumerate(link.between):
            where = f"{here}.between[{j}]"
            if e.cable not in cables:
                raise self.fail(f"{where}.cable", f"unknown cable id {e.cable!r}")
            s = self.arc(e.s, cables[e.cable].length, f"{where}.s", e.cable)
            ends.append(InterlinkEnd(e.cable, s))
        if ends[0] == ends[1]:
            raise self.fail(f"{here}.between", "both ends are the same cable point")
        return Interlink(link.id, (ends[0], ends[1]), float(link.length))

    def goal(self, p: ProblemIn, cables: dict[str, Cable]) -> tuple[GoalItem, ...]:
        if p.goal is None:
            return tuple(GoalItem(c.id, r.id) for c in cables.values() for r in c.reference_points)
        items: list[GoalItem] = []
        for i, g in enumerate(p.goal):
            where = f"goal[{i}]"
            if g.cable not in cables:
                raise self.fail(f"{where}.cable", f"unknown cable id {g.cable!r}")
            if g.reference not in {r.id for r in cables[g.cable].reference_points}:
                raise self.fail(
                    f"{where}.reference",
                    f"{g.reference!r} is not a reference point of cable {g.cable}",
                )
            item = GoalItem(g.cable, g.reference)
            if item in items:
                raise self.fail(where, f"{g.reference} is listed twice")
            items.append(item)
        return tuple(items)

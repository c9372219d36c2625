"""The macro table: what each manipulator may do in the next action set, declared once.

Each :class:`Macro` names a generator of one manipulator's primitive action in the set
being built, given the node being expanded. An action set is one choice per manipulator
(:mod:`tamp.search.successors`), so the paper's strategies and the ones beyond it are
compositions of these across consecutive sets:

- AlignReferencePoint (§III-D): ``align-grasp`` in set k−1, ``align-clamp`` in set k.
- single-step pair (Alg. 2) and k clamps in one set: k ``align-clamp`` in one set.
- reposition resolution (Alg. 3–5): ``support-grasp``, then the ``partner`` or
  ``control-law`` repair sampler while others clamp (Algorithm 4's list), then ``release``.
- two manipulators on one cable (§VII): ``support-grasp`` of a cable another manipulator
  holds, on a segment beyond a clamped point.
- hold part-way: ``hold-part-way`` or ``lift`` of a held grip, clamps by others, then its
  own ``align-clamp``.
- release and re-grasp elsewhere: ``release``, then a grasp of another grip.

Each macro names the operators of the symbolic domain
(:data:`domain.symbolic.operators.OPERATORS`) it realises; the primitive it emits and
whether its manipulator is free or holding are read from those operators, so the two
tables cannot drift apart (:func:`macro` raises at import when they disagree). At run time
the search asks the operator table what it may do (:func:`manipulator_options`): a macro is
tried for a manipulator when the precondition of one of its operators on the manipulator's
own status holds, and an action it generates is offered only when the preconditions of one
of its operators on the facts a geometric state determines
(:data:`domain.symbolic.facts.STATE_PREDICATES`) hold in the node's state, so a change to an
operator changes both planners.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np

from domain.model import Problem
from domain.plan import Action, ClampCable, GraspCable, ReleaseManipulator, RepositionManipulator
from domain.shapes import BCKind
from domain.state import State
from domain.symbolic.facts import (
    StateFacts,
    applicable,
    primitive_args,
    state_facts,
    state_projection,
)
from domain.symbolic.operators import OPERATORS, Atom, Operator, Primitive
from geometry import Pose
from tamp.search.estimate import serving_refs
from tamp.search.node import Node
from tamp.search.options import SearchOptions
from tamp.search.samplers import free_span, lift_poses, line_poses


@dataclass
class Expansion:
    """What the macros see of the node being expanded (with a memo of cable points)."""

    problem: Problem
    node: Node
    options: SearchOptions
    _points: dict[tuple[str, float], np.ndarray] = field(default_factory=dict)
    _poses: dict[tuple[str, float], Pose] = field(default_factory=dict)
    facts: StateFacts = field(init=False)
    verdicts: dict[tuple[str, bool], bool] = field(default_factory=dict)
    checks: dict[tuple[str, ...], list[tuple[Atom, ...]]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.facts = state_facts(self.problem, self.node.state)

    def reference_of(self, clamp_id: str) -> str:
        """The id of the reference clamp ``clamp_id`` is meant for."""
        return self.problem.clamp_owner(clamp_id)[1].id

    @property
    def state(self) -> State:
        return self.node.state

    def pose(self, cable_id: str, s: float) -> Pose:
        """The pose of ``cable_id`` at ``s`` in the node's state (memoised)."""
        key = (cable_id, s)
        p = self._poses.get(key)
        if p is None:
            p = self._poses[key] = self.state.shapes[cable_id].pose(s)
        return p

    def point(self, cable_id: str, s: float) -> np.ndarray:
        """The position (3,) [m] of ``cable_id`` at ``s`` in the node's state (memoised)."""
        key = (cable_id, s)
        p = self._points.get(key)
        if p is None:
            p = self._points[key] = self.state.shapes[cable_id].point(s)
        return p

    def grip_free(self, cable_id: str, grip_id: str) -> bool:
        """No manipulator holds the grip and no support or clamp fixes the cable there."""
        s = self.problem.cable(cable_id).grip(grip_id).s
        if self.state.holder_of(cable_id, grip_id) is not None:
            return False
        bc = self.state.bc_at(cable_id, s)
        return bc is None or bc.kind is BCKind.GRASP


ACTION_OF: dict[Primitive, type[Action]] = {
    Primitive.GRASP: GraspCable,
    Primitive.CLAMP: ClampCable,
    Primitive.REPOSITION: RepositionManipulator,
    Primitive.RELEASE: ReleaseManipulator,
}
"""The primitive action class (domain.plan) of each :class:`Primitive`."""


@dataclass(frozen=True, slots=True)
class Macro:
    """One entry of :data:`MACROS`: ``generate(expansion, manipulator)`` yields the actions
    a manipulator may take in the next set. ``realises``: the symbolic operators
    (:data:`domain.symbolic.operators.OPERATORS`) whose primitive the macro proposes;
    ``emits`` (their :class:`Primitive`) and ``when`` ('free' or 'holding', their
    ``free m`` / ``holding m g`` precondition) are derived from them by :func:`macro`."""

    name: str
    realises: tuple[str, ...]
    emits: Primitive
    when: str
    doc: str
    generate: Callable[[Expansion, str], Iterator[Action]]


def manipulator_status(op: Operator) -> str:
    """'free' or 'holding': the precondition of ``op`` on its manipulator ``m``.

    ValueError when ``op`` requires neither or both."""
    found = {
        a.predicate
        for a in op.preconditions
        if a.predicate in ("free", "holding") and a.args[:1] == ("m",)
    }
    if len(found) != 1:
        raise ValueError(f"operator {op.name} needs exactly one of free m / holding m g")
    return found.pop()


def macro(
    name: str, realises: tuple[str, ...], generate: Callable[[Expansion, str], Iterator[Action]]
) -> Macro:
    """The macro ``name`` realising the operators ``realises``, with ``emits`` and ``when``
    derived from them and the generator's docstring as its doc.

    ValueError when ``realises`` is empty, names an unknown operator, or its operators
    disagree on the primitive they emit or on free / holding."""
    if not realises:
        raise ValueError(f"macro {name} realises no operator")
    unknown = [op for op in realises if op not in OPERATORS]
    if unknown:
        raise ValueError(f"macro {name} realises unknown operators {', '.join(unknown)}")
    ops = [OPERATORS[op] for op in realises]
    emits = {op.emits for op in ops}
    when = {manipulator_status(op) for op in ops}
    if len(emits) != 1 or len(when) != 1:
        detail = ", ".join(f"{o.name}: {o.emits.value} when {manipulator_status(o)}" for o in ops)
        raise ValueError(f"macro {name} realises operators that disagree ({detail})")
    return Macro(name, realises, emits.pop(), when.pop(), generate.__doc__ or "", generate)


def align_grasp(exp: Expansion, m_id: str) -> Iterator[Action]:
    """Grasp a grip that serves an unclamped goal reference (first half of
    AlignReferencePoint), when the grip and that reference's clamp are within reach."""
    problem = exp.problem
    man = problem.manipulator(m_id)
    clamped = exp.state.clamped
    for cable in problem.cables:
        for g in cable.grip_points:
            refs = serving_refs(problem, cable.id, g.id, clamped)
            if not refs or not exp.grip_free(cable.id, g.id):
                continue
            k_pos = problem.clamp(cable.reference(refs[0]).clamp).pose.position
            if man.can_reach(exp.point(cable.id, g.s)) and man.can_reach(k_pos):
                yield GraspCable(m_id, cable.id, g.id)


def support_grasp(exp: Expansion, m_id: str) -> Iterator[Action]:
    """Grasp, to hold or move it, the free, reachable grip nearest each interlink end
    (within ``support_radius`` of arc, no support or clamp in between) that serves no
    reference: the paper's repositioning grasp, and the second manipulator of §VII."""
    problem, state = exp.problem, exp.state
    man = problem.manipulator(m_id)
    seen: set[str] = set()
    for link in problem.interlinks:
        for end in link.ends:
            cable = problem.cable(end.cable)
            lo, hi = free_span(state, cable.id, end.s)
            best = None
            for g in cable.grip_points:
                d = abs(g.s - end.s)
                if d > exp.options.support_radius or not lo < g.s < hi:
                    continue
                if serving_refs(problem, cable.id, g.id, state.clamped):
                    continue
                if not exp.grip_free(cable.id, g.id):
                    continue
                if not man.can_reach(exp.point(cable.id, g.s)):
                    continue
                if best is None or d < best[0]:
                    best = (d, g)
            if best is None or best[1].id in seen:
                continue
            seen.add(best[1].id)
            yield GraspCable(m_id, cable.id, best[1].id)


def align_clamp(exp: Expansion, m_id: str) -> Iterator[Action]:
    """Clamp the held grip to the clamp of an unclamped goal reference it serves (second
    half of AlignReferencePoint; several in one set are the single-step and k-clamp sets)."""
    problem = exp.problem
    held = exp.state.manipulators[m_id].holding
    assert held is not None
    man = problem.manipulator(m_id)
    for ref_id in serving_refs(problem, held[0], held[1], exp.state.clamped):
        clamp = problem.cable(held[0]).reference(ref_id).clamp
        if man.can_reach(problem.clamp(clamp).pose.position):
            yield ClampCable(m_id, held[0], clamp)


def hold_part_way(exp: Expansion, m_id: str) -> Iterator[Action]:
    """Move a held grip that serves a reference part of the way to that reference's clamp
    (``line`` sampler), to hold it there while others clamp."""
    if exp.node.repositions(m_id) >= exp.options.max_repositions:
        return
    problem = exp.problem
    ms = exp.state.manipulators[m_id]
    assert ms.holding is not None
    man = problem.manipulator(m_id)
    for ref_id in serving_refs(problem, ms.holding[0], ms.holding[1], exp.state.clamped)[:1]:
        clamp = problem.clamp(problem.cable(ms.holding[0]).reference(ref_id).clamp)
        for pose in line_poses(ms.pose, clamp.pose, exp.options.line_fractions):
            if man.can_reach(pose.position):
                yield RepositionManipulator(m_id, pose)


def lift(exp: Expansion, m_id: str) -> Iterator[Action]:
    """Raise a held grip by fractions of the vertical play of the near-taut interlinks it
    moves (``lift`` sampler), making room for a partner that will be clamped higher."""
    if exp.node.repositions(m_id) >= exp.options.max_repositions:
        return
    problem = exp.problem
    ms = exp.state.manipulators[m_id]
    assert ms.holding is not None
    s = problem.cable(ms.holding[0]).grip(ms.holding[1]).s
    man = problem.manipulator(m_id)
    poses = lift_poses(problem, exp.state, ms.holding[0], s, ms.pose, exp.options.lift_fractions)
    for pose in poses:
        if man.can_reach(pose.position):
            yield RepositionManipulator(m_id, pose)


def release(exp: Expansion, m_id: str) -> Iterator[Action]:
    """Let go of a held grip that serves no unclamped reference (ends a reposition
    resolution; frees the manipulator to re-grasp elsewhere). A grip that serves one is
    clamped instead: releasing it only undoes its grasp."""
    held = exp.state.manipulators[m_id].holding
    assert held is not None
    if not serving_refs(exp.problem, held[0], held[1], exp.state.clamped):
        yield ReleaseManipulator(m_id)


_CLAMPS = ("clamp", "clamp_after", "clamp_first", "clamp_second", "clamp_second_after")
_CLAMPS_WHILE_HELD = ("clamp_lifting", "clamp_beside", "clamp_held", "clamp_next")
_ASSIST_CLAMPS = ("clamp_assist", "clamp_assist_next")

MACROS: tuple[Macro, ...] = (
    macro("align-clamp", _CLAMPS + _CLAMPS_WHILE_HELD + _ASSIST_CLAMPS, align_clamp),
    macro("align-grasp", ("grasp",), align_grasp),
    macro("support-grasp", ("grasp", "grasp_held"), support_grasp),
    macro("hold-part-way", ("reposition_start",), hold_part_way),
    macro("lift", ("reposition", "reposition_start"), lift),
    macro("release", ("release", "release_held", "release_listed"), release),
)
"""The per-manipulator macros, in the order their actions are tried."""


STATUS_PARAMETERS = frozenset(("m", "g"))
"""The parameters of a manipulator's own status: itself and the grip it holds."""


def tried(exp: Expansion, macro: Macro, m_id: str) -> bool:
    """True when one operator ``macro`` realises has its preconditions on ``m_id``'s own
    status (the :data:`STATE_PREDICATES` atoms over ``m`` and its held grip ``g``: ``free m``
    or ``holding m g``) true in the node's state. Those atoms say only whether ``m_id`` is
    free, so the verdict is memoised per expansion by (macro, free)."""
    held = exp.state.manipulators[m_id].holding
    key = (macro.name, held is None)
    hit = exp.verdicts.get(key)
    if hit is None:
        args = {"m": m_id, "g": held[1] if held is not None else ""}
        hit = exp.verdicts[key] = any(
            applicable(
                [a for a in state_projection(name, STATUS_PARAMETERS) if "m" in a.args],
                exp.facts,
                args,
            )
            for name in macro.realises
        )
    return hit


def realised(exp: Expansion, macro: Macro, action: Action) -> bool:
    """True when one operator ``macro`` realises has its preconditions on the facts of the
    node's state (:data:`STATE_PREDICATES`, on the parameters ``action`` fixes: its
    manipulator, cable, grip and clamp) true: the operator table's verdict that the
    search may offer ``action``."""
    args = primitive_args(exp.state, action, exp.reference_of)
    key = (macro.name, *args)
    checks = exp.checks.get(key)
    if checks is None:
        checks = exp.checks[key] = [state_projection(name, args) for name in macro.realises]
    return any(applicable(atoms, exp.facts, args) for atoms in checks)


def manipulator_options(exp: Expansion, m_id: str) -> list[tuple[str, Action]]:
    """Every (macro name, action) manipulator ``m_id`` may take in the next set: the
    actions of the macros :func:`tried` for it that an operator :func:`realised`."""
    out = []
    for macro in MACROS:
        if not tried(exp, macro, m_id):
            continue
        out += [(macro.name, a) for a in macro.generate(exp, m_id) if realised(exp, macro, a)]
    return out

"""The ground facts of the symbolic domain, and the operators of the table grounded on them.

A fact is a tuple ``(predicate, id, …)``. :func:`initial_facts` is the symbolic model's
initial state (the model of :mod:`domain.symbolic.model` is built from it);
:func:`state_facts` is what a geometric :class:`~domain.state.State` between two action sets
says of the :data:`STATE_PREDICATES`, the predicates the search and the symbolic planners
share. :func:`bindings` grounds an operator's atoms on a set of facts (pyperplan's
``applicable``, lifted), :func:`ground` gives a step's preconditions, add and delete effects
as facts and :func:`progress` applies them.

The other predicates of :data:`~domain.symbolic.operators.PREDICATES` are the symbolic
abstraction's own bookkeeping, which a geometric state does not determine and the search
leaves to its oracle: ``idle`` / ``alone`` / ``assisting`` (one holder per cable, two while
it is held at a target), ``resting`` / ``lifted`` / ``raised`` / ``rising`` / ``held_for`` /
``chain_at`` / ``pending`` (the history of moves and the protocol that sequences an action
set), ``open`` / ``near`` / ``flanks`` (which grip may clamp a reference: the symbolic domain
keeps only the coinciding grip, the search any grip within ``grip_to_reference``).
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass

from domain.model import Problem
from domain.plan import Action, ClampCable, GraspCable
from domain.state import State
from domain.symbolic.operators import OPERATORS, Atom, Operator, Step
from domain.symbolic.streams import STREAMS, Certificate
from domain.symbolic.topology import flank_refs, graspable_grips, near_grips

Fact = tuple[str, ...]
"""``(predicate, id, …)``: one ground atom."""

STATE_PREDICATES: frozenset[str] = frozenset(
    ("free", "holding", "clamped", "unclamped", "steady", "grip_of", "ref_of", "clamp_of")
)
"""The predicates a geometric state between two action sets determines (``steady``: no set
is open), hence the ones by which the search asks the operator table what a manipulator may
do (:func:`state_facts`)."""


def initial_facts(problem: Problem) -> list[Fact]:
    """The symbolic model's initial state of ``problem`` without the certified facts, in the
    order the model declares it: ``steady``; per manipulator ``free``; per cable ``idle``,
    ``alone``, ``resting``, its grips (``grip_of``, then per graspable grip ``open`` and
    ``flanks``) and its references (``ref_of``, ``clamp_of``, ``unclamped``, ``near``)."""
    out: list[Fact] = [("steady",)]
    out += [("free", m.id) for m in problem.manipulators]
    for c in problem.cables:
        out += [("idle", c.id), ("alone", c.id), ("resting", c.id)]
        out += [("grip_of", g.id, c.id) for g in c.grip_points]
        for g_id in graspable_grips(c):
            out.append(("open", g_id))
            flanks = flank_refs(problem, c, g_id)
            if flanks is not None:
                out.append(("flanks", g_id, *flanks))
        for r in c.reference_points:
            out += [("ref_of", r.id, c.id), ("clamp_of", r.id, r.clamp), ("unclamped", r.id)]
            out += [("near", g_id, r.id) for g_id in near_grips(problem, c, r)]
    return out


@dataclass(frozen=True, slots=True)
class Static:
    """The static facts of a problem over :data:`STATE_PREDICATES` (``grip_of``,
    ``ref_of``, ``clamp_of``) and its reference ids."""

    facts: frozenset[Fact]
    references: frozenset[str]

    @classmethod
    def of(cls, problem: Problem) -> Static:
        facts: set[Fact] = set()
        for c in problem.cables:
            facts.update(("grip_of", g.id, c.id) for g in c.grip_points)
            for r in c.reference_points:
                facts |= {("ref_of", r.id, c.id), ("clamp_of", r.id, r.clamp)}
        return cls(frozenset(facts), frozenset(problem.lookup.references))


_STATIC: dict[int, tuple[Problem, Static]] = {}
"""id(problem) → (the problem, its :class:`Static`): the last few problems asked about (the
search asks once per expansion; the problem is kept beside its entry so its id stays its
own)."""


def static_of(problem: Problem) -> Static:
    """:meth:`Static.of` ``problem``, tabled for the last 8 problems."""
    hit = _STATIC.get(id(problem))
    if hit is None or hit[0] is not problem:
        if len(_STATIC) >= 8:
            _STATIC.pop(next(iter(_STATIC)))
        hit = _STATIC[id(problem)] = (problem, Static.of(problem))
    return hit[1]


@dataclass(frozen=True, slots=True)
class StateFacts:
    """The facts over :data:`STATE_PREDICATES` true in ``state`` between two sets, answered
    from the state without listing them (the search asks a few per action): who is
    ``free`` or ``holding`` which grip, which references are ``clamped`` or ``unclamped``,
    ``steady``, and the problem's static facts."""

    static: Static
    state: State

    def __contains__(self, fact: object) -> bool:
        if not isinstance(fact, tuple) or not fact:
            return False
        kind, args = fact[0], fact[1:]
        ms = self.state.manipulators
        if kind == "free" and len(args) == 1:
            return args[0] in ms and ms[args[0]].holding is None
        if kind == "holding" and len(args) == 2:
            held = ms[args[0]].holding if args[0] in ms else None
            return held is not None and held[1] == args[1]
        if kind == "clamped" and len(args) == 1:
            return args[0] in self.state.clamped
        if kind == "unclamped" and len(args) == 1:
            return args[0] in self.static.references and args[0] not in self.state.clamped
        if kind == "steady":
            return not args
        return fact in self.static.facts

    def __iter__(self) -> Iterator[Fact]:
        yield ("steady",)
        for m in self.state.manipulators.values():
            yield ("free", m.id) if m.holding is None else ("holding", m.id, m.holding[1])
        for r in sorted(self.static.references):
            yield ("clamped" if r in self.state.clamped else "unclamped", r)
        yield from sorted(self.static.facts)

    def __len__(self) -> int:
        return (
            1 + len(self.state.manipulators) + len(self.static.references) + len(self.static.facts)
        )


def state_facts(problem: Problem, state: State) -> StateFacts:
    """The facts over :data:`STATE_PREDICATES` true in ``state`` (between two sets)."""
    return StateFacts(static_of(problem), state)


def primitive_args(
    state: State, action: Action, reference_of: Callable[[str], str]
) -> dict[str, str]:
    """The operator parameters a primitive ``action`` in ``state`` fixes: ``m``, ``c`` and
    ``g`` (the grasped or held grip) and, for a clamp, ``k`` and its reference ``r``
    (``reference_of(k)``). Empty of ``c`` and ``g`` when the manipulator holds nothing."""
    args = {"m": action.manipulator}
    if isinstance(action, GraspCable):
        return {**args, "c": action.cable, "g": action.grip}
    held = state.manipulators[action.manipulator].holding
    if held is not None:
        args |= {"c": held[0], "g": held[1]}
    if isinstance(action, ClampCable):
        args |= {"k": action.clamp, "r": reference_of(action.clamp)}
    return args


_PROJECTIONS: dict[tuple[str, tuple[str, ...]], tuple[Operator, tuple[Atom, ...]]] = {}


def projection(op: Operator, over: Collection[str], bound: Collection[str]) -> tuple[Atom, ...]:
    """The preconditions of ``op`` on the predicates ``over`` whose parameters are all in
    ``bound``."""
    return tuple(a for a in op.preconditions if a.predicate in over and set(a.args) <= set(bound))


def state_projection(operator: str, bound: Collection[str]) -> tuple[Atom, ...]:
    """:func:`projection` of the operator named ``operator`` on :data:`STATE_PREDICATES`,
    read from the table now (so a change to :data:`OPERATORS`, e.g. in a test, is seen at
    once) and memoised by the operator and ``bound`` (the search asks this for every action
    it offers)."""
    op = OPERATORS[operator]
    key = (operator, tuple(sorted(bound)))
    hit = _PROJECTIONS.get(key)
    if hit is None or hit[0] is not op:  # an operator replaced in the table is new
        if len(_PROJECTIONS) >= 4096:
            _PROJECTIONS.clear()
        hit = _PROJECTIONS[key] = (op, projection(op, STATE_PREDICATES, bound))
    return hit[1]


def effects_on(
    operator: str, over: Collection[str], args: Mapping[str, str]
) -> tuple[frozenset[Fact], frozenset[Fact]]:
    """(add, delete): the effects of the operator named ``operator`` on the predicates
    ``over`` whose parameters ``args`` all bind, as facts."""
    op = OPERATORS[operator]

    def facts(atoms: frozenset[Atom]) -> frozenset[Fact]:
        return frozenset(
            (a.predicate, *(args[p] for p in a.args))
            for a in atoms
            if a.predicate in over and all(p in args for p in a.args)
        )

    return facts(op.add_effects), facts(op.del_effects)


def bindings(
    atoms: Sequence[Atom],
    facts: Collection[Fact],
    args: Mapping[str, str],
    holds: Callable[[Certificate], bool] | None = None,
    of: Callable[[str], Iterable[Fact]] | None = None,
) -> Iterator[dict[str, str]]:
    """Every extension of ``args`` (parameter → id) under which all ``atoms`` are ``facts``,
    binding the parameters they leave open by matching the facts of their predicate in the
    order ``of(predicate)`` gives them (default: sorted, so that the first binding does not
    depend on hashing). A stream atom whose parameters are bound and that is no fact holds
    when ``holds`` certifies it (the facts need not list the certified ones)."""
    if not atoms:
        yield dict(args)
        return
    atom, rest = atoms[0], atoms[1:]
    if all(p in args for p in atom.args):
        values = tuple(args[p] for p in atom.args)
        if (atom.predicate, *values) in facts or (
            holds is not None
            and atom.predicate in STREAMS
            and holds(Certificate.of(atom.predicate, values))
        ):
            yield from bindings(rest, facts, args, holds, of)
        return
    found = (
        of(atom.predicate) if of is not None else sorted(f for f in facts if f[0] == atom.predicate)
    )
    for fact in found:
        if len(fact) != len(atom.args) + 1:
            continue
        new = dict(args)
        if all(new.setdefault(p, v) == v for p, v in zip(atom.args, fact[1:], strict=True)):
            yield from bindings(rest, facts, new, holds, of)


def by_predicate(facts: Collection[Fact]) -> Callable[[str], Iterable[Fact]]:
    """``of`` for :func:`bindings`: the facts of each predicate, sorted, tabled once."""
    table: dict[str, list[Fact]] = {}
    for f in sorted(facts):
        table.setdefault(f[0], []).append(f)
    return lambda predicate: table.get(predicate, ())


def applicable(atoms: Sequence[Atom], facts: Collection[Fact], args: Mapping[str, str]) -> bool:
    """Some extension of ``args`` makes every atom of ``atoms`` a fact (:func:`bindings`;
    look-ups only when ``args`` binds every parameter)."""
    try:
        return all((a.predicate, *(args[p] for p in a.args)) in facts for a in atoms)
    except KeyError:  # a parameter to bind
        return next(bindings(atoms, facts, args), None) is not None


@dataclass(frozen=True, slots=True)
class Ground:
    """A step as facts: its preconditions, add effects and delete effects."""

    step: Step
    pre: frozenset[Fact]
    add: frozenset[Fact]
    delete: frozenset[Fact]


def ground(step: Step) -> Ground:
    """The preconditions and effects of ``step`` (its operator's, on its arguments), stream
    preconditions as facts of their canonical order."""
    op = OPERATORS[step.operator]
    a = dict(step.args)

    def fact(atom: Atom) -> Fact:
        values = tuple(a[p] for p in atom.args)
        if atom.predicate in STREAMS:
            values = Certificate.of(atom.predicate, values).args
        return (atom.predicate, *values)

    return Ground(
        step,
        frozenset(fact(x) for x in op.preconditions),
        frozenset(fact(x) for x in op.add_effects),
        frozenset(fact(x) for x in op.del_effects),
    )


def progress(facts: Collection[Fact], g: Ground) -> frozenset[Fact]:
    """The facts after ``g`` (delete effects first, then add effects, as in PDDL)."""
    return frozenset(f for f in facts if f not in g.delete) | g.add

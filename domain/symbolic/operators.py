"""The operators of the symbolic domain, declared once as data, and the steps of its plans.

Each :class:`Operator` (pyperplan's ``Operator``, lifted) gives its typed parameters, its
preconditions and effects over the predicates of :data:`PREDICATES` and the streams of
:mod:`domain.symbolic.streams`, the primitive action it emits and its place in an action
set. Everything else is derived from :data:`OPERATORS`: the unified-planning model and its
PDDL (:mod:`domain.symbolic.model`), the certificates a step relies on
(:attr:`Step.certificates`: its stream preconditions), the parsing of PDDL plans
(:mod:`domain.symbolic.plan_text`) and the conversion of a symbolic plan into action sets
(:mod:`tamp.symbolic.action_sets`) and back (:mod:`domain.symbolic.realise`). The TAMP
search reads the table at run time too: it offers an action only when an operator it
realises is applicable on the facts of the state (:mod:`domain.symbolic.facts`,
:mod:`tamp.search.macros`).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

from domain.symbolic.streams import STREAMS, Certificate

TYPES = ("cable", "manipulator", "grip", "reference", "clamp_site")
"""Object types (a clamp is a ``clamp_site``, so that the type does not clash with the
``clamp`` operator in UP's PDDL writer)."""

PARAMETER_TYPES: dict[str, str] = {
    "m": "manipulator",
    "c": "cable",
    "g": "grip",
    "g2": "grip",
    "r": "reference",
    "r0": "reference",
    "r1": "reference",
    "r2": "reference",
    "k": "clamp_site",
}
"""Parameter name → its type (every operator and predicate names its parameters so)."""


def _typed(names: str) -> tuple[tuple[str, str], ...]:
    return tuple((n, PARAMETER_TYPES[n]) for n in names.split())


PREDICATES: dict[str, tuple[tuple[str, str], ...]] = {
    "free": _typed("m"),
    "holding": _typed("m g"),
    "idle": _typed("c"),
    "resting": _typed("c"),
    "lifted": _typed("c"),
    "raised": _typed("g"),
    "open": _typed("g"),
    "clamped": _typed("r"),
    "unclamped": _typed("r"),
    "steady": (),
    "pending": _typed("r"),
    "rising": _typed("g"),
    "held_for": _typed("g r"),
    "chain_at": _typed("g r"),
    "alone": _typed("c"),
    "assisting": _typed("m"),
    "flanks": _typed("g r1 r2"),
    "grip_of": _typed("g c"),
    "ref_of": _typed("r c"),
    "clamp_of": _typed("r k"),
    "near": _typed("g r"),
}
"""The predicates of the model besides the streams (name → typed parameters), in the order
the model declares them; docs/symbolic-domain.md says what each means."""


@dataclass(frozen=True, slots=True)
class Atom:
    """``predicate(args…)`` over operator parameter names."""

    predicate: str
    args: tuple[str, ...]

    def __str__(self) -> str:
        return f"{self.predicate}({', '.join(self.args)})"


def _atom(text: str) -> Atom:
    name, *args = text.split()
    return Atom(name, tuple(args))


class Primitive(enum.Enum):
    """The primitive action (docs/format.md) an operator emits."""

    GRASP = "grasp"
    CLAMP = "clamp"
    REPOSITION = "reposition"
    RELEASE = "release"


class PoseRule(enum.Enum):
    """How a reposition's target is chosen (by the planner's oracle).

    ``LIFT``: the grip's lift pose (its pose in its cable's goal configuration).
    ``LIFTING_TARGET``: the target the closing step's ``safe_lifting(r, g)`` was judged with.
    """

    LIFT = "lift"
    LIFTING_TARGET = "lifting-target"


class Place(enum.Enum):
    """An operator's place in the action sets of a plan.

    ``STARTS`` a new set; ``JOINS`` the set its partner (the step just before it) opened;
    ``NEUTRAL`` (no shape change) joins the previous set when that set neither involves its
    manipulator nor moves its cable, and starts one otherwise.
    """

    STARTS = "starts"
    JOINS = "joins"
    NEUTRAL = "neutral"


@dataclass(frozen=True, slots=True)
class Operator:
    """One operator: typed ``parameters``; ``preconditions`` (stream atoms included: they are
    its certificates); ``effects`` in order, each (atom, value: True adds, False deletes);
    the ``emits``-ed primitive action with its ``pose`` rule (repositions only); its
    ``place`` in an action set and, for ``JOINS``, the ``partner`` whose set it closes."""

    name: str
    parameters: tuple[tuple[str, str], ...]
    preconditions: tuple[Atom, ...]
    effects: tuple[tuple[Atom, bool], ...]
    emits: Primitive
    place: Place
    pose: PoseRule | None = None
    partner: str | None = None

    @property
    def arity(self) -> int:
        return len(self.parameters)

    @property
    def add_effects(self) -> frozenset[Atom]:
        return frozenset(a for a, value in self.effects if value)

    @property
    def del_effects(self) -> frozenset[Atom]:
        return frozenset(a for a, value in self.effects if not value)

    @property
    def certificates(self) -> tuple[Atom, ...]:
        """The preconditions on stream predicates: the facts the oracle must certify."""
        return tuple(a for a in self.preconditions if a.predicate in STREAMS)


def _op(
    name: str,
    params: str,
    pre: str,
    eff: str,
    emits: Primitive,
    place: Place = Place.STARTS,
    pose: PoseRule | None = None,
    partner: str | None = None,
) -> Operator:
    """An operator from text: atoms separated by ``,``, effects prefixed ``+`` / ``-``."""
    effects = tuple((_atom(e[1:]), e[0] == "+") for e in (x.strip() for x in eff.split(",")) if e)
    atoms = tuple(_atom(p) for p in pre.split(",") if p.strip())
    return Operator(name, _typed(params), atoms, effects, emits, place, pose, partner)


def _clamp(
    name: str,
    extra: str = "",
    pre: str = "",
    eff: str = "",
    *,
    assist: bool = False,
    closes: str | None = None,
) -> Operator:
    """A clamp operator: ``m`` clamps ``r`` of ``c`` at ``k`` with grip ``g`` (shared core),
    plus the variant's ``extra`` parameters, preconditions and effects. An ``assist`` clamp
    is a second holder's (the first keeps holding the cable); one that ``closes`` a set
    opened by that partner lacks ``steady``, every other needs it."""
    core = "grip_of g c, holding m g, " + ("assisting m" if assist else "alone c")
    core += ", ref_of r c, near g r, clamp_of r k, unclamped r, reach_clamp m k"
    core += "" if closes else ", steady"
    head = "-holding m g, +free m, " + ("-assisting m, +alone c, " if assist else "")
    tail = "" if assist else "+idle c, +resting c, -lifted c, -raised g, "
    tail += "-open g, -unclamped r, +clamped r"
    place = Place.JOINS if closes else Place.STARTS
    return _op(
        name,
        f"m c g r k {extra}",
        f"{core}, {pre}",
        f"{head}{eff}, {tail}",
        Primitive.CLAMP,
        place,
        partner=closes,
    )


_NEXT_PRE = "chain_at g2 r0, safe_next g2 r0 r"
_NEXT_EFF = "-chain_at g2 r0, +chain_at g2 r, -held_for g2 r0"  # from now on only the chain

_OPERATORS = (
    _op(
        "grasp",
        "m c g",
        "grip_of g c, free m, open g, steady, reach_grip m g, idle c",
        "-free m, +holding m g, -idle c",
        Primitive.GRASP,
        Place.NEUTRAL,
    ),
    _op(
        "release",
        "m c g",
        "grip_of g c, holding m g, alone c, steady, resting c",
        "-holding m g, +free m, +idle c",
        Primitive.RELEASE,
        Place.NEUTRAL,
    ),
    _clamp("clamp", pre="safe r"),
    _clamp("clamp_after", "r0", "clamped r0, safe_after r r0"),
    _clamp("clamp_first", eff="-steady, +pending r"),
    _clamp(
        "clamp_second",
        "r0",
        "pending r0, safe_pair r0 r",
        "-pending r0, +steady",
        closes="clamp_first",
    ),
    _clamp(
        "clamp_second_after",
        "r0 r1",
        "pending r0, clamped r1, safe_pair_after r0 r r1",
        "-pending r0, +steady",
        closes="clamp_first",
    ),
    _op(
        "reposition",
        "m c g",
        "grip_of g c, holding m g, alone c, resting c, steady, reach_lift m g, safe_lift g",
        "+raised g, -resting c, +lifted c",  # at its lift pose: clamp_beside may align next
        Primitive.REPOSITION,
        pose=PoseRule.LIFT,
    ),
    _op(
        "reposition_start",
        "m c g",
        "grip_of g c, holding m g, alone c, resting c, steady, reach_lift m g",
        "-steady, +rising g, -resting c, +lifted c",
        Primitive.REPOSITION,
        pose=PoseRule.LIFTING_TARGET,
    ),
    _clamp(
        "clamp_lifting",
        "g2",
        "rising g2, safe_lifting r g2",
        "-rising g2, +held_for g2 r, +chain_at g2 r, +steady",
        closes="reposition_start",
    ),
    _clamp("clamp_beside", "g2", "raised g2, safe_beside r g2"),
    _clamp("clamp_held", "g2 r0", "held_for g2 r0, safe_held r g2 r0"),
    _op(
        "grasp_held",  # a second holder for a cable held at a reposition target
        "m c g",
        "grip_of g c, free m, open g, steady, reach_grip m g, lifted c, alone c",
        "-free m, +holding m g, -alone c, +assisting m",
        Primitive.GRASP,
        Place.NEUTRAL,
    ),
    _clamp("clamp_assist", "g2 r0", "held_for g2 r0, safe_held r g2 r0", assist=True),
    _op(
        "release_held",
        "m c g r0 r1 r2",
        "grip_of g c, holding m g, alone c, steady, held_for g r0, flanks g r1 r2, "
        "clamped r1, clamped r2, safe_release g r0",
        "-holding m g, +free m, +idle c, -held_for g r0, -chain_at g r0, +resting c, -lifted c",
        Primitive.RELEASE,
    ),
    _clamp("clamp_next", "g2 r0", _NEXT_PRE, _NEXT_EFF),
    _clamp("clamp_assist_next", "g2 r0", _NEXT_PRE, _NEXT_EFF, assist=True),
    _op(
        "release_listed",  # the chain's certificate judges the release
        "m c g r0",
        "grip_of g c, holding m g, alone c, steady, chain_at g r0, safe_done g r0",
        "-holding m g, +free m, +idle c, -chain_at g r0, +resting c, -lifted c",
        Primitive.RELEASE,
    ),
)

OPERATORS: dict[str, Operator] = {op.name: op for op in _OPERATORS}
"""Operator name → :class:`Operator`, in the order the model declares them."""

OPENERS: dict[str, tuple[str, ...]] = {
    opener: tuple(op.name for op in OPERATORS.values() if op.partner == opener)
    for opener in sorted({op.partner for op in OPERATORS.values() if op.partner})
}
"""Operator that opens a set → the operators that may close it (they ``JOINS`` its set)."""


@dataclass(frozen=True, slots=True)
class Step:
    """One step of a symbolic plan: operator ``operator`` with ``args`` (parameter → id)."""

    operator: str
    args: tuple[tuple[str, str], ...]

    @classmethod
    def of(cls, operator: str, values: tuple[str, ...] | list[str]) -> Step:
        """The step of ``operator`` on ``values`` in parameter order. KeyError for an unknown
        operator, ValueError for a wrong number of values."""
        names = [n for n, _ in OPERATORS[operator].parameters]
        return cls(operator, tuple(zip(names, values, strict=True)))

    def __getitem__(self, name: str) -> str:
        return dict(self.args)[name]

    def __str__(self) -> str:
        return f"{self.operator}({', '.join(v for _, v in self.args)})"

    @property
    def values(self) -> tuple[str, ...]:
        """The ids of the arguments, in parameter order."""
        return tuple(v for _, v in self.args)

    @property
    def certificates(self) -> tuple[Certificate, ...]:
        """The certified facts this step relies on (its stream preconditions)."""
        a = dict(self.args)
        return tuple(
            Certificate.of(atom.predicate, tuple(a[x] for x in atom.args))
            for atom in OPERATORS[self.operator].certificates
        )

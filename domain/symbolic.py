"""The symbolic (task) half of the TAMP design: a unified-planning model of any problem.

Types ``cable, manipulator, grip, reference, clamp_site`` (a clamp; the type is not
named ``clamp`` so that it does not clash with the operator in UP's PDDL writer).
Fluents ``free(m)``, ``holding(m, g)``, ``idle(c)`` (nobody holds c), ``resting(c)`` /
``lifted(c)``, ``raised(g)``, ``open(g)``
(g may be grasped), ``clamped(r)`` / ``unclamped(r)``, and the set-protocol fluents
``steady``, ``pending(r)``, ``rising(g)``. Static facts ``grip_of(g, c)``, ``ref_of(r, c)``,
``clamp_of(r, k)``, ``near(g, r)`` (from ``grip_to_reference``) and the oracle's certified
facts (:mod:`domain.symbolic_facts`), one predicate per stream.

Every operator is one action set of the plan, except that ``clamp_first`` / ``reposition_start``
open a set that ``clamp_second`` / ``clamp_lifting`` close (``steady`` is false in between,
so nothing else can slip into the set). That keeps the domain pure STRIPS with typing, which
both Fast Downward and pyperplan read, while expressing the paper's two resolution macros:
aligning two references in one step, and holding a neighbour lifted while aligning.

Abstraction (see docs/symbolic-domain.md): at most one manipulator holds a cable; a held,
unlifted grip keeps the cable's shape; a lifted grip sits at the oracle's lift pose; the
geometry after a set is judged by certificates computed from the initial state plus the
certificate's premises, and the refinement loop of :mod:`tamp.refinement` refutes the ones
the validator contradicts in the plan's real context.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import unified_planning.model as upm
from unified_planning.environment import Environment

from domain.model import Problem
from domain.symbolic_facts import Certificate, graspable_grips, near_grips, neighbours

PARAMETER_TYPES: dict[str, str] = {
    "m": "manipulator",
    "m2": "manipulator",
    "c": "cable",
    "g": "grip",
    "g2": "grip",
    "r": "reference",
    "r0": "reference",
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
    "safe_lift": ("grip",),
    "safe_beside": ("reference", "grip"),
}

_CLAMP = ("m", "c", "g", "r", "k")
OPERATORS: dict[str, tuple[str, ...]] = {
    "grasp": ("m", "c", "g"),
    "release": ("m", "c", "g"),
    "clamp": _CLAMP,
    "clamp_after": (*_CLAMP, "r0"),
    "clamp_first": _CLAMP,
    "clamp_second": (*_CLAMP, "r0"),
    "reposition": ("m", "c", "g"),
    "reposition_start": ("m", "c", "g"),
    "clamp_lifting": (*_CLAMP, "g2"),
    "clamp_beside": (*_CLAMP, "g2"),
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
        if self.operator == "grasp":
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
            "clamp_lifting": lambda: Certificate("safe_beside", (a["r"], a["g2"])),
            "clamp_beside": lambda: Certificate("safe_beside", (a["r"], a["g2"])),
        }
        if self.operator in geometric:
            out.append(geometric[self.operator]())
        return tuple(out)


def candidate_certificates(problem: Problem) -> tuple[Certificate, ...]:
    """Every certificate the domain may use for ``problem``, sorted.

    Pairs, ``safe_after`` and ``safe_beside`` are generated only between a cable and its
    interlinked neighbours (``safe_after`` also within one cable): those are the cables whose
    interlinks an alignment can make taut.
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
            out.add(Certificate("safe", (r.id,)))
            for other in c.reference_points:
                if other.id != r.id:
                    out.add(Certificate("safe_after", (r.id, other.id)))
            for d_id in around:
                d = problem.cable(d_id)
                for r2 in d.reference_points:
                    out.add(Certificate("safe_pair", tuple(sorted((r.id, r2.id)))))
                    out.add(Certificate("safe_after", (r.id, r2.id)))
                for g2 in grips[d_id]:
                    out.add(Certificate("safe_beside", (r.id, g2)))
    return tuple(sorted(out))


def symbolic_environment() -> Environment:
    """A fresh unified-planning environment for one model.

    Problem ids live in their own namespace in PDDL, so a cable named ``free`` or a clamp type
    beside a ``clamp`` operator is legal; UP's name-clash check is therefore switched off here
    (in a private environment, not UP's global one), and its credits banner is silenced.
    """
    env = Environment()
    env.error_used_name = False
    env.credits_stream = None
    return env


def build_up_problem(
    problem: Problem, facts: Iterable[Certificate], env: Environment | None = None
) -> upm.Problem:
    """The unified-planning problem of ``problem`` where exactly ``facts`` are certified.

    Returns a STRIPS problem with typing (positive preconditions only), in ``env`` (a fresh
    :func:`symbolic_environment` by default). The goal is every goal reference clamped,
    every manipulator free and no action set left open.
    """
    env = env if env is not None else symbolic_environment()
    tm = env.type_manager
    t = {
        name: tm.UserType(name)
        for name in ("cable", "manipulator", "grip", "reference", "clamp_site")
    }

    def fluent(name: str, **params: str) -> upm.Fluent:
        return upm.Fluent(
            name, tm.BoolType(), environment=env, **{p: t[ty] for p, ty in params.items()}
        )

    fl = {
        "free": fluent("free", m="manipulator"),
        "holding": fluent("holding", m="manipulator", g="grip"),
        "idle": fluent("idle", c="cable"),
        "resting": fluent("resting", c="cable"),
        "lifted": fluent("lifted", c="cable"),
        "raised": fluent("raised", g="grip"),
        "open": fluent("open", g="grip"),
        "clamped": fluent("clamped", r="reference"),
        "unclamped": fluent("unclamped", r="reference"),
        "steady": fluent("steady"),
        "pending": fluent("pending", r="reference"),
        "rising": fluent("rising", g="grip"),
        "grip_of": fluent("grip_of", g="grip", c="cable"),
        "ref_of": fluent("ref_of", r="reference", c="cable"),
        "clamp_of": fluent("clamp_of", r="reference", k="clamp_site"),
        "near": fluent("near", g="grip", r="reference"),
    }
    for stream, sig in CERTIFICATE_SIGNATURES.items():
        fl[stream] = fluent(stream, **{f"x{i}": ty for i, ty in enumerate(sig)})

    up = upm.Problem(f"dlo-{problem.name}", env)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the name clashes allowed above
        _populate(up, problem, facts, fl, t, env)
    return up


def _populate(
    up: upm.Problem,
    problem: Problem,
    facts: Iterable[Certificate],
    fl: dict[str, upm.Fluent],
    t: dict[str, upm.Type],
    env: Environment,
) -> None:
    for f in fl.values():
        up.add_fluent(f, default_initial_value=False)
    objects: dict[str, upm.Object] = {}

    def add(ids: Iterable[str], kind: str) -> None:
        for i in ids:
            objects[i] = upm.Object(i, t[kind], env)
            up.add_object(objects[i])

    add((c.id for c in problem.cables), "cable")
    add((m.id for m in problem.manipulators), "manipulator")
    add((g.id for c in problem.cables for g in c.grip_points), "grip")
    add((r.id for c in problem.cables for r in c.reference_points), "reference")
    add((k.id for k in problem.clamps), "clamp_site")

    for action in _actions(fl, t, env):
        up.add_action(action)

    def init(name: str, *ids: str) -> None:
        up.set_initial_value(fl[name](*(objects[i] for i in ids)), True)

    init("steady")
    for m in problem.manipulators:
        init("free", m.id)
    for c in problem.cables:
        init("idle", c.id)
        init("resting", c.id)
        for g in c.grip_points:
            init("grip_of", g.id, c.id)
        for g_id in graspable_grips(c):
            init("open", g_id)
        for r in c.reference_points:
            init("ref_of", r.id, c.id)
            init("clamp_of", r.id, r.clamp)
            init("unclamped", r.id)
            for g_id in near_grips(problem, c, r):
                init("near", g_id, r.id)
    for cert in facts:
        init(cert.stream, *cert.args)
        if cert.stream == "safe_pair":
            init(cert.stream, *reversed(cert.args))
    for item in problem.goal:
        up.add_goal(fl["clamped"](objects[item.reference]))
    for m in problem.manipulators:
        up.add_goal(fl["free"](objects[m.id]))
    up.add_goal(fl["steady"]())


def _actions(
    fl: dict[str, upm.Fluent], t: dict[str, upm.Type], env: Environment
) -> list[upm.InstantaneousAction]:
    return [_operator(name, params, fl, t, env) for name, params in OPERATORS.items()]


def _operator(
    name: str,
    params: tuple[str, ...],
    fl: dict[str, upm.Fluent],
    t: dict[str, upm.Type],
    env: Environment,
) -> upm.InstantaneousAction:
    """The unified-planning action of operator ``name`` (see :data:`OPERATORS`)."""
    a = upm.InstantaneousAction(name, _env=env, **{q: t[PARAMETER_TYPES[q]] for q in params})
    p = {n: a.parameter(n) for n in params}

    def pre(f: str, *names: str) -> None:
        a.add_precondition(fl[f](*(p[n] for n in names)))

    def eff(f: str, value: bool, *names: str) -> None:
        a.add_effect(fl[f](*(p[n] for n in names)), value)

    pre("grip_of", "g", "c")
    if name == "grasp":
        pre("free", "m")
        pre("idle", "c")
        pre("open", "g")
        pre("steady")
        pre("reach_grip", "m", "g")
        eff("free", False, "m")
        eff("idle", False, "c")
        eff("holding", True, "m", "g")
    elif name == "release":
        pre("holding", "m", "g")
        pre("resting", "c")
        pre("steady")
        eff("holding", False, "m", "g")
        eff("free", True, "m")
        eff("idle", True, "c")
    elif name in ("reposition", "reposition_start"):
        pre("holding", "m", "g")
        pre("resting", "c")
        pre("steady")
        pre("reach_lift", "m", "g")
        if name == "reposition":
            pre("safe_lift", "g")
        else:
            eff("steady", False)
            eff("rising", True, "g")
        eff("resting", False, "c")
        eff("lifted", True, "c")
        eff("raised", True, "g")
    else:
        pre("holding", "m", "g")
        pre("ref_of", "r", "c")
        pre("near", "g", "r")
        pre("clamp_of", "r", "k")
        pre("unclamped", "r")
        pre("reach_clamp", "m", "k")
        _clamp_variant(name, pre, eff)
        eff("holding", False, "m", "g")
        eff("free", True, "m")
        eff("idle", True, "c")
        eff("resting", True, "c")
        eff("lifted", False, "c")
        eff("raised", False, "g")
        eff("open", False, "g")
        eff("unclamped", False, "r")
        eff("clamped", True, "r")
    return a


def _clamp_variant(name: str, pre: Callable[..., None], eff: Callable[..., None]) -> None:
    """The preconditions and effects that distinguish the clamp operators."""
    if name in ("clamp", "clamp_after", "clamp_first", "clamp_beside"):
        pre("steady")
    if name == "clamp":
        pre("safe", "r")
    elif name == "clamp_after":
        pre("clamped", "r0")
        pre("safe_after", "r", "r0")
    elif name == "clamp_first":
        eff("steady", False)
        eff("pending", True, "r")
    elif name == "clamp_second":
        pre("pending", "r0")
        pre("safe_pair", "r0", "r")
        eff("pending", False, "r0")
        eff("steady", True)
    elif name == "clamp_lifting":
        pre("rising", "g2")
        pre("safe_beside", "r", "g2")
        eff("rising", False, "g2")
        eff("steady", True)
    elif name == "clamp_beside":
        pre("raised", "g2")
        pre("safe_beside", "r", "g2")


def steps_of(up_plan: upm.Plan | object) -> tuple[Step, ...]:
    """The :class:`Step` s of a unified-planning sequential plan of this domain."""
    out = []
    for ai in getattr(up_plan, "actions", ()):
        name = ai.action.name
        values = [str(v.object().name) for v in ai.actual_parameters]
        out.append(Step(name, tuple(zip(OPERATORS[name], values, strict=True))))
    return tuple(out)

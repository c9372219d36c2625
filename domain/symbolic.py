"""The symbolic (task) half of the TAMP design: a unified-planning model of any problem.

Types ``cable, manipulator, grip, reference, clamp_site`` (a clamp; the type is not
named ``clamp`` so that it does not clash with the operator in UP's PDDL writer).
Fluents ``free(m)``, ``holding(m, g)``, ``idle(c)`` (nobody holds c), ``resting(c)`` /
``lifted(c)``, ``raised(g)`` (at its lift pose), ``held_for(g, r)`` (at the control-law target
of the set that aligned r), ``chain_at(g, r)`` (g's reference chain has reached r),
``alone(c)``, ``assisting(m)`` (second holder), ``open(g)``
(g may be grasped), ``clamped(r)`` / ``unclamped(r)``, and the set-protocol fluents
``steady``, ``pending(r)``, ``rising(g)``. Static facts ``grip_of(g, c)``, ``ref_of(r, c)``,
``clamp_of(r, k)``, ``near(g, r)`` (from ``grip_to_reference``), ``flanks(g, r1, r2)`` and the
oracle's certified facts (:mod:`domain.symbolic_facts`), one predicate per stream.

Every operator is one action set of the plan, except that ``clamp_first`` / ``reposition_start``
open a set that ``clamp_second`` / ``clamp_lifting`` close (``steady`` is false in between,
so nothing else can slip into the set). That keeps the domain pure STRIPS with typing, which
both Fast Downward and pyperplan read, while expressing the paper's two resolution macros:
aligning two references in one step, and holding a neighbour lifted while aligning. While
a grip is held, its reference chain (``clamp_next`` / ``clamp_assist_next``, certified by
``safe_next(g, r_prev, r)``, then ``release_listed``) aligns the paper's Algorithm-4 list in
an order in which each step is judged after the earlier ones are clamped.

Abstraction (see docs/symbolic-domain.md): at most one manipulator holds a cable (two while
it is held at a control-law target); a held, unlifted grip keeps the cable's shape; a lifted
grip sits at its lift pose or at the control-law target its certificate was judged with; the
geometry after a set is judged by certificates computed from the initial state plus the
certificate's premises, and the refinement loop of :mod:`tamp.refinement` refutes the ones
the validator contradicts in the plan's real context.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterable

import unified_planning.model as upm
from unified_planning.environment import Environment

from domain.model import Problem
from domain.symbolic_facts import Certificate
from domain.symbolic_steps import (
    CERTIFICATE_SIGNATURES,
    OPERATORS,
    PARAMETER_TYPES,
    Step,
    all_candidates,
    candidate_certificates,
    steps_of,
)
from domain.symbolic_topology import flank_refs, graspable_grips, near_grips

__all__ = [
    "CERTIFICATE_SIGNATURES",
    "OPERATORS",
    "PARAMETER_TYPES",
    "Step",
    "all_candidates",
    "build_up_problem",
    "candidate_certificates",
    "steps_of",
    "symbolic_environment",
]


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
        "held_for": fluent("held_for", g="grip", r="reference"),
        "chain_at": fluent("chain_at", g="grip", r="reference"),
        "alone": fluent("alone", c="cable"),
        "assisting": fluent("assisting", m="manipulator"),
        "flanks": fluent("flanks", g="grip", r1="reference", r2="reference"),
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
        init("alone", c.id)
        init("resting", c.id)
        for g in c.grip_points:
            init("grip_of", g.id, c.id)
        for g_id in graspable_grips(c):
            init("open", g_id)
            flanks = flank_refs(problem, c, g_id)
            if flanks is not None:
                init("flanks", g_id, *flanks)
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
        elif cert.stream == "safe_pair_after":
            init(cert.stream, cert.args[1], cert.args[0], cert.args[2])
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
    if name in ("grasp", "grasp_held"):
        pre("free", "m")
        pre("open", "g")
        pre("steady")
        pre("reach_grip", "m", "g")
        eff("free", False, "m")
        eff("holding", True, "m", "g")
        if name == "grasp":
            pre("idle", "c")
            eff("idle", False, "c")
        else:  # a second holder for a cable held at a reposition target
            pre("lifted", "c")
            pre("alone", "c")
            eff("alone", False, "c")
            eff("assisting", True, "m")
        return a
    pre("holding", "m", "g")
    if name not in ("reposition", "reposition_start"):
        eff("holding", False, "m", "g")
        eff("free", True, "m")
    if name in _ASSISTS:
        pre("assisting", "m")
        eff("assisting", False, "m")
        eff("alone", True, "c")
    else:
        pre("alone", "c")
    if name in ("release", "release_held", "release_listed"):
        pre("steady")
        eff("idle", True, "c")
        if name == "release":
            pre("resting", "c")
        elif name == "release_listed":  # the chain's certificate judges the release
            pre("chain_at", "g", "r0")
            pre("safe_done", "g", "r0")
            eff("chain_at", False, "g", "r0")
            eff("resting", True, "c")
            eff("lifted", False, "c")
        else:
            pre("held_for", "g", "r0")
            pre("flanks", "g", "r1", "r2")
            pre("clamped", "r1")
            pre("clamped", "r2")
            pre("safe_release", "g", "r0")
            eff("held_for", False, "g", "r0")
            eff("chain_at", False, "g", "r0")
            eff("resting", True, "c")
            eff("lifted", False, "c")
    elif name in ("reposition", "reposition_start"):
        pre("resting", "c")
        pre("steady")
        pre("reach_lift", "m", "g")
        if name == "reposition":
            pre("safe_lift", "g")
            eff("raised", True, "g")  # at its lift pose: clamp_beside may align next to it
        else:
            eff("steady", False)
            eff("rising", True, "g")
        eff("resting", False, "c")
        eff("lifted", True, "c")
    else:
        pre("ref_of", "r", "c")
        pre("near", "g", "r")
        pre("clamp_of", "r", "k")
        pre("unclamped", "r")
        pre("reach_clamp", "m", "k")
        _clamp_variant(name, pre, eff)
        if name not in _ASSISTS:
            eff("idle", True, "c")
            eff("resting", True, "c")
            eff("lifted", False, "c")
            eff("raised", False, "g")
        eff("open", False, "g")
        eff("unclamped", False, "r")
        eff("clamped", True, "r")
    return a


_ASSISTS = ("clamp_assist", "clamp_assist_next")
"""Clamp operators of a second holder of a held cable (the first keeps holding it)."""


def _clamp_variant(name: str, pre: Callable[..., None], eff: Callable[..., None]) -> None:
    """The preconditions and effects that distinguish the clamp operators."""
    if name not in ("clamp_second", "clamp_second_after", "clamp_lifting"):
        pre("steady")  # the operators that close an open set are the only ones without it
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
    elif name == "clamp_second_after":
        pre("pending", "r0")
        pre("clamped", "r1")
        pre("safe_pair_after", "r0", "r", "r1")
        eff("pending", False, "r0")
        eff("steady", True)
    elif name == "clamp_lifting":
        pre("rising", "g2")
        pre("safe_lifting", "r", "g2")
        eff("rising", False, "g2")
        eff("held_for", True, "g2", "r")
        eff("chain_at", True, "g2", "r")
        eff("steady", True)
    elif name in ("clamp_held", "clamp_assist"):
        pre("held_for", "g2", "r0")
        pre("safe_held", "r", "g2", "r0")
    elif name in ("clamp_next", "clamp_assist_next"):  # the next step of g2's chain
        pre("chain_at", "g2", "r0")
        pre("safe_next", "g2", "r0", "r")
        eff("chain_at", False, "g2", "r0")
        eff("chain_at", True, "g2", "r")
        eff("held_for", False, "g2", "r0")  # from now on only the chain goes on
    elif name == "clamp_beside":
        pre("raised", "g2")
        pre("safe_beside", "r", "g2")

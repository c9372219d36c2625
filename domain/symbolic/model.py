"""The unified-planning model of a problem, derived from the operator table.

Types :data:`~domain.symbolic.operators.TYPES`, one fluent per predicate of
:data:`~domain.symbolic.operators.PREDICATES` and per stream of
:data:`~domain.symbolic.streams.STREAMS` (the certified facts, static), one action per
operator of :data:`~domain.symbolic.operators.OPERATORS`. The result is pure STRIPS with
typing, which Fast Downward, pyperplan and any classical PDDL planner read.

Abstraction (see docs/symbolic-domain.md): at most one manipulator holds a cable (two while
it is held at a control-law target); a held, unlifted grip keeps the cable's shape; a lifted
grip sits at its lift pose or at the control-law target its certificate was judged with; the
geometry after a set is judged by certificates computed from the initial state plus the
certificate's premises, and the refinement loop of :mod:`tamp.symbolic.refinement` refutes
the ones the validator contradicts in the plan's real context.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable

import unified_planning.model as upm
from unified_planning.environment import Environment

from domain.model import Problem
from domain.symbolic.facts import initial_facts
from domain.symbolic.operators import OPERATORS, PREDICATES, TYPES, Operator, Step
from domain.symbolic.streams import STREAMS, Certificate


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
    t = {name: tm.UserType(name) for name in TYPES}
    signatures = {
        **{name: params for name, params in PREDICATES.items()},
        **{s.name: tuple((f"x{i}", ty) for i, ty in enumerate(s.inputs)) for s in STREAMS.values()},
    }
    fl = {
        name: upm.Fluent(name, tm.BoolType(), environment=env, **{p: t[ty] for p, ty in params})
        for name, params in signatures.items()
    }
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

    for op in OPERATORS.values():
        up.add_action(_action(op, fl, t, env))

    def init(name: str, *ids: str) -> None:
        up.set_initial_value(fl[name](*(objects[i] for i in ids)), True)

    for fact in initial_facts(problem):
        init(*fact)
    for cert in facts:
        for args in cert.orders():
            init(cert.stream, *args)
    for item in problem.goal:
        up.add_goal(fl["clamped"](objects[item.reference]))
    for m in problem.manipulators:
        up.add_goal(fl["free"](objects[m.id]))
    up.add_goal(fl["steady"]())


def _action(
    op: Operator, fl: dict[str, upm.Fluent], t: dict[str, upm.Type], env: Environment
) -> upm.InstantaneousAction:
    """The unified-planning action of ``op``: its parameters, preconditions and effects."""
    a = upm.InstantaneousAction(op.name, _env=env, **{q: t[ty] for q, ty in op.parameters})
    p = {n: a.parameter(n) for n, _ in op.parameters}
    for atom in op.preconditions:
        a.add_precondition(fl[atom.predicate](*(p[n] for n in atom.args)))
    for atom, value in op.effects:
        a.add_effect(fl[atom.predicate](*(p[n] for n in atom.args)), value)
    return a


def steps_of(up_plan: upm.Plan | object) -> tuple[Step, ...]:
    """The :class:`Step` s of a unified-planning sequential plan of this domain (no actions:
    an empty tuple). KeyError for an action that is no operator of the table."""
    return tuple(
        Step.of(ai.action.name, [str(v.object().name) for v in ai.actual_parameters])
        for ai in getattr(up_plan, "actions", ())
    )

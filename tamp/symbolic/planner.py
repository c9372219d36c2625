"""Symbolic planners on the STRIPS model of :mod:`domain.symbolic`: Fast Downward, pyperplan
and any installed unified-planning engine that reads classical PDDL.

``plan_fd`` and ``plan_pyperplan`` are registered in :data:`tamp.planner.PLANNERS`, and
``up:NAME`` resolves to :func:`up_planner` (``NAME`` one of :func:`installed_up_engines`).
Each plans the model with its engine and refines it against the geometry
(:mod:`tamp.symbolic.refinement`). Fast Downward and pyperplan ship as Python packages
(``up-fast-downward``, ``up-pyperplan``); nothing is downloaded at run time.

Every engine call runs on the model's PDDL text in a fresh interpreter
(:mod:`tamp.symbolic.engine_child`) in its own session, so its whole process group (Fast Downward's
translator and search included) is killed at the timeout or when the caller is interrupted,
and its files live in a temporary directory that is removed. The child gets
``PYTHONHASHSEED=0``: pyperplan grounds through hash-ordered sets, and so gives the same
plans in every run.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import signal
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from unified_planning.exceptions import UPException
from unified_planning.io import PDDLWriter

from domain.model import Problem
from domain.symbolic.operators import Step
from tamp.planning import Deadline, PlannerConfig, PlanResult, PlanStatus
from tamp.symbolic.refinement import Engine, RefinementOptions, SymbolicAnswer, refine

log = logging.getLogger(__name__)

ENGINES: dict[str, str] = {"fd": "fast-downward", "pyperplan": "pyperplan"}
"""dlotamp planner name → engine name of :mod:`tamp.symbolic.engine_child` (which also runs
``up:NAME``, a unified-planning engine)."""

UP_PREFIX = "up:"
"""Planner names ``up:NAME`` run the unified-planning engine ``NAME``."""

_CHILD = Path(__file__).with_name("engine_child.py")
"""Run as a script with ``python -P`` (nothing prepended to ``sys.path``): importing the
``tamp`` package would cost the child half a second of geometry imports it never uses."""


def child_engine(engine_name: str) -> Engine:
    """An :data:`tamp.symbolic.refinement.Engine` that solves a model with ``engine_name``
    ('fast-downward', 'pyperplan' or 'up:NAME') in a child process group.

    The answer is ``TIMEOUT`` when the timeout (None: none) passes, ``ERROR`` when the
    engine crashes or answers nothing; an interruption (KeyboardInterrupt) kills the engine
    and propagates.
    """

    def solve(model: Any, timeout: float | None) -> SymbolicAnswer:
        return _in_child(engine_name, model, timeout)

    return solve


def _in_child(engine_name: str, model: Any, timeout: float | None) -> SymbolicAnswer:
    try:
        writer = PDDLWriter(model)
        request = {"engine": engine_name, "domain": writer.get_domain()}
        request["problem"] = writer.get_problem()
    except Exception as exc:  # a model the writer rejects is an engine failure, not a crash
        log.warning("cannot write the model for %s: %s", engine_name, exc)
        return SymbolicAnswer(None, f"cannot write the model as PDDL: {exc}", PlanStatus.ERROR)
    with tempfile.TemporaryDirectory(prefix="dlotamp-engine-") as workdir:
        request["workdir"] = workdir
        out = run_engine_child(json.dumps(request), workdir, timeout)
    if out is None:
        why = f"{engine_name} stopped at its time limit of {timeout:.3g} s"
        return SymbolicAnswer(None, why, PlanStatus.TIMEOUT)
    try:
        answer = json.loads(out)
    except json.JSONDecodeError:
        return SymbolicAnswer(None, f"{engine_name} exited without an answer", PlanStatus.ERROR)
    if "plan" not in answer:
        status = PlanStatus(answer.get("status", PlanStatus.ERROR.value))
        return SymbolicAnswer(None, str(answer.get("reason", "no answer")), status)
    try:
        steps = tuple(
            Step.of(
                writer.get_item_named(action.lower()).name,
                [str(writer.get_item_named(v.lower()).name) for v in args],
            )
            for action, args in answer["plan"]
        )
    except (KeyError, ValueError, UPException) as exc:  # an engine that garbles names
        return SymbolicAnswer(None, f"{engine_name} answered a bad plan: {exc}", PlanStatus.ERROR)
    return SymbolicAnswer(steps)


def run_engine_child(request: str, workdir: str, timeout: float | None) -> str | None:
    """Run :mod:`tamp.symbolic.engine_child` on ``request`` (JSON) in a new session, with ``TMPDIR``
    set to ``workdir``; return what it writes on stdout, or None when ``timeout`` [s] (None:
    no limit) passes first.

    Whatever happens (the answer, the timeout, an exception such as KeyboardInterrupt), the
    child's whole process group is killed and reaped before this returns or raises.
    """
    env = {**os.environ, "PYTHONHASHSEED": "0", "TMPDIR": workdir}
    child = subprocess.Popen(
        [sys.executable, "-P", str(_CHILD)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        env=env,
        text=True,
        start_new_session=True,
    )
    try:
        out, _ = child.communicate(request, timeout=timeout)
        return out
    except subprocess.TimeoutExpired:
        return None
    finally:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(child.pid, signal.SIGKILL)
        child.wait()
        for pipe in (child.stdin, child.stdout):
            with contextlib.suppress(OSError):
                if pipe is not None:
                    pipe.close()


def plan_symbolic(
    problem: Problem,
    name: str,
    config: PlannerConfig | None = None,
    options: RefinementOptions | None = None,
    *,
    deadline: Deadline | None = None,
) -> PlanResult:
    """Plan ``problem`` with the symbolic planner ``name`` ('fd', 'pyperplan' or 'up:NAME').

    Returns a :class:`PlanResult`: a plan that passed the validator, or a failure with the
    reason and the refinement rounds in ``stats``; on success ``stats["symbolic_plan"]``
    holds its steps, ``(operator id …)`` each. ValueError for an unknown ``name`` (for
    ``up:NAME`` the message lists the installed engines).
    """
    if name.startswith(UP_PREFIX):
        engine = up_engine(name[len(UP_PREFIX) :])
    elif name in ENGINES:
        engine = ENGINES[name]
    else:
        known = ", ".join([*ENGINES, f"{UP_PREFIX}NAME"])
        raise ValueError(f"unknown symbolic planner {name!r}; known: {known}")
    cfg = config if config is not None else PlannerConfig()
    return refine(problem, child_engine(engine), name, cfg, options, deadline=deadline)


def plan_fd(
    problem: Problem, config: PlannerConfig, *, deadline: Deadline | None = None
) -> PlanResult:
    """Plan with Fast Downward (LAMA-first through UP) and geometric refinement."""
    return plan_symbolic(problem, "fd", config, deadline=deadline)


def plan_pyperplan(
    problem: Problem, config: PlannerConfig, *, deadline: Deadline | None = None
) -> PlanResult:
    """Plan with pyperplan (weighted A*, h_add, as UP runs it) and geometric refinement."""
    return plan_symbolic(problem, "pyperplan", config, deadline=deadline)


def installed_up_engines() -> tuple[str, ...]:
    """Names of the installed unified-planning engines that can plan this domain: one-shot
    planners supporting its kind (action-based, flat typing: classical STRIPS), sorted."""
    from unified_planning.model import ProblemKind
    from unified_planning.shortcuts import get_environment

    kind = ProblemKind()
    kind.set_problem_class("ACTION_BASED")
    kind.set_typing("FLAT_TYPING")
    factory = get_environment().factory
    return tuple(
        sorted(
            name
            for name in factory.engines
            if factory.engine(name).is_oneshot_planner() and factory.engine(name).supports(kind)
        )
    )


def up_engine(name: str) -> str:
    """The engine request of unified-planning engine ``name`` ('up:NAME'); ValueError listing
    the installed engines (:func:`installed_up_engines`) when ``name`` is not one of them."""
    installed = installed_up_engines()
    if name not in installed:
        raise ValueError(
            f"unknown unified-planning engine {name!r}; installed engines that read "
            f"classical PDDL: {', '.join(installed) or 'none'}"
        )
    return f"{UP_PREFIX}{name}"


@dataclass(frozen=True, slots=True)
class UpPlanner:
    """The planner ``up:NAME``: unified-planning engine ``engine`` with geometric refinement
    (a picklable planner function)."""

    engine: str

    def __call__(
        self, problem: Problem, config: PlannerConfig, *, deadline: Deadline | None = None
    ) -> PlanResult:
        return plan_symbolic(problem, f"{UP_PREFIX}{self.engine}", config, deadline=deadline)


def up_planner(engine: str) -> UpPlanner:
    """The planner of ``--planner up:ENGINE``; ValueError listing the installed engines when
    ``engine`` is not one of them."""
    up_engine(engine)
    return UpPlanner(engine)

"""Symbolic planners through unified-planning's ``OneshotPlanner``: Fast Downward, pyperplan.

``plan_fd`` and ``plan_pyperplan`` are registered in :data:`tamp.planner.PLANNERS`. Each
plans the STRIPS model of :mod:`domain.symbolic` with its engine and refines it against the
geometry (:mod:`tamp.refinement`). Both engines ship as Python packages (``up-fast-downward``,
``up-pyperplan``); nothing is downloaded at run time.

pyperplan ignores UP's timeout and grounds through hash-ordered sets, so its plans depend on
the interpreter's string-hash seed. It runs on the model's PDDL text in a fresh interpreter
(:mod:`tamp.engine_child`) started with ``PYTHONHASHSEED=0``, so it gives the same plans in
every run, and that process is killed at the timeout.
"""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
from typing import Any

from unified_planning.engines import PlanGenerationResultStatus
from unified_planning.io import PDDLWriter

from domain.model import Problem
from domain.symbolic import OPERATORS, Step, steps_of
from tamp.planner import PlannerConfig, PlanResult, PlanStatus
from tamp.refinement import Engine, RefinementOptions, SymbolicAnswer, refine

log = logging.getLogger(__name__)

ENGINES: dict[str, str] = {"fd": "fast-downward", "pyperplan": "pyperplan"}
"""dlotamp planner name → unified-planning engine name."""

_SOLVED = (
    PlanGenerationResultStatus.SOLVED_SATISFICING,
    PlanGenerationResultStatus.SOLVED_OPTIMALLY,
)


def up_engine(engine_name: str) -> Engine:
    """An :data:`tamp.refinement.Engine` that solves a model with UP engine ``engine_name``.

    Engine errors (a crash, an unsupported model) are answers with a reason, not exceptions.
    Engines that ignore UP's timeout (pyperplan) run in a forked child process that is
    terminated at the timeout.
    """

    def solve(model: Any, timeout: float) -> SymbolicAnswer:
        if engine_name in _NO_TIMEOUT:
            return _in_child(engine_name, model, timeout)
        return _solve(engine_name, model, timeout)

    return solve


_NO_TIMEOUT = frozenset({"pyperplan"})


def _solve(engine_name: str, model: Any, timeout: float | None) -> SymbolicAnswer:
    try:
        with model.environment.factory.OneshotPlanner(name=engine_name) as planner:
            result = planner.solve(model, timeout=timeout)
    except Exception as exc:  # an engine failure is a planning failure, never a crash
        log.warning("%s failed: %s", engine_name, exc)
        return SymbolicAnswer(None, f"{engine_name} failed: {exc}", PlanStatus.ERROR)
    if result.status in _SOLVED and result.plan is not None:
        return SymbolicAnswer(steps_of(result.plan))
    status = _STATUS.get(result.status, PlanStatus.ERROR)
    return SymbolicAnswer(None, result.status.name.lower().replace("_", " "), status)


_STATUS = {
    PlanGenerationResultStatus.UNSOLVABLE_PROVEN: PlanStatus.NO_PLAN,
    PlanGenerationResultStatus.UNSOLVABLE_INCOMPLETELY: PlanStatus.NO_PLAN,
    PlanGenerationResultStatus.TIMEOUT: PlanStatus.TIMEOUT,
    PlanGenerationResultStatus.MEMOUT: PlanStatus.ERROR,
    PlanGenerationResultStatus.INTERNAL_ERROR: PlanStatus.ERROR,
    PlanGenerationResultStatus.UNSUPPORTED_PROBLEM: PlanStatus.ERROR,
    PlanGenerationResultStatus.INTERMEDIATE: PlanStatus.NO_PLAN,
}
"""unified-planning's status of a failed run → ours."""


def _in_child(engine_name: str, model: Any, timeout: float) -> SymbolicAnswer:
    writer = PDDLWriter(model)
    request = {"engine": engine_name, "domain": writer.get_domain()}
    request["problem"] = writer.get_problem()
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    with subprocess.Popen(
        [sys.executable, "-m", "tamp.engine_child"],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        env=env,
        text=True,
    ) as child:
        try:
            out, _ = child.communicate(json.dumps(request), timeout=timeout)
        except subprocess.TimeoutExpired:
            child.kill()
            child.communicate()
            why = f"time limit of {timeout:.3g} s reached"
            return SymbolicAnswer(None, why, PlanStatus.TIMEOUT)
    try:
        answer = json.loads(out)
    except json.JSONDecodeError:
        return SymbolicAnswer(None, f"{engine_name} exited without an answer", PlanStatus.ERROR)
    if "plan" not in answer:
        status = PlanStatus(answer.get("status", PlanStatus.ERROR.value))
        return SymbolicAnswer(None, str(answer.get("reason", "no answer")), status)
    steps = []
    for action, args in answer["plan"]:
        name = writer.get_item_named(action).name
        values = [str(writer.get_item_named(v).name) for v in args]
        steps.append(Step(name, tuple(zip(OPERATORS[name], values, strict=True))))
    return SymbolicAnswer(tuple(steps))


def plan_symbolic(
    problem: Problem,
    name: str,
    config: PlannerConfig | None = None,
    options: RefinementOptions | None = None,
) -> PlanResult:
    """Plan ``problem`` with the symbolic planner ``name`` ('fd' or 'pyperplan').

    Returns a :class:`PlanResult`: a plan that passed the validator, or a failure with the
    reason and the refinement rounds in ``stats``. ValueError for an unknown ``name``.
    """
    if name not in ENGINES:
        raise ValueError(f"unknown symbolic planner {name!r}; known: {', '.join(ENGINES)}")
    cfg = config if config is not None else PlannerConfig()
    return refine(problem, up_engine(ENGINES[name]), name, cfg, options)


def plan_fd(problem: Problem, config: PlannerConfig) -> PlanResult:
    """Plan with Fast Downward (LAMA-first through UP) and geometric refinement."""
    return plan_symbolic(problem, "fd", config)


def plan_pyperplan(problem: Problem, config: PlannerConfig) -> PlanResult:
    """Plan with pyperplan (greedy best-first search, hFF, through UP) and refinement."""
    return plan_symbolic(problem, "pyperplan", config)

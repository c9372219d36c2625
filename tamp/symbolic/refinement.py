"""Counterexample-guided refinement: plan symbolically, certify, validate, learn, replan.

The loop of PDDLStream's focused algorithm with the plan validator as the final judge:

0. by default the oracle judges every candidate certificate first (``eager``); otherwise
   geometric facts are assumed (optimistic) until a plan uses them;
1. build the unified-planning model with every candidate certificate not yet refuted;
2. a symbolic engine returns a sequential plan, or none (→ "no plan", with the reason);
3. the oracle certifies the facts that plan relies on; a false one is refuted, go to 1;
4. the plan becomes action sets (:func:`~tamp.symbolic.action_sets.to_action_sets`) and
   :func:`validate_plan` replays it; valid → done; otherwise the certificates of the first
   failing set are refuted *in the plan's real context* (a certificate is judged from the
   initial state plus its premises, the plan may reach that step another way), go to 1.

Every round refutes at least one fact, so the loop ends; it is also bounded by
``max_rounds`` and by one :class:`~tamp.planner.Deadline` that every loop checks (candidate
generation, certification, the oracle's control law, each engine call, which gets at most
the time left). The rounds are reported in the stats, the stages (certifying, each round,
its engine search and its replay) through :func:`domain.progress.stage`.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from domain.checks import ViolationKind, state_violations
from domain.model import Problem
from domain.plan import Plan
from domain.progress import stage
from domain.symbolic.model import build_up_problem
from domain.symbolic.operators import Step
from domain.symbolic.streams import GEOMETRIC, Certificate
from domain.validate import validate_plan
from tamp.bookkeeping import run_stats
from tamp.planning import Deadline, PlannerConfig, PlanResult, PlanStatus
from tamp.symbolic.action_sets import to_action_sets
from tamp.symbolic.certify import all_candidates
from tamp.symbolic.oracle import GeometricOracle
from tamp.symbolic.rules import heuristic_oracle

log = logging.getLogger(__name__)

MAX_ROUNDS = 60
"""Default bound on refinement rounds."""


@dataclass(frozen=True, slots=True)
class SymbolicAnswer:
    """What an engine says about one model: the steps, or None with the status and why not.

    ``status`` is ``NO_PLAN`` when the engine found (or proved) no plan, ``TIMEOUT`` when its
    time ran out and ``ERROR`` when it failed; it is ``SOLVED`` exactly when steps are set.
    """

    steps: tuple[Step, ...] | None
    reason: str = ""
    status: PlanStatus = PlanStatus.NO_PLAN

    def __post_init__(self) -> None:
        if self.steps is not None and self.status is not PlanStatus.SOLVED:
            object.__setattr__(self, "status", PlanStatus.SOLVED)


Engine = Callable[[Any, float | None], SymbolicAnswer]
"""(unified-planning problem, timeout [s] or None for none) → :class:`SymbolicAnswer`."""


@dataclass(frozen=True, slots=True)
class RefinementOptions:
    """Options of the refinement loop.

    ``max_rounds``: bound on symbolic planning calls. ``eager`` (default): certify every
    candidate fact before the first round (PDDLStream's incremental algorithm, as ``dlotamp
    pddl`` does); ``eager=False`` certifies only the facts plans use (the focused algorithm:
    fewer oracle calls, but one engine call per refuted fact, far slower on problems with
    many false candidates).
    """

    max_rounds: int = MAX_ROUNDS
    eager: bool = True

    def __post_init__(self) -> None:
        if self.max_rounds < 1:
            raise ValueError(f"max_rounds must be >= 1, got {self.max_rounds}")


@dataclass
class _Run:
    """The mutable bookkeeping of one refinement run (counters for the stats).

    ``refuted``: facts excluded from the model; ``in_context``: those the validator refuted
    in a plan's real context (they stay refuted when the context phase re-admits the others);
    ``steps``: the symbolic plan of the valid plan, once there is one.
    """

    refuted: dict[Certificate, str] = field(default_factory=dict)
    in_context: set[Certificate] = field(default_factory=set)
    context_phase: bool = False
    steps: tuple[Step, ...] = ()
    trace: list[str] = field(default_factory=list)
    rounds: int = 0
    candidates: int = 0
    symbolic_s: float = 0.0
    model_s: float = 0.0
    validate_s: float = 0.0

    def refute(self, cert: Certificate, why: str) -> None:
        self.refuted[cert] = why
        self.trace.append(f"  refuted {cert}: {why}")


def refine(
    problem: Problem,
    engine: Engine,
    name: str,
    config: PlannerConfig,
    options: RefinementOptions | None = None,
    *,
    deadline: Deadline | None = None,
) -> PlanResult:
    """Plan ``problem`` with the symbolic ``engine`` and geometric refinement, until
    ``deadline`` (default: ``config.time_limit_s`` from now).

    Returns a :class:`PlanResult` whose plan passed :func:`validate_plan` (``SOLVED``), or a
    failure whose reason names what was refuted and how many rounds ran: ``TIMEOUT`` once
    the deadline has passed (checked between every two oracle calls and before
    every engine call, which gets at most the time left), ``NO_PLAN`` when the engine finds
    none or the rounds or refutable facts run out, ``INFEASIBLE`` when the initial state
    breaks a rule, ``ERROR`` when the engine fails. Never raises for planning failure.
    """
    opts = options if options is not None else RefinementOptions()
    t0 = time.perf_counter()
    deadline = config.deadline() if deadline is None else deadline
    oracle = heuristic_oracle(problem, config, deadline)
    run = _Run()
    plan, status, reason = _search(problem, engine, name, opts, deadline, oracle, run)
    stats = _stats(name, oracle, run, t0, plan)
    trace = tuple(run.trace) if config.trace else ()
    if plan is None:
        if status is PlanStatus.TIMEOUT:
            reason = f"time limit of {config.time_limit_s:g} s reached {reason}"
        if run.refuted:
            reason += f" (refuted {len(run.refuted)} facts in {run.rounds} rounds)"
        log.info("%s: no plan (%s): %s", name, status.value, reason)
        return PlanResult(None, status, reason, stats, trace)
    stats["symbolic_plan"] = [f"({' '.join((s.operator, *s.values))})" for s in run.steps]
    plan = Plan(plan.problem, plan.action_sets, dict(stats))
    return PlanResult(plan, PlanStatus.SOLVED, "", stats, trace)


_Outcome = tuple[Plan | None, PlanStatus, str]
"""(plan, status, reason) of a refinement run; a TIMEOUT reason says where it happened."""


def _search(
    problem: Problem,
    engine: Engine,
    name: str,
    opts: RefinementOptions,
    deadline: Deadline,
    oracle: GeometricOracle,
    run: _Run,
) -> _Outcome:
    """The refinement run of :func:`refine`: how it ends, its bookkeeping left in ``run``."""
    broken = state_violations(problem, oracle.initial)
    if broken:
        return None, PlanStatus.INFEASIBLE, f"the initial state breaks a rule: {broken[0].message}"
    candidates = all_candidates(problem, oracle)
    run.candidates = len(candidates)
    if deadline.expired():
        return None, PlanStatus.TIMEOUT, "while generating the candidate facts"
    # eager: judge every candidate now; focused: only the cheap (non-geometric) ones
    upfront = [c for c in candidates if opts.eager or c.stream not in GEOMETRIC]
    with stage(f"certifying {len(upfront)} facts", total=len(upfront)) as advance:
        for done, cert in enumerate(upfront):
            if deadline.expired():
                where = f"after certifying {done} of {len(upfront)} facts"
                return None, PlanStatus.TIMEOUT, where
            verdict = oracle.certify(cert)
            if not verdict.holds:
                run.refuted[cert] = verdict.reason
            advance()
    if deadline.expired():  # the last verdicts may have been cut short
        return None, PlanStatus.TIMEOUT, f"while certifying {len(upfront)} facts"
    if opts.eager:
        run.trace.append(f"eager: {len(run.refuted)} of {len(candidates)} candidates refuted")
    while True:
        if run.rounds >= opts.max_rounds:
            reason = f"no valid plan within {opts.max_rounds} refinement rounds"
            return None, PlanStatus.NO_PLAN, reason
        if deadline.expired():
            return None, PlanStatus.TIMEOUT, f"after {run.rounds} refinement rounds"
        run.rounds += 1
        with stage(f"refinement round {run.rounds}"):
            outcome = _round(problem, engine, name, deadline, oracle, candidates, run)
        if outcome is not None:
            return outcome


def _round(
    problem: Problem,
    engine: Engine,
    name: str,
    deadline: Deadline,
    oracle: GeometricOracle,
    candidates: tuple[Certificate, ...],
    run: _Run,
) -> _Outcome | None:
    """One refinement round: None to go on, or how the run ends."""
    facts = [c for c in candidates if c not in run.refuted]
    tm = time.perf_counter()
    model = build_up_problem(problem, facts)
    ts = time.perf_counter()
    # before the context phase a round gets a quarter of the time left: an engine that cannot
    # prove the optimistic model unsolvable (pyperplan) must leave time for that phase
    with stage(f"engine search ({name})"):
        answer = engine(model, deadline.timeout(1.0 if run.context_phase else 0.25))
    run.model_s += ts - tm
    run.symbolic_s += time.perf_counter() - ts
    if answer.steps is None:
        if answer.status is not PlanStatus.ERROR and _enter_context_phase(run, answer.status):
            return None
        if answer.status is PlanStatus.TIMEOUT:
            return None, PlanStatus.TIMEOUT, f"in the engine search of round {run.rounds}"
        why = f"{name} found no symbolic plan with {len(facts)} facts: {answer.reason}"
        return None, answer.status, why
    run.trace.append(f"round {run.rounds}: {len(answer.steps)} steps from {len(facts)} facts")
    if deadline.expired():
        return None, PlanStatus.TIMEOUT, f"before the plan of round {run.rounds} was checked"
    before = len(run.refuted)
    with stage("replay/validate"):
        plan, failure = _check(problem, oracle, answer.steps, run)
    if plan is not None:
        return plan, PlanStatus.SOLVED, ""
    if deadline.expired():  # the oracle's last verdicts may have been cut short
        return None, PlanStatus.TIMEOUT, f"while checking the plan of round {run.rounds}"
    if len(run.refuted) == before:
        return None, PlanStatus.NO_PLAN, f"abstraction gap, nothing left to refute: {failure}"
    return None


def _enter_context_phase(run: _Run, status: PlanStatus) -> bool:
    """Re-admit the geometric facts refuted only from the representative state (their real
    context in a plan may differ), and give the engine the whole time left from now on;
    True if that changes the next round (some fact is re-admitted, or the engine ran out of
    its share of the time)."""
    if run.context_phase:
        return False
    readmit = [c for c in run.refuted if c.stream in GEOMETRIC and c not in run.in_context]
    if not readmit and status is not PlanStatus.TIMEOUT:
        return False
    run.context_phase = True
    for cert in readmit:
        del run.refuted[cert]
    run.trace.append(
        f"context phase after {status.value} in round {run.rounds}: {len(readmit)} facts "
        "re-admitted, judged in context only"
    )
    return True


def _check(
    problem: Problem, oracle: GeometricOracle, steps: tuple[Step, ...], run: _Run
) -> tuple[Plan | None, str]:
    """Certify and validate one symbolic plan: (the plan, '') if valid, else (None, why), with
    the facts to blame refuted in ``run``."""
    used = sorted({c for s in steps for c in s.certificates})
    judged = [c for c in used if not (run.context_phase and c.stream in GEOMETRIC)]
    false = [(c, oracle.certify(c)) for c in judged]
    false = [(c, v) for c, v in false if not v.holds]
    for cert, verdict in false:
        run.refute(cert, verdict.reason)
    if false:
        return None, f"{len(false)} facts of the plan are false"
    converted = to_action_sets(steps, oracle)
    if isinstance(converted, str):
        for cert in used:
            run.refute(cert, converted)
        return None, converted
    plan = Plan(problem.name, converted.sets)
    tv = time.perf_counter()
    # a fresh Mechanics, as every other judge of a plan uses: the oracle's carries the history
    # of hundreds of replays, and shapes depend on history
    report = validate_plan(problem, plan)
    run.validate_s += time.perf_counter() - tv
    if report.valid:
        run.steps = steps
        run.trace.append(f"  valid: {len(plan.action_sets)} action sets")
        return plan, ""
    first = min(v.step for v in report.violations if v.step is not None)
    bad = [v for v in report.violations if v.step == first]
    blamed = {c for s in converted.origin[first] for c in s.certificates}
    if any(
        v.kind is not ViolationKind.REACH and v.kind is not ViolationKind.PRECONDITION for v in bad
    ):
        blamed = {c for c in blamed if c.stream in GEOMETRIC} or blamed
    why = f"set {first} of the plan: {bad[0].message}"
    if not blamed:
        # only an abstraction gap can break a set that relies on no certificate
        for s in converted.origin[first]:
            run.trace.append(f"  uncertified step {s} failed")
        blamed = {c for s in steps for c in s.certificates if c.stream in GEOMETRIC}
    for cert in sorted(blamed):
        if cert not in run.refuted:
            run.refute(cert, why)
            run.in_context.add(cert)
    return None, why


def _stats(
    name: str, oracle: GeometricOracle, run: _Run, t0: float, plan: Plan | None
) -> dict[str, Any]:
    return run_stats(
        name,
        plan,
        t0,
        oracle.mech.stats(),
        rounds=run.rounds,
        candidate_facts=run.candidates,
        refuted_facts=len(run.refuted),
        oracle_calls=oracle.calls,
        oracle_hits=oracle.hits,
        model_s=round(run.model_s, 4),
        symbolic_s=round(run.symbolic_s, 4),
        validate_s=round(run.validate_s, 4),
    )

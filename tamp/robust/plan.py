"""Robust planning: plans that hold at the corners of the uncertainty, and slack margins.

:func:`plan_robust` plans with ``planner`` so that the plan holds at the corners of
``uncertainty`` (:func:`domain.ensemble.corners`), then validates it on the whole ensemble
(:func:`tamp.robust.robust_validate`: corners and seeded samples). How the corners are
imposed depends on the planner's structure:

- ``tamp``: inside the search. Every candidate set is judged at the nominal parameters and
  then at each corner, from the corner's own state (:mod:`tamp.robust.corners`); a set
  that breaks a corner is rejected like one that breaks the nominal problem (and may be
  repaired). The search runs per interlink component as usual.
- every other planner (``heuristic``, the symbolic ones): around the planner, which has no
  step at which a set could be judged elsewhere. Generate and test: plan the nominal
  problem, then each corner problem as if it were the nominal one, then the nominal problem
  with the interlink margin raised in steps; the first plan valid at the nominal
  parameters and at every corner is taken.

``margin`` M > 0 asks for a slack of at least M m on every interlink at the nominal
parameters: the problem is planned with ``interlink_margin`` raised to M, so the planner's
own validator refuses any state with distance >= length - M (docs/format.md), and the plan
is checked by the validator at the problem's own margin.

When no plan holds, the result says so with the corner (hence the parameters) that rejected
the most sets (tamp) or that every tried plan broke (the others).
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, replace

from domain import InputError
from domain.ensemble import corners
from domain.model import Problem, Uncertainty
from domain.validate import validate_plan
from tamp.planner import Deadline, PlannerConfig, PlanResult, PlanStatus, get_planner
from tamp.robust.validate import RobustReport, robust_validate

MARGIN_STEPS = (0.25, 0.5)
"""Generate and test: the fractions of the shortest usable interlink length the margin is
raised to after the corner problems (each below every usable length)."""


@dataclass(frozen=True, slots=True)
class RobustResult:
    """What :func:`plan_robust` returns: the planner's ``result`` (its plan the robust one,
    None when none was found, its reason then saying why), the ensemble ``report`` of the
    plan (None without a plan) and ``attempts``, one line per plan tried (generate and
    test)."""

    result: PlanResult
    report: RobustReport | None
    attempts: tuple[str, ...] = ()


def with_margin(problem: Problem, margin: float) -> Problem:
    """``problem`` with ``interlink_margin`` raised to ``margin`` [m] (never lowered).

    Raises :class:`InputError` naming ``--margin`` for a margin that is negative, not
    finite, or leaves an interlink no usable length."""
    if not margin >= 0 or margin == float("inf"):
        raise InputError("--margin", "", f"must be a finite number of metres >= 0, got {margin}")
    for link in problem.interlinks:
        if margin >= link.length:
            raise InputError(
                "--margin", "", f"{margin} m leaves interlink {link.id} ({link.length} m) no length"
            )
    tol = problem.tolerances
    return replace(
        problem, tolerances=replace(tol, interlink_margin=max(tol.interlink_margin, margin))
    )


def plan_robust(
    problem: Problem,
    planner: str,
    config: PlannerConfig,
    *,
    uncertainty: Uncertainty | None,
    margin: float = 0.0,
    members: int = 16,
    seed: int = 0,
    jobs: int = 1,
) -> RobustResult:
    """Plan ``problem`` with ``planner`` robustly (see the module docstring).

    ``uncertainty`` None plans with ``margin`` only (no corners, no ensemble). Returns a
    :class:`RobustResult`; raises :class:`InputError` for a bad ``margin`` and ValueError
    for an unknown planner.
    """
    planned = with_margin(problem, margin)
    get_planner(planner)  # an unknown name: ValueError before any work
    if uncertainty is None:
        result = _run(planned, planner, config, config.deadline())
        return RobustResult(_checked(problem, result), None)
    t0 = time.perf_counter()
    impossible = _corner_initial(problem, uncertainty)
    if impossible:
        reason = f"no robust plan: {impossible}"
        return RobustResult(PlanResult(None, PlanStatus.NO_PLAN, reason), None)
    if planner == "tamp":
        result = _robust_tamp(planned, config, uncertainty)
        attempts: tuple[str, ...] = ()
    else:
        result, attempts = _generate_and_test(problem, planned, planner, config, uncertainty)
    result = _checked(problem, result)
    if result.plan is None:
        return RobustResult(result, None, attempts)
    report = robust_validate(
        problem, result.plan, uncertainty=uncertainty, members=members, seed=seed, jobs=jobs
    )
    stats = {
        **result.stats,
        "robust_time_s": round(time.perf_counter() - t0, 3),
        "robust_share": report.share,
    }
    return RobustResult(replace(result, stats=stats), report, attempts)


def _run(problem: Problem, planner: str, config: PlannerConfig, deadline: Deadline) -> PlanResult:
    from tamp.planner import plan

    return plan(problem, planner=planner, config=config, deadline=deadline)


def _checked(problem: Problem, result: PlanResult) -> PlanResult:
    """``result`` unless its plan fails the validator at ``problem``'s own tolerances."""
    if result.plan is None or validate_plan(problem, result.plan).valid:
        return result
    reason = "the plan fails the validator at the problem's own tolerances"
    return PlanResult(None, PlanStatus.ERROR, reason, result.stats, result.trace)


def _corner_initial(problem: Problem, uncertainty: Uncertainty) -> str:
    """Why some corner's initial state already breaks a rule, or ''."""
    from tamp.robust.corners import CornerJudge

    broken = CornerJudge(problem, uncertainty, 0).initial_violations()
    return "; ".join(v.message for v in broken[:3])


def _robust_tamp(problem: Problem, config: PlannerConfig, uncertainty: Uncertainty) -> PlanResult:
    from tamp.decompose import plan_by_components
    from tamp.search import plan_tamp
    from tamp.search.options import SearchOptions

    options = SearchOptions(robust=uncertainty)

    def robust_tamp(
        problem: Problem, config: PlannerConfig, *, deadline: Deadline | None = None
    ) -> PlanResult:
        return plan_tamp(problem, config, options, deadline=deadline)

    deadline = config.deadline()
    result = (
        plan_by_components(problem, robust_tamp, config, deadline)
        if config.decompose
        else robust_tamp(problem, config, deadline=deadline)
    )
    if result.status is PlanStatus.NO_PLAN:
        rejected = result.stats.get("corner_rejections") or {}
        if rejected:
            name, n = Counter(rejected).most_common(1)[0]
            reason = (
                f"no robust plan within the strategy set: the {name} rejects {n} candidate "
                f"sets (of {sum(rejected.values())} corner rejections); {result.reason}"
            )
            return replace(result, reason=reason)
    return result


def _generate_and_test(
    problem: Problem,
    planned: Problem,
    planner: str,
    config: PlannerConfig,
    uncertainty: Uncertainty,
) -> tuple[PlanResult, tuple[str, ...]]:
    """The first plan of the nominal, corner and raised-margin problems that holds at the
    nominal parameters and every corner; the attempts as text."""
    deadline = config.deadline()
    corner_members = corners(planned, uncertainty)
    shortest = min(
        (link.length - planned.tolerances.interlink_margin for link in planned.interlinks),
        default=0.0,
    )
    tries = [("nominal", planned)]
    tries += [(m.name, m.problem) for m in corner_members]
    base = planned.tolerances.interlink_margin
    tries += [
        (f"margin {base + f * shortest:.3f} m", with_margin(planned, base + f * shortest))
        for f in MARGIN_STEPS
        if shortest > 0
    ]
    attempts = []
    broke: Counter[str] = Counter()
    last: PlanResult | None = None
    for name, candidate in tries:
        left = deadline.remaining()
        if left <= 0:
            break
        result = _run(candidate, planner, config, deadline)
        last = result
        if result.plan is None:
            attempts.append(f"{name}: {result.status.value}")
            continue
        if not validate_plan(planned, result.plan).valid:
            attempts.append(f"{name}: plan invalid at the nominal parameters")
            continue
        report = robust_validate(problem, result.plan, uncertainty=uncertainty, members=0)
        if report.robust:
            attempts.append(f"{name}: holds at every corner")
            return result, tuple(attempts)
        failing = sorted({f.member for f in report.failures})
        broke.update(failing)
        attempts.append(f"{name}: breaks at {', '.join(failing)}")
    stats = {} if last is None else last.stats
    if deadline.expired():
        reason = f"time limit reached before a plan held at every corner ({'; '.join(attempts)})"
        return PlanResult(None, PlanStatus.TIMEOUT, reason, stats), tuple(attempts)
    cause = ""
    if broke:
        name, n = broke.most_common(1)[0]
        cause = f": {n} of the plans tried break at the {name}"
    reason = f"no robust plan within the strategy set{cause} ({'; '.join(attempts)})"
    return PlanResult(None, PlanStatus.NO_PLAN, reason, stats), tuple(attempts)

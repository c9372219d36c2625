"""``--robust`` of ``dlotamp validate``, ``plan`` and ``bench``: the arguments and the text."""

from __future__ import annotations

import argparse
import os
from collections.abc import Callable

from domain.ensemble import default_uncertainty
from domain.model import Problem, Uncertainty
from tamp.planning import PlannerConfig, PlanResult
from tamp.robust.validate import RobustReport


def robust_flags(
    p: argparse.ArgumentParser, count: Callable[[str], int], *, seed: bool = True
) -> None:
    """``--robust``, ``--members K``, ``--jobs N`` (and ``--seed S`` unless the command has
    one already) on ``p``; ``count`` is the type of a non-negative integer."""
    p.add_argument(
        "--robust",
        action="store_true",
        help="replay on an ensemble drawn from the problem's uncertainty block (default "
        "EI +-20%%, w +-5%%): the corners of the global scalings plus K seeded samples",
    )
    p.add_argument(
        "--members",
        type=count,
        default=16,
        metavar="K",
        help="seeded samples of the ensemble beside its corners (default 16)",
    )
    if seed:
        p.add_argument("--seed", type=int, default=0, help="seed of the samples (default 0)")
    p.add_argument(
        "--robust-jobs",
        type=count,
        default=min(os.cpu_count() or 1, 8),
        metavar="N",
        help="processes the members replay in (default: the cores, at most 8; 1: here)",
    )


def uncertainty_of(problem: Problem) -> tuple[Uncertainty, bool]:
    """The problem's uncertainty block, or the default one; True when it is the default."""
    if problem.uncertainty is not None:
        return problem.uncertainty, False
    return default_uncertainty(), True


def describe_uncertainty(u: Uncertainty) -> str:
    """'EI +-20%, w +-5%, interlinks +-0.01 m' (the non-zero tolerances)."""
    parts = []
    for name, short in (
        ("bending_stiffness", "EI"),
        ("torsional_stiffness", "GJ"),
        ("weight", "w"),
    ):
        value = getattr(u.cables, name)
        if value:
            parts.append(f"{short} +-{100 * value:g}%")
    if u.per_cable:
        parts.append(f"{len(u.per_cable)} cables their own")
    for name, short in (
        ("interlink_length", "interlinks"),
        ("clamp_position", "clamps"),
        ("grip_position", "grips"),
    ):
        value = getattr(u, name)
        if value:
            parts.append(f"{short} +-{value:g} m")
    return ", ".join(parts) or "nothing uncertain"


def robust_lines(report: RobustReport) -> list[str]:
    """The text of a robust validation: the share, the worst slack per set, the failures."""
    n = len(report.members)
    verdict = "ROBUST" if report.robust else "NOT robust"
    worst = report.worst_slack
    lines = [
        f"robust validation: {verdict}: valid on {report.valid} of {n} members "
        f"({100 * report.share:.0f}%), nominal {'valid' if report.nominal_valid else 'INVALID'}"
        + ("" if worst is None else f"; worst slack {worst:.3f} m"),
        f"  {report.stats.get('time_s', 0):.2f} s, {report.stats.get('jobs', 1)} processes",
        "  worst slack per set over the ensemble:",
    ]
    for w in report.worst:
        where = "initial" if w.step < 0 else f"set {w.step}"
        text = "no interlinks" if w.slack is None else f"{w.slack:.3f} m ({w.interlink})"
        lines.append(f"    {where}: {text} on {w.member}")
    for f in report.failures:
        where = {None: "end of plan", -1: "initial state"}.get(f.step, f"set {f.step}")
        lines.append(f"  {where} fails on {f.member} because of {f.cause}: {f.violation.message}")
    return lines


def plan_robustly(
    args: argparse.Namespace, problem: Problem, config: PlannerConfig
) -> tuple[PlanResult, RobustReport | None]:
    """``plan --robust`` / ``--margin M``: :func:`tamp.robust.plan.plan_robust`; the
    attempts of generate and test go to the trace."""
    from tamp.cli.output import info
    from tamp.robust.plan import plan_robust

    u: Uncertainty | None = None
    if args.robust:
        u, default = uncertainty_of(problem)
        info(
            args,
            f"robust planning: {describe_uncertainty(u)}"
            + (" (no uncertainty block: the default)" if default else ""),
        )
    out = plan_robust(
        problem,
        args.planner,
        config,
        uncertainty=u,
        margin=args.margin,
        members=args.members,
        seed=args.seed,
        jobs=args.robust_jobs,
    )
    result = out.result
    if out.attempts and config.trace:
        result = PlanResult(
            result.plan,
            result.status,
            result.reason,
            result.stats,
            (*result.trace, *(f"robust attempt {a}" for a in out.attempts)),
        )
    return result, out.report


def margin_metres(text: str) -> float:
    """argparse type of --margin: metres, finite and >= 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (value >= 0 and value != float("inf")):
        raise argparse.ArgumentTypeError(f"must be a finite number of metres >= 0, got {text}")
    return value

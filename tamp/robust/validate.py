"""Robust validation: a plan replayed on an ensemble of perturbed problems.

:func:`robust_validate` replays a plan on the nominal problem and on every member of
:func:`domain.ensemble.ensemble` (the corners of the global scalings, then K seeded
samples) and reports the share of members on which it is valid, the worst interlink
slack of every set over the ensemble, and, for every set some member fails, the first
such member (corners first) and the parameter that fails it: the one whose perturbation
alone, every other parameter nominal, still breaks that set (found by replaying the member
once per parameter it changes), or the combination when none alone does.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Any

from domain.checks import Violation
from domain.ensemble import SHORT, Draw, Member, MemberKind, ensemble
from domain.model import Problem, Uncertainty
from domain.plan import Plan
from tamp.robust.replay import MemberResult, member_pool, replay_all, replay_member


@dataclass(frozen=True, slots=True)
class WorstSlack:
    """The smallest interlink slack [m] of set ``step`` (−1 initial) over the ensemble, the
    interlink and the member it belongs to; ``slack`` None without interlinks."""

    step: int
    slack: float | None
    interlink: str | None
    member: str


@dataclass(frozen=True, slots=True)
class Failure:
    """Set ``step`` (−1 initial, None the end of the plan) breaks on ``member``: its first
    violation there, and ``parameters`` — the parameters (docs/format.md names) that break
    it alone; empty when only their combination does."""

    step: int | None
    member: str
    violation: Violation
    parameters: tuple[str, ...]

    @property
    def cause(self) -> str:
        if not self.parameters:
            return "the combination of its parameters"
        return " and ".join(f"{SHORT[p]} ({p})" for p in self.parameters)


@dataclass(frozen=True, slots=True)
class RobustReport:
    """What :func:`robust_validate` found (pickles).

    ``nominal_valid``: the plan's verdict at the nominal parameters. ``members``: the
    member names in ensemble order, ``valid``: how many of them the plan is valid on,
    ``share`` = valid / members (1.0 without members). ``worst``: one
    :class:`WorstSlack` per state (initial, then after each set). ``failures``: one
    :class:`Failure` per failing set, in set order. ``stats``: times [s] and counts.
    """

    nominal_valid: bool
    members: tuple[str, ...]
    valid: int
    worst: tuple[WorstSlack, ...]
    failures: tuple[Failure, ...]
    stats: dict[str, Any] = field(default_factory=dict)

    @property
    def share(self) -> float:
        return self.valid / len(self.members) if self.members else 1.0

    @property
    def robust(self) -> bool:
        """True when the plan is valid at the nominal parameters and on every member."""
        return self.nominal_valid and self.valid == len(self.members)

    @property
    def worst_slack(self) -> float | None:
        """The smallest slack [m] over every set and member; None without interlinks."""
        values = [w.slack for w in self.worst if w.slack is not None]
        return min(values) if values else None

    def to_data(self) -> dict[str, Any]:
        return {
            "robust": self.robust,
            "nominal_valid": self.nominal_valid,
            "members": list(self.members),
            "valid_members": self.valid,
            "share": self.share,
            "worst_slack": self.worst_slack,
            "worst": [
                {"step": w.step, "slack": w.slack, "interlink": w.interlink, "member": w.member}
                for w in self.worst
            ],
            "failures": [
                {
                    "step": f.step,
                    "member": f.member,
                    "parameters": list(f.parameters),
                    "violation": f.violation.to_data(),
                }
                for f in self.failures
            ],
            "stats": self.stats,
        }


POOL_WORTH_S = 4.0
"""Seconds of replays per worker below which the members replay in this process: starting
a worker (a spawned interpreter importing numpy, scipy and CasADi) costs about that."""

MAX_ATTRIBUTED = 8
"""Most failing members traced to a parameter (each costs one replay per parameter)."""


def robust_validate(
    problem: Problem,
    plan: Plan,
    *,
    uncertainty: Uncertainty | None = None,
    members: int = 16,
    seed: int = 0,
    jobs: int = 1,
    motion_samples: int = 0,
) -> RobustReport:
    """Replay ``plan`` on ``problem`` and on its ensemble (:func:`domain.ensemble.ensemble`
    of ``uncertainty``, default the problem's block or the default one, with ``members``
    samples drawn from ``seed``) in ``jobs`` processes (in this one when the nominal replay
    says the members' replays would take less than :data:`POOL_WORTH_S` per worker; the
    ``jobs`` stat says what was used); see the module docstring.

    The plan must name the problem's ids (:func:`domain.validate.check_plan_ids` raises
    InputError otherwise, as for :func:`~domain.validate.validate_plan`). ValueError for
    ``members`` < 0 or ``jobs`` < 1.
    """
    from domain.validate import check_plan_ids

    check_plan_ids(problem, plan)
    t0 = time.perf_counter()
    crowd = ensemble(problem, uncertainty, members, seed)
    nominal = Member("nominal", MemberKind.NOMINAL, Draw(), problem)
    nominal_result = replay_member((nominal, plan, motion_samples))
    # worker processes pay off only when the replays outweigh starting them
    if jobs < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs}")
    if nominal_result.time_s * len(crowd) < POOL_WORTH_S * min(jobs, len(crowd)):
        jobs = 1
    with contextlib.ExitStack() as stack:
        pool = stack.enter_context(member_pool(min(jobs, len(crowd)))) if jobs > 1 else None
        member_results = replay_all(crowd, plan, pool=pool, motion_samples=motion_samples)
        t_replay = time.perf_counter() - t0
        failures = _failures(problem, plan, crowd, member_results, pool, motion_samples)
    stats = {
        "members": len(crowd),
        "jobs": jobs,
        "seed": seed,
        "replay_s": round(t_replay, 3),
        "attribution_s": round(time.perf_counter() - t0 - t_replay, 3),
        "time_s": round(time.perf_counter() - t0, 3),
        "nominal_replay_s": nominal_result.time_s,
        "member_replay_s": [r.time_s for r in member_results],
    }
    return RobustReport(
        nominal_result.valid,
        tuple(m.name for m in crowd),
        sum(r.valid for r in member_results),
        _worst(member_results or [nominal_result]),
        failures,
        stats,
    )


def _worst(results: Sequence[MemberResult]) -> tuple[WorstSlack, ...]:
    out = []
    for j in range(len(results[0].margins)):
        entries = [(r.margins[j], r.member) for r in results]
        with_slack = [(m, name) for m, name in entries if m.slack is not None]
        if not with_slack:
            out.append(WorstSlack(entries[0][0].step, None, None, entries[0][1]))
            continue
        m, name = min(with_slack, key=lambda e: e[0].slack or 0.0)
        out.append(WorstSlack(m.step, m.slack, m.interlink, name))
    return tuple(out)


def _failures(
    problem: Problem,
    plan: Plan,
    crowd: Sequence[Member],
    results: Sequence[MemberResult],
    pool: Executor | None,
    motion_samples: int,
) -> tuple[Failure, ...]:
    """One :class:`Failure` per failing step: its first failing member, traced."""
    first: dict[int | None, tuple[Member, Violation]] = {}
    for member, result in zip(crowd, results, strict=True):
        for v in result.violations:
            first.setdefault(v.step, (member, v))
    chosen = list(dict.fromkeys(m.name for m, _ in first.values()))[:MAX_ATTRIBUTED]
    by_name = {m.name: m for m in crowd}
    probes = [
        (name, p, by_name[name].only(p, problem))
        for name in chosen
        for p in by_name[name].draw.changed()
    ]
    probe_results = replay_all(
        [m for _, _, m in probes], plan, pool=pool, motion_samples=motion_samples
    )
    breaks: dict[tuple[str, str], tuple[int | None, ...]] = {
        (name, p): r.failing_steps() for (name, p, _), r in zip(probes, probe_results, strict=True)
    }
    out = []
    for step in sorted(first, key=lambda s: (s is None, s if s is not None else 0)):
        member, v = first[step]
        params = tuple(p for p in member.draw.changed() if step in breaks.get((member.name, p), ()))
        out.append(Failure(step, member.name, v, params))
    return tuple(out)

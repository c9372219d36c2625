"""The run context every planner shares (tamp.bookkeeping): typed counters, the trace, the
clock, and one way of assembling the stats."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import pytest

from domain.problem_io import load_problem
from tamp.bookkeeping import Counts, RunContext
from tamp.heuristic.memory import Context, HeuristicCounts
from tamp.planner import Deadline, PlannerConfig, plan
from tamp.search.context import SearchCounts

TWO = Path(__file__).parents[1] / "problems" / "two_cables.yaml"


@dataclass
class _Counts(Counts):
    b: int = 0
    a: int = 0
    later_ms: int | None = None


def test_counts_become_stats_in_declaration_order_without_the_missing_ones() -> None:
    counts = _Counts(b=2)
    assert list(counts.as_stats().items()) == [("b", 2), ("a", 0)]
    counts.later_ms = 7
    assert counts.as_stats()["later_ms"] == 7


def test_the_context_traces_indented_and_asks_its_deadline() -> None:
    prob = load_problem(TWO)
    ctx = RunContext(prob, PlannerConfig(trace=True), Deadline(-math.inf), _Counts())
    ctx.note("top")
    ctx.depth = 2
    ctx.note("deep")
    assert ctx.trace == ["top", "    deep"]
    assert ctx.out_of_time() and ctx.time_left() == math.inf or ctx.time_left() < 0
    quiet = RunContext(prob, PlannerConfig(), Deadline.never(), _Counts())
    quiet.note("not kept")
    assert quiet.trace == [] and not quiet.out_of_time() and quiet.time_left() == math.inf


def test_the_heuristic_context_is_a_run_context() -> None:
    ctx = Context.create(load_problem(TWO), PlannerConfig(time_limit_s=5))
    assert isinstance(ctx, RunContext) and isinstance(ctx.counters, HeuristicCounts)
    assert ctx.time_left() <= 5
    assert ctx.time_reason() == "time limit of 5 s reached"


@pytest.mark.parametrize(
    ("planner", "counts"), [("heuristic", HeuristicCounts), ("tamp", SearchCounts)]
)
def test_every_planner_reports_the_same_head_and_all_its_counters(
    planner: str, counts: type[Counts]
) -> None:
    result = plan(load_problem(TWO), planner, PlannerConfig(time_limit_s=120, decompose=False))
    assert result.plan is not None
    stats = result.stats
    assert list(stats)[:4] == ["planner", "time_s", "action_sets", "actions"]
    assert stats["planner"] == planner and stats["action_sets"] == len(result.plan.action_sets)
    assert "shape_solves" in stats and "shape_memo_hits" in stats
    assert "success" not in stats and "cache_hits" not in stats  # the status; shape_memo_hits
    declared = [n for n, v in counts().as_stats().items()]
    assert set(declared) <= set(stats)

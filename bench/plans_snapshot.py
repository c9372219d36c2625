"""Every plan of every planner on every shipped problem and suite, as data to compare
(issue 22: a refactor must leave them all unchanged).

Run: ``.venv/bin/python bench/plans_snapshot.py -o OUT.json`` (a snapshot), then after the
change ``.venv/bin/python bench/plans_snapshot.py -o NEW.json --compare OUT.json``: it
prints one line per (problem, planner) whose status, answer, sets or actions differ and
exits 1 when any does, 0 when none does.

What is recorded, per problem file and planner: the status, the answer kind, and the plan
as text (one line per action set, its actions in order; positions rounded to 0.1 mm, the
resolution of the plan files). To be the same on every run, no planner may stop on a
clock: the heuristic and tamp run without a time limit (the heuristic's strategies are
finite; tamp's searches are capped at ``--expansions`` expanded nodes per pass, with no
patience limit), and the symbolic planners (``--symbolic``: fd and pyperplan, on the
problems of ``problems/`` only) with ``--symbolic-limit`` seconds (default 300: pyperplan
takes about 50 s on three_cables, and at 60 s a loaded machine made it time out once),
their rows marked ``timeout`` compared on the status alone.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from domain.model import Problem
from domain.plan import Action, Plan, action_to_data
from tamp import Deadline, PlannerConfig, PlanResult, plan
from tamp.decompose import plan_by_components
from tamp.search import SearchOptions, plan_tamp
from tamp.suite.files import load_suites, suite_files

ROOT = Path(__file__).parents[1]
SUITES = sorted((ROOT / "problems" / "suites").iterdir())
SYMBOLIC = ("fd", "pyperplan")


def action_text(a: Action) -> str:
    """The plan-file form of ``a`` (``domain.plan.action_to_data``) on one line: the tag,
    the ids, and a pose's numbers to 0.1 mm (position, tangent, roll)."""
    data = action_to_data(a)
    pose = data.pop("pose", None)
    words = [str(v) for v in data.values()]
    if pose is not None:
        nums = [*pose["position"], *pose["tangent"], pose["roll"]]
        words += [f"{x:.4f}" for x in nums]
    return " ".join(words)


def plan_text(p: Plan | None) -> list[str]:
    if p is None:
        return []
    return ["; ".join(action_text(a) for a in s) for s in p.action_sets]


def record(result: PlanResult) -> dict[str, Any]:
    return {
        "status": result.status.value,
        "answer": result.answer.value,
        "plan": plan_text(result.plan),
    }


def run_all(
    expansions: int, symbolic: bool, symbolic_limit: float, only: str | None
) -> dict[str, dict[str, Any]]:
    options = SearchOptions(max_expansions=expansions, patience=1e9)

    def tamp(
        problem: Problem, config: PlannerConfig, *, deadline: Deadline | None = None
    ) -> PlanResult:
        return plan_tamp(problem, config, options, deadline=deadline)

    files = suite_files([ROOT / "problems", *SUITES])
    out: dict[str, dict[str, Any]] = {}
    for path, problem in zip(files, load_suites(files), strict=True):
        name = str(path.relative_to(ROOT))
        if only and only not in name:
            continue
        none = PlannerConfig(time_limit_s=float("inf"))
        rows: dict[str, Any] = {}
        t0 = time.perf_counter()
        rows["heuristic"] = record(plan(problem, "heuristic", none))
        rows["tamp"] = record(plan_by_components(problem, tamp, none))
        if symbolic and path.parent == ROOT / "problems":
            for planner in SYMBOLIC:
                config = replace(none, time_limit_s=symbolic_limit)
                rows[planner] = record(plan(problem, planner, config))
        out[name] = rows
        took = time.perf_counter() - t0
        summary = ", ".join(f"{k} {v['status']} {len(v['plan'])}" for k, v in rows.items())
        print(f"{name}: {summary} ({took:.1f} s)", file=sys.stderr, flush=True)
    return out


def differences(old: dict[str, Any], new: dict[str, Any]) -> list[str]:
    lines = []
    for name in sorted(old.keys() | new.keys()):
        a, b = old.get(name, {}), new.get(name, {})
        for planner in sorted(a.keys() | b.keys()):
            x, y = a.get(planner), b.get(planner)
            if x is None or y is None:
                lines.append(f"{name} {planner}: only in {'new' if x is None else 'old'}")
            elif "timeout" in (x["status"], y["status"]) and planner in SYMBOLIC:
                if x["status"] != y["status"]:
                    lines.append(f"{name} {planner}: {x['status']} -> {y['status']}")
            elif x != y:
                what = [k for k in ("status", "answer") if x[k] != y[k]]
                sets = f"{len(x['plan'])} -> {len(y['plan'])} sets"
                lines.append(f"{name} {planner}: {', '.join(what) or 'plan'} differs ({sets})")
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", type=Path, required=True)
    parser.add_argument("--compare", type=Path)
    parser.add_argument("--expansions", type=int, default=60)
    parser.add_argument("--symbolic", action="store_true")
    parser.add_argument("--symbolic-limit", type=float, default=300.0)
    parser.add_argument("--only", help="only problem files whose path contains this")
    args = parser.parse_args()
    snapshot = run_all(args.expansions, args.symbolic, args.symbolic_limit, args.only)
    args.output.write_text(json.dumps(snapshot, indent=1, sort_keys=True) + "\n")
    if args.compare is None:
        return 0
    diffs = differences(json.loads(args.compare.read_text()), snapshot)
    for line in diffs:
        print(line)
    print(f"{len(diffs)} differences over {len(snapshot)} problem files")
    return 1 if diffs else 0


if __name__ == "__main__":
    raise SystemExit(main())

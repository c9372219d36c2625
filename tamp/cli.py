"""The command line of SPEC §5. Only this module prints.

Exit codes: 0 success, 1 negative answer (plan invalid, no plan found), 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NoReturn

from domain import InputError, load_plan, load_problem, validate_plan
from domain.initial import check_initial_state
from domain.model import Problem
from domain.state import interlink_status
from tamp.planner import PLANNERS

EXIT_OK, EXIT_NEGATIVE, EXIT_BAD_INPUT = 0, 1, 2


def _positive_seconds(text: str) -> float:
    """argparse type of --time-limit: a finite number of seconds > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a finite number of seconds > 0, got {text}")
    return value


def _count(text: str) -> int:
    """argparse type of --motion-samples: an integer >= 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit code 2 (SPEC §5)."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def cmd_check(args: argparse.Namespace) -> int:
    """Load, validate and summarise a problem, with the initial geometry checks."""
    problem = load_problem(args.problem, geometry=False)
    print(summary(problem))
    state = check_initial_state(problem)
    print("initial state: every segment slack, every interlink slack")
    for st in interlink_status(problem, state.shapes):
        print(
            f"  {st.id}: distance {st.distance:.3f} m < limit {st.limit:.3f} m "
            f"(slack {st.limit - st.distance:.3f} m)"
        )
    return EXIT_OK


def summary(problem: Problem) -> str:
    """A readable summary of ``problem``: cables, manipulators, clamps, interlinks, goal."""
    lines = [
        f"problem {problem.name} ({problem.source})",
        f"  {len(problem.cables)} cables, {len(problem.manipulators)} manipulators, "
        f"{len(problem.clamps)} clamps, {len(problem.interlinks)} interlinks, "
        f"{len(problem.goal)} goal references",
    ]
    lines.append("cables:")
    for c in problem.cables:
        lines.append(
            f"  {c.id}: L={c.length:g} m, EI={c.bending_stiffness:g} N·m², "
            f"GJ={c.torsional_stiffness:g} N·m², w={c.weight:g} N/m; "
            f"{len(c.grip_points)} grips, {len(c.reference_points)} refs, "
            f"{len(c.supports)} supports"
        )
    lines.append("manipulators:")
    for m in problem.manipulators:
        reach = "unlimited reach" if m.reach is None else f"reach {m.reach.radius:g} m"
        lines.append(f"  {m.id}: at {[round(float(x), 3) for x in m.pose.position]}, {reach}")
    if problem.interlinks:
        lines.append("interlinks:")
    for link in problem.interlinks:
        a, b = link.ends
        lines.append(
            f"  {link.id}: {a.cable}@{a.s:g} -- {b.cable}@{b.s:g}, length {link.length:g} m"
        )
    return "\n".join(lines)


def cmd_validate(args: argparse.Namespace) -> int:
    """Validate a plan; print the report (or JSON with --json)."""
    problem = load_problem(args.problem)
    plan = load_plan(args.plan)
    report = validate_plan(problem, plan, motion_samples=args.motion_samples, source=args.plan)
    if args.json:
        print(json.dumps(report.to_data(), indent=1))
    else:
        verdict = "valid" if report.valid else f"INVALID ({len(report.violations)} violations)"
        print(f"plan {args.plan} for {problem.name}: {verdict}")
        print(
            f"  {report.stats['action_sets']} action sets, {report.stats['actions']} actions, "
            f"{report.stats['shape_solves']} shape solves, {report.stats['time_s']:.3f} s"
        )
        for v in report.violations:
            print(f"  {v}")
    return EXIT_OK if report.valid else EXIT_NEGATIVE


def cmd_plan(args: argparse.Namespace) -> int:
    """Plan, validate the plan, print a summary, write the plan file."""
    from domain import save_plan
    from tamp.planner import PlannerConfig, plan

    problem = load_problem(args.problem)
    config = PlannerConfig(time_limit_s=args.time_limit, seed=args.seed, trace=args.trace)
    print(
        f"planning {problem.name} with {args.planner} (time limit {args.time_limit:g} s) ...",
        file=sys.stderr,
    )
    result = plan(problem, planner=args.planner, config=config)
    if args.trace:
        for line in result.trace:
            print(f"  | {line}")
    stats = ", ".join(f"{k}={v}" for k, v in result.stats.items() if not isinstance(v, dict))
    if result.plan is None:
        print(f"no plan found for {problem.name}: {result.reason}")
        print(f"  {stats}")
        return EXIT_NEGATIVE
    report = validate_plan(problem, result.plan)
    out = Path(args.output) if args.output else Path("out") / f"{Path(args.problem).stem}.plan.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    save_plan(result.plan, out)
    verdict = "valid" if report.valid else f"INVALID ({len(report.violations)} violations)"
    print(
        f"plan for {problem.name}: {len(result.plan.action_sets)} action sets, "
        f"{result.plan.n_actions} actions; validator: {verdict}; written to {out}"
    )
    print(f"  {stats}")
    for v in report.violations:
        print(f"  {v}")
    return EXIT_OK if report.valid else EXIT_NEGATIVE


def cmd_render(args: argparse.Namespace) -> int:
    """Render the initial state, a plan's final state / step, or a plan's animation."""
    from domain.render import render

    # a problem whose initial state is infeasible can still be drawn (its taut link in red)
    problem = load_problem(args.problem, geometry=False)
    plan = load_plan(args.plan) if args.plan else None
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    written = render(problem, plan, out, args.step, source=args.plan or "<plan>")
    for path in written:
        print(f"wrote {path}")
    return EXIT_OK


def cmd_pddl(args: argparse.Namespace) -> int:
    """Write the symbolic domain and problem as PDDL."""
    from domain.pddl import write_pddl
    from tamp.planner import PlannerConfig
    from tamp.symbolic_reposition import heuristic_oracle

    problem = load_problem(args.problem)
    # the oracle of --planner fd, so the files hold the facts (chains, targets) FD needs
    oracle = heuristic_oracle(problem, PlannerConfig())
    print(f"certifying the geometric facts of {problem.name} ...", file=sys.stderr)
    for path in write_pddl(problem, Path(args.output), oracle=oracle):
        print(f"wrote {path}")
    return EXIT_OK


def cmd_bench(args: argparse.Namespace) -> int:
    """Run planners over suites; print a table; optionally write the rows as JSON."""
    from tamp.planner import PlannerConfig
    from tamp.suite import run_suites, suite_files

    files = suite_files(args.suites)
    planners = [p.strip() for p in args.planners.split(",") if p.strip()]
    for name in planners:
        if name not in PLANNERS:
            raise InputError(
                "--planners", "", f"unknown planner {name!r}; choose from {', '.join(PLANNERS)}"
            )
    config = PlannerConfig(time_limit_s=args.time_limit, seed=args.seed)

    def progress(done: int, total: int, what: str) -> None:
        bar = "#" * (20 * done // max(total, 1))
        print(f"\r[{bar:<20}] {done}/{total} {what:<40}", end="", file=sys.stderr, flush=True)

    rows = list(run_suites(files, planners, config, progress))
    print(file=sys.stderr)
    head = (
        f"{'problem':<16}{'planner':<11}{'ok':>4}{'valid':>6}{'time s':>8}{'sets':>6}"
        f"{'actions':>8}{'solves':>8}  reason"
    )
    print(head)
    for r in rows:
        print(
            f"{r.problem:<16}{r.planner:<11}{'yes' if r.success else 'no':>4}"
            f"{'yes' if r.valid else 'no':>6}{r.time_s:>8.2f}{r.action_sets:>6}{r.actions:>8}"
            f"{r.shape_solves:>8}  {r.reason}"
        )
    if args.output:
        results = {"format": "dlotamp-bench/1", "rows": [r.to_data() for r in rows]}
        Path(args.output).write_text(json.dumps(results, indent=1) + "\n")
        print(f"wrote {args.output}")
    return EXIT_OK if all(r.success and r.valid for r in rows) else EXIT_NEGATIVE


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="dlotamp", description="Manipulation planning for interlinked cables.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks and debug logs")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress to stderr")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p = sub.add_parser("check", help="load and validate a problem, print a summary")
    p.add_argument("problem")
    p.set_defaults(func=cmd_check)
    p = sub.add_parser("validate", help="validate a plan against a problem")
    p.add_argument("problem")
    p.add_argument("plan")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument(
        "--motion-samples",
        type=_count,
        default=0,
        metavar="N",
        help="also check N-1 states along each set's motion (default 0: end of set only)",
    )
    p.set_defaults(func=cmd_validate)
    p = sub.add_parser("plan", help="plan a problem and write the plan file")
    p.add_argument("problem")
    p.add_argument("--planner", default="heuristic", choices=sorted(PLANNERS))
    p.add_argument(
        "-o",
        "--output",
        metavar="PLAN.json",
        help="plan file to write (default out/<problem>.plan.json)",
    )
    p.add_argument("--time-limit", type=_positive_seconds, default=60.0, metavar="S")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--trace", action="store_true", help="print the planner's decisions")
    p.set_defaults(func=cmd_plan)
    p = sub.add_parser("render", help="draw a state or a plan (png, gif, html)")
    p.add_argument("problem")
    p.add_argument("plan", nargs="?")
    p.add_argument("-o", "--output", required=True, metavar="OUT.(png|gif|html)")
    p.add_argument("--step", type=int, metavar="K", help="state after action set K (0-based)")
    p.set_defaults(func=cmd_render)
    p = sub.add_parser("pddl", help="write domain.pddl and problem.pddl")
    p.add_argument("problem")
    p.add_argument("-o", "--output", required=True, metavar="DIR")
    p.set_defaults(func=cmd_pddl)
    p = sub.add_parser("bench", help="run planners over scenario suites")
    p.add_argument("suites", nargs="+", metavar="SUITE")
    p.add_argument("--planners", default="heuristic", help="comma-separated planner names")
    p.add_argument("-o", "--output", metavar="RESULTS.json")
    p.add_argument("--time-limit", type=_positive_seconds, default=60.0, metavar="S")
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=cmd_bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (also used by ``python -m tamp``)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    level = logging.DEBUG if args.debug else logging.INFO if args.verbose else logging.WARNING
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except InputError as exc:
        if args.debug:
            raise
        print(f"dlotamp: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        if args.debug:
            raise
        print(f"dlotamp: error: {exc.filename or ''}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("dlotamp: interrupted", file=sys.stderr)
        return 130

"""The command line of SPEC §5. Only this module prints.

Exit codes: 0 success, 1 negative answer (plan invalid, no plan found), 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from collections.abc import Callable, Sequence
from typing import NoReturn

from domain import InputError, load_plan, load_problem, validate_plan
from domain.errors import read_document
from domain.initial import check_initial_state
from domain.model import Problem
from domain.problem_io import problem_from_data
from domain.state import interlink_status

EXIT_OK, EXIT_NEGATIVE, EXIT_BAD_INPUT = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit code 2 (SPEC §5)."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def cmd_check(args: argparse.Namespace) -> int:
    """Load, validate and summarise a problem, with the initial geometry checks."""
    problem = problem_from_data(read_document(args.problem), args.problem)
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
        type=int,
        default=0,
        metavar="N",
        help="also check N-1 states along each set's motion (default 0: end of set only)",
    )
    p.set_defaults(func=cmd_validate)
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
    except KeyboardInterrupt:
        print("dlotamp: interrupted", file=sys.stderr)
        return 130

"""The argument parser and ``main`` of ``dlotamp`` (the entry point of the console script)."""

from __future__ import annotations

import argparse
import logging
import math
import os
import sys
from collections.abc import Callable, Sequence
from typing import Any, NoReturn

from domain import InputError
from domain.validate import MAX_MOTION_SAMPLES
from tamp.cli.commands import (
    EXIT_BAD_INPUT,
    EXIT_BROKEN_PIPE,
    EXIT_SIGINT,
    EXIT_SIGTERM,
    cmd_check,
    cmd_pddl,
    cmd_plan,
    cmd_render,
    cmd_validate,
)
from tamp.cli.generate import cmd_generate
from tamp.cli.generate import configure as setup_generate
from tamp.cli.interrupts import Interrupts, Terminated, stdout_closed
from tamp.cli.output import int_between, progress
from tamp.cli.robust import margin_metres, robust_flags
from tamp.cli.simulate import cmd_simulate, setup_simulate
from tamp.cli.suite import cmd_bench, cmd_report, decompose_flag, setup_bench, setup_report
from tamp.planner import PLANNER_PATTERNS, PLANNERS, get_planner


def _positive_seconds(text: str) -> float:
    """argparse type of --time-limit: seconds > 0; ``inf`` (or anything beyond 1e6 s) means
    no limit."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if math.isnan(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a number of seconds > 0 (or inf), got {text}")
    return value


def _planner_name(text: str) -> str:
    """argparse type of --planner: a registered planner, or a name of a pattern
    (``up:ENGINE``) whose planner exists (an unknown engine: the installed ones listed)."""
    if text in PLANNERS:
        return text
    if any(text.startswith(prefix) for prefix in PLANNER_PATTERNS):
        try:
            get_planner(text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
        return text
    names = ", ".join([*sorted(PLANNERS), *(f"{p}ENGINE" for p in PLANNER_PATTERNS)])
    raise argparse.ArgumentTypeError(f"invalid choice: {text!r} (choose from {names})")


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit code 2 (docs/format.md)."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _version() -> str:
    """The installed distribution's version; the package's own when not installed."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("dlotamp")
    except PackageNotFoundError:
        import tamp

        return str(getattr(tamp, "__version__", "unknown"))


def _add_common(parser: argparse.ArgumentParser, default: Any) -> None:
    """-v, -q and --debug, on the main parser (``default`` False) and on every subcommand
    (``default`` SUPPRESS, so that an option given before the subcommand is kept)."""
    parser.add_argument(
        "-v", "--verbose", action="store_true", default=default, help="log each stage to stderr"
    )
    parser.add_argument(
        "-q", "--quiet", action="store_true", default=default, help="no progress, no info lines"
    )
    parser.add_argument(
        "--debug", action="store_true", default=default, help="show tracebacks and debug logs"
    )


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="dlotamp",
        description="Manipulation planning for interlinked cables.",
        epilog="exit codes: 0 success, 1 negative answer (no plan, invalid plan), 2 bad input, "
        "130 / 143 interrupted (SIGINT / SIGTERM), 141 stdout closed",
    )
    parser.add_argument("--version", action="version", version=f"dlotamp {_version()}")
    _add_common(parser, False)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    def command(name: str, func: Callable[[argparse.Namespace], int], text: str) -> Any:
        p = sub.add_parser(name, help=text, description=text)
        _add_common(p, argparse.SUPPRESS)
        p.set_defaults(func=func)
        return p

    def json_flag(p: argparse.ArgumentParser, what: str) -> None:
        p.add_argument("--json", action="store_true", help=f"print {what} as one JSON document")

    p = command("check", cmd_check, "load and validate a problem, print a summary")
    p.add_argument("problem")
    json_flag(p, "the summary")
    p = command("validate", cmd_validate, "validate a plan against a problem")
    p.add_argument("problem")
    p.add_argument("plan")
    json_flag(p, "the report")
    p.add_argument(
        "--motion-samples",
        type=int_between(0, MAX_MOTION_SAMPLES),
        default=0,
        metavar="N",
        help="also check N-1 states along each set's motion (default 0: end of set only)",
    )
    robust_flags(p, int_between(0))
    p = command("plan", cmd_plan, "plan a problem and write the plan file")
    p.add_argument("problem")
    p.add_argument(
        "--planner",
        default="heuristic",
        type=_planner_name,
        metavar="NAME",
        help=f"{', '.join(sorted(PLANNERS))} or up:ENGINE (an installed unified-planning "
        "engine, with the refinement loop of fd); default heuristic",
    )
    p.add_argument(
        "-o",
        "--output",
        metavar="PLAN.json",
        help="plan file to write (default out/<problem>.plan.json, .plan.pddl with --format pddl)",
    )
    p.add_argument(
        "--format",
        choices=("json", "pddl"),
        default="json",
        help="plan file format: json (docs/format.md) or pddl, the '(operator args)' lines "
        "VAL reads (another planner's plan as the steps its sets realise; exit 2 when it "
        "has none); default json",
    )
    p.add_argument(
        "--time-limit",
        type=_positive_seconds,
        default=60.0,
        metavar="S",
        help="wall-clock budget of the planner [s] (default 60; inf: no limit)",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--trace", action="store_true", help="print the planner's decisions")
    p.add_argument(
        "--motion-samples",
        type=int_between(0, MAX_MOTION_SAMPLES),
        default=None,
        metavar="N",
        help="states along each set's motion that tamp checks its sets and plans with, and "
        "the validator the returned plan (default: tamp 5, the validator 0: set ends only)",
    )
    p.add_argument(
        "--optimize",
        action="store_true",
        help="anytime planners (tamp): keep improving the plan until the time limit "
        "(fewest action sets, then fewest actions)",
    )
    decompose_flag(p)
    robust_flags(p, int_between(0), seed=False)
    p.add_argument(
        "--margin",
        type=margin_metres,
        default=0.0,
        metavar="M",
        help="ask for an interlink slack >= M m everywhere at the nominal parameters "
        "(plans with interlink_margin raised to M); default 0",
    )
    json_flag(p, "the result (status, plan file, counts, stats, validator report)")
    p = command("render", cmd_render, "draw a state or a plan (png, gif, html)")
    p.add_argument("problem")
    p.add_argument("plan", nargs="?")
    p.add_argument("-o", "--output", required=True, metavar="OUT.(png|gif|html)")
    p.add_argument(
        "--step",
        type=int,
        metavar="K",
        help="the state after action set K (0-based, as `validate` numbers sets; -1: the "
        "initial state); default: the final state (the initial one without a plan)",
    )
    p.add_argument(
        "--schedule",
        action="store_true",
        help="draw the plan's schedule instead: manipulators against action sets, bars "
        "coloured by interlink component (a .png; needs a plan)",
    )
    p = command("simulate", cmd_simulate, "execute a plan in MuJoCo (needs dlotamp[sim])")
    setup_simulate(p)
    p = command("pddl", cmd_pddl, "write domain.pddl and problem.pddl")
    p.add_argument("problem")
    p.add_argument("-o", "--output", required=True, metavar="DIR")
    p = command("bench", cmd_bench, "run planners over scenario suites")
    setup_bench(p, _positive_seconds)
    p = command("report", cmd_report, "write the report (markdown, HTML, figures) of a run")
    setup_report(p)
    p = command("generate", cmd_generate, "write seeded scenario suites of a family")
    setup_generate(p)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (also used by ``python -m tamp``).

    argparse's own exits (``--help``, ``--version``, a usage error: code 2) raise SystemExit.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.verbose and args.quiet:
        parser.error("-v/--verbose and -q/--quiet exclude each other")
    level = logging.DEBUG if args.debug else logging.INFO if args.verbose else logging.WARNING
    logging.basicConfig(
        level=logging.ERROR if args.quiet and not args.debug else level,
        format="%(levelname)s %(name)s: %(message)s",
    )
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        with Interrupts(), progress(args):
            code = func(args)
        sys.stdout.flush()
        return code
    except InputError as exc:
        if args.debug:
            raise
        print(f"dlotamp: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        if isinstance(exc, BrokenPipeError) and stdout_closed():
            # nobody reads any more: drop what is buffered, so that exiting does not fail
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return EXIT_BROKEN_PIPE
        if args.debug:
            raise
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"dlotamp: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt as exc:
        print("dlotamp: interrupted", file=sys.stderr)
        return EXIT_SIGTERM if isinstance(exc, Terminated) else EXIT_SIGINT

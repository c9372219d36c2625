"""``dlotamp generate FAMILY -n N --seed S -o DIR``: seeded scenario suites."""

from __future__ import annotations

import argparse
import shlex
from pathlib import Path

from domain import InputError
from tamp.cli.output import info, writing
from tamp.generate import FAMILIES, MAX_CABLES, MAX_PROBLEMS

EXIT_OK = 0


def configure(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``generate``."""
    parser.add_argument("family", metavar="FAMILY", help=f"one of {', '.join(FAMILIES)}")
    parser.add_argument(
        "-n", type=int, default=1, metavar="N", help=f"problems, 1 to {MAX_PROBLEMS} (default 1)"
    )
    parser.add_argument(
        "--seed", type=int, default=0, help="seed of the first problem; problem i gets seed+i"
    )
    parser.add_argument(
        "--cables",
        type=int,
        metavar="K",
        help=f"number of cables (1 to {MAX_CABLES}) instead of the family's draw",
    )
    parser.add_argument("-o", "--output", required=True, metavar="DIR", help="suite directory")
    parser.add_argument(
        "--force", action="store_true", help="replace problem files that already exist"
    )


def command_line(args: argparse.Namespace) -> str:
    """The canonical command that regenerates what ``args`` asks for (the index records it)."""
    words = ["dlotamp", "generate", args.family, "-n", str(args.n), "--seed", str(args.seed)]
    if args.cables is not None:
        words += ["--cables", str(args.cables)]
    words += ["-o", args.output]
    return shlex.join(words)


def cmd_generate(args: argparse.Namespace) -> int:
    """Generate ``-n`` problems of a family into a suite directory, writing each problem and
    the updated index as it is made. Everything is checked before the first is made (the
    arguments, the index, every output path), so bad input writes nothing."""
    from tamp.generate import GenerationError, Options, iter_problems, problem_name
    from tamp.generate.writer import open_suite, write_problem

    if args.family not in FAMILIES:
        raise InputError(
            "FAMILY", "", f"unknown family {args.family!r}; choose from {', '.join(FAMILIES)}"
        )
    if not 1 <= args.n <= MAX_PROBLEMS:
        raise InputError("-n", "", f"must be 1 to {MAX_PROBLEMS}, got {args.n}")
    if args.cables is not None and not 1 <= args.cables <= MAX_CABLES:
        raise InputError("--cables", "", f"must be 1 to {MAX_CABLES}, got {args.cables}")
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise InputError(str(out), "", "exists and is not a directory")
    options = Options(args.cables)
    names = [f"{problem_name(args.family, args.seed + i, options)}.yaml" for i in range(args.n)]
    with writing(out):
        suite = open_suite(out, names, command_line(args), force=args.force)
    written = 0
    try:
        for problem in iter_problems(args.family, args.n, args.seed, options):
            with writing(out):
                path = write_problem(suite, problem)
            written += 1
            md = problem.metadata
            print(
                f"{path}: {problem.family} seed {problem.seed}, expected {md['expected'] or '?'}",
                flush=True,
            )
    except GenerationError as exc:
        raise InputError(args.family, "", str(exc)) from None
    info(args, f"wrote {written} problems and {out / 'index.yaml'}")
    return EXIT_OK

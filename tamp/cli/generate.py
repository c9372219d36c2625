"""``dlotamp generate FAMILY -n N --seed S -o DIR``: seeded scenario suites."""

from __future__ import annotations

import argparse
import shlex
from pathlib import Path

from domain import InputError
from tamp.cli.output import info, writing
from tamp.generate import FAMILIES

EXIT_OK = 0


def configure(parser: argparse.ArgumentParser) -> None:
    """The arguments of ``generate``."""
    parser.add_argument("family", metavar="FAMILY", help=f"one of {', '.join(FAMILIES)}")
    parser.add_argument("-n", type=int, default=1, metavar="N", help="problems (default 1)")
    parser.add_argument(
        "--seed", type=int, default=0, help="seed of the first problem; problem i gets seed+i"
    )
    parser.add_argument(
        "--cables", type=int, metavar="K", help="number of cables instead of the family's draw"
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
    """Generate ``-n`` problems of a family into a suite directory and update its index."""
    from tamp.generate import GenerationError, Options, generate_problems
    from tamp.generate.writer import write_suite

    if args.family not in FAMILIES:
        raise InputError(
            "FAMILY", "", f"unknown family {args.family!r}; choose from {', '.join(FAMILIES)}"
        )
    if args.n < 1:
        raise InputError("-n", "", f"must be >= 1, got {args.n}")
    if args.cables is not None and args.cables < 1:
        raise InputError("--cables", "", f"must be >= 1, got {args.cables}")
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise InputError(str(out), "", "exists and is not a directory")
    try:
        problems = generate_problems(args.family, args.n, args.seed, Options(args.cables))
    except GenerationError as exc:
        raise InputError(args.family, "", str(exc)) from None
    with writing(out):
        paths = write_suite(out, problems, command_line(args), force=args.force)
    for problem, path in zip(problems, paths, strict=True):
        md = problem.metadata
        print(f"{path}: {problem.family} seed {problem.seed}, expected {md['expected'] or '?'}")
    info(args, f"wrote {len(paths)} problems and {out / 'index.yaml'}")
    return EXIT_OK

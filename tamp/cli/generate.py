"""``dlotamp generate FAMILY -n N --seed S -o DIR``: seeded scenario suites."""

from __future__ import annotations

import argparse
import shlex
from pathlib import Path

from domain import InputError
from tamp.cli.output import info, writing
from tamp.generate import ACCEPTED, FAMILIES, MAX_PROBLEMS, OPTION_FLAGS, Options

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
    helps = {
        "cables": ("K", "number of cables"),
        "bays": ("B", "bays between supports (bay, chain, scale)"),
        "links_per_pair": ("L", "interlinks between each cable and the next (chain)"),
        "interlinks": ("N", "most interlinks in all (scale)"),
        "manipulators": ("M", "manipulators (bay, chain, scale)"),
    }
    for name, (flag, _, low, high) in OPTION_FLAGS.items():
        metavar, text = helps[name]
        parser.add_argument(
            flag,
            type=int,
            dest=name,
            metavar=metavar,
            help=f"{text}, {low} to {high}, instead of the family's draw",
        )
    parser.add_argument("-o", "--output", required=True, metavar="DIR", help="suite directory")
    parser.add_argument(
        "--force", action="store_true", help="replace problem files that already exist"
    )


def command_line(args: argparse.Namespace) -> str:
    """The canonical command that regenerates what ``args`` asks for (the index records it)."""
    words = ["dlotamp", "generate", args.family, "-n", str(args.n), "--seed", str(args.seed)]
    words += options_of(args).words()
    words += ["-o", args.output]
    return shlex.join(words)


def options_of(args: argparse.Namespace) -> Options:
    """The generator options ``args`` asks for."""
    return Options(**{name: getattr(args, name) for name in OPTION_FLAGS})


def cmd_generate(args: argparse.Namespace) -> int:
    """Generate ``-n`` problems of a family into a suite directory, writing each problem and
    the updated index as it is made. Everything is checked before the first is made (the
    arguments, the index, every output path), so bad input writes nothing."""
    from tamp.generate import GenerationError, iter_problems, problem_name
    from tamp.generate.writer import open_suite, write_problem

    if args.family not in FAMILIES:
        raise InputError(
            "FAMILY", "", f"unknown family {args.family!r}; choose from {', '.join(FAMILIES)}"
        )
    if not 1 <= args.n <= MAX_PROBLEMS:
        raise InputError("-n", "", f"must be 1 to {MAX_PROBLEMS}, got {args.n}")
    options = options_of(args)
    for name, value in options.given():
        flag, _, low, high = OPTION_FLAGS[name]
        if not low <= value <= high:
            raise InputError(flag, "", f"must be {low} to {high}, got {value}")
        if name not in ACCEPTED[args.family]:
            raise InputError(flag, "", f"{args.family} does not take it; drop it")
    out = Path(args.output)
    if out.exists() and not out.is_dir():
        raise InputError(str(out), "", "exists and is not a directory")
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

"""``dlotamp bench`` and ``dlotamp report``: their arguments and their ``cmd_*`` functions."""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from domain import InputError
from tamp.cli.output import info, plain, print_json, refuse_inputs, write_bytes
from tamp.planner import PlannerConfig, get_planner

EXIT_OK, EXIT_NEGATIVE = 0, 1


def setup_bench(p: argparse.ArgumentParser, seconds: Callable[[str], float]) -> None:
    """The arguments of ``dlotamp bench`` (``seconds``: the type of --time-limit)."""
    from tamp.suite import EXECUTORS

    p.add_argument("suites", nargs="+", metavar="SUITE", help="problem files or suite folders")
    p.add_argument(
        "--planners", default="heuristic", help="comma-separated planner names (default heuristic)"
    )
    p.add_argument(
        "-o",
        "--output",
        metavar="RESULTS.jsonl",
        help="results file: .jsonl streams one row per line as each task ends (resumable); "
        "any other name gets one JSON document at the end",
    )
    p.add_argument(
        "--resume", action="store_true", help="skip the tasks the -o RESULTS.jsonl file holds"
    )
    p.add_argument(
        "--executor",
        default="serial",
        choices=list(EXECUTORS),
        help="where tasks run (default serial; dask needs dlotamp[dask])",
    )
    p.add_argument("--jobs", type=_jobs, default=1, metavar="N", help="worker processes")
    p.add_argument(
        "--scheduler", metavar="ADDR", help="an existing Dask scheduler (tcp://HOST:PORT)"
    )
    p.add_argument(
        "--time-limit",
        type=seconds,
        default=60.0,
        metavar="S",
        help="wall-clock budget of each planner run [s] (default 60; inf: no limit); a task "
        "still running 30 s later is killed (process, dask)",
    )
    p.add_argument(
        "--memory-limit",
        type=_jobs,
        metavar="MB",
        help="memory bound of each worker [MB] (process, dask)",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--optimize",
        action="store_true",
        help="anytime planners (tamp) improve their plan until the time limit; write these "
        "rows to a results file of their own (rows are keyed by problem, planner and seed)",
    )
    decompose_flag(p)
    p.add_argument(
        "--robust",
        action="store_true",
        help="also validate each valid plan on the problem's ensemble (its uncertainty block, "
        "default EI +-20%%, w +-5%%: 4 corners + --members samples): robust share, worst slack",
    )
    p.add_argument(
        "--members", type=_jobs, default=16, metavar="K", help="samples of --robust (default 16)"
    )
    p.add_argument("--json", action="store_true", help="print the rows as one JSON document")


def decompose_flag(p: argparse.ArgumentParser) -> None:
    """``--no-decompose`` (``args.decompose``, PlannerConfig.decompose), for plan and bench."""
    p.add_argument(
        "--no-decompose",
        dest="decompose",
        action="store_false",
        help="plan the problem whole, not one interlink component at a time",
    )


def setup_report(p: argparse.ArgumentParser) -> None:
    """The arguments of ``dlotamp report``."""
    p.add_argument("results", metavar="RESULTS.jsonl")
    p.add_argument("-o", "--output", required=True, metavar="DIR")


def _jobs(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def cmd_bench(args: argparse.Namespace) -> int:
    """Run planners over suites; print a table (or JSON); stream or write the rows.

    Exit 0 when the run completed and every returned plan validated, 1 when a returned plan
    failed validation.
    """
    from tamp.suite import (
        ExecutorOptions,
        ExecutorUnavailable,
        ResultsWriter,
        format_table,
        in_task_order,
        load_suites,
        make_tasks,
        pending_tasks,
        read_results,
        results_data,
        run_tasks,
        suite_files,
    )
    from tamp.suite.executors import get_executor

    planners = [p.strip() for p in args.planners.split(",") if p.strip()]
    for name in planners or [""]:
        try:
            get_planner(name)
        except ValueError as exc:
            raise InputError("--planners", "", str(exc)) from None
    out = Path(args.output) if args.output else None
    stream = out is not None and out.suffix == ".jsonl"
    if args.resume and not stream:
        raise InputError("--resume", "", "needs a JSON Lines results file: -o RESULTS.jsonl")
    files = suite_files(args.suites)
    if not files:
        raise InputError(" ".join(args.suites), "", "no problem files in the suite")
    if out is not None:
        refuse_inputs([out], [("problem", f) for f in files])
    problems = load_suites(files)
    config = PlannerConfig(
        time_limit_s=args.time_limit,
        seed=args.seed,
        optimize=args.optimize,
        decompose=args.decompose,
    )
    tasks = make_tasks(files, problems, planners, config)
    if args.robust:
        from dataclasses import replace

        from tamp.suite.task import RobustCheck

        check = RobustCheck(members=args.members, seed=args.seed)
        tasks = [replace(t, robust=check) for t in tasks]
    try:
        options = ExecutorOptions(
            jobs=args.jobs, scheduler=args.scheduler, memory_mb=args.memory_limit
        )
        executor = get_executor(args.executor, options)
    except (ValueError, ExecutorUnavailable) as exc:
        raise InputError(f"--executor {args.executor}", "", str(exc)) from None
    before: tuple[Any, ...] = ()
    resumed = None
    if stream and args.resume and out is not None and out.exists():
        resumed = read_results(out)
        before = resumed.rows
    todo = pending_tasks(tasks, before)
    if resumed is not None:
        info(args, f"resuming {out}: {len(tasks) - len(todo)} of {len(tasks)} tasks done")
    rows = []
    if stream and out is not None:
        header = _header(args, planners, files)
        with ResultsWriter(out, header, resumed) as writer:
            for row in run_tasks(todo, executor):
                writer.write(row)
                rows.append(row)
        info(args, f"wrote {out}")
    else:
        rows = list(run_tasks(todo, executor))
    rows = in_task_order([*before, *rows], tasks)
    if out is not None and not stream:
        write_bytes(out, (json.dumps(plain(results_data(rows)), indent=1) + "\n").encode())
        info(args, f"wrote {out}")
    if args.json:
        print_json(results_data(rows))
    else:
        print(format_table(rows))
    return EXIT_NEGATIVE if any(r.invalid_plan for r in rows) else EXIT_OK


def _header(args: argparse.Namespace, planners: list[str], files: list[Path]) -> dict[str, Any]:
    """What a results file records of the run that started it."""
    return {
        "suites": list(args.suites),
        "planners": planners,
        "problems": len(files),
        "executor": args.executor,
        "jobs": args.jobs,
        "time_limit_s": plain(args.time_limit),
        "memory_limit_mb": args.memory_limit,
        "seed": args.seed,
        "started": datetime.now(UTC).isoformat(timespec="seconds"),
    }


def cmd_report(args: argparse.Namespace) -> int:
    """Write DIR/report.md, DIR/report.html and the figures of a results file."""
    from tamp.suite import read_results
    from tamp.suite.report import write_report

    out = Path(args.output)
    refuse_inputs([out / "report.md", out / "report.html"], [("results", args.results)])
    results = read_results(args.results)
    if not results.rows:
        raise InputError(args.results, "", "no rows to report")
    info(args, f"{len(results.rows)} rows from {args.results}")
    try:
        written = write_report(results, out, source=str(args.results))
    except OSError as exc:
        raise InputError(str(out), "", exc.strerror or str(exc)) from exc
    for path in written:
        print(f"wrote {path}")
    return EXIT_OK

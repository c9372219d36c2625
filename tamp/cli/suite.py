"""``dlotamp bench`` and ``dlotamp report``: their arguments and their ``cmd_*`` functions."""

from __future__ import annotations

import argparse
import json
import os
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from domain import InputError
from tamp.cli.output import (
    info,
    int_between,
    plain,
    print_json,
    refuse_inputs,
    write_bytes,
    write_plan,
    writing,
)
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
        "--resume",
        action="store_true",
        help="skip the tasks the -o RESULTS.jsonl file holds; tasks whose row is an error "
        "(a crashed or killed worker) run again",
    )
    p.add_argument(
        "--plans",
        metavar="DIR",
        help="keep every returned plan as DIR/PROBLEM--PLANNER--seedN.json (dlotamp validate, "
        "render and simulate read them)",
    )
    p.add_argument(
        "--executor",
        default="serial",
        choices=list(EXECUTORS),
        help="where tasks run (default serial; dask needs dlotamp[dask])",
    )
    p.add_argument("--jobs", type=int_between(1), default=1, metavar="N", help="worker processes")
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
        type=int_between(1),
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
        "--members",
        type=int_between(1),
        default=16,
        metavar="K",
        help="samples of --robust (default 16)",
    )
    p.add_argument(
        "--simulate",
        action="store_true",
        help="also execute each plan valid at set ends in MuJoCo (needs dlotamp[sim]; "
        "docs/simulation.md): the sim column and sim_valid",
    )
    p.add_argument("--json", action="store_true", help="print the rows as one JSON document")


def _with_simulation(tasks: list[Any]) -> list[Any]:
    """``tasks`` with a :class:`~tamp.suite.task.SimCheck`; InputError (exit 2) naming the
    install line when MuJoCo is missing."""
    from dataclasses import replace

    from tamp.sim import MujocoMissing, require_mujoco
    from tamp.suite.task import SimCheck

    try:
        require_mujoco()
    except MujocoMissing as exc:
        raise InputError("--simulate", "", str(exc)) from None
    return [replace(t, simulate=SimCheck()) for t in tasks]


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


def cmd_bench(args: argparse.Namespace) -> int:
    """Run planners over suites; print a table (or JSON); stream or write the rows.

    Exit 0 when the run completed and every returned plan validated, 1 when a returned plan
    failed validation.
    """
    from tamp.suite import (
        ExecutorOptions,
        ExecutorUnavailable,
        format_table,
        load_suites,
        make_tasks,
        results_data,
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
    if args.simulate:
        tasks = _with_simulation(tasks)
    try:
        options = ExecutorOptions(
            jobs=args.jobs, scheduler=args.scheduler, memory_mb=args.memory_limit
        )
        executor = get_executor(args.executor, options)
    except (ValueError, ExecutorUnavailable) as exc:
        raise InputError(f"--executor {args.executor}", "", str(exc)) from None
    try:
        executor.__enter__()  # connect before the results file is touched
    except ExecutorUnavailable as exc:
        where = f"--scheduler {args.scheduler}" if args.scheduler else f"--executor {args.executor}"
        raise InputError(where, "", str(exc)) from None
    try:
        rows = _run(args, tasks, executor, out if stream else None, _header(args, planners, files))
    finally:
        executor.__exit__(None, None, None)
    if out is not None and not stream:
        write_bytes(out, (json.dumps(plain(results_data(rows)), indent=1) + "\n").encode())
        info(args, f"wrote {out}")
    if args.json:
        print_json(results_data(rows))
    else:
        print(format_table(rows))
    return EXIT_NEGATIVE if any(r.invalid_plan for r in rows) else EXIT_OK


def _run(
    args: argparse.Namespace,
    tasks: list[Any],
    executor: Any,
    stream: Path | None,
    header: dict[str, Any],
) -> list[Any]:
    """Run the tasks not yet done (streaming their rows to ``stream`` under its lock);
    returns one row per task in task order, old and new."""
    from tamp.suite import ResultsWriter, pending_tasks
    from tamp.suite.runner import rows_of_tasks

    before: tuple[Any, ...] = ()
    base = None
    if stream is None:
        new = _execute(args, tasks, executor, None)
    else:
        with ResultsWriter(stream, header, resume=args.resume) as writer:
            if writer.resumed is not None:
                before, base = writer.resumed.rows, writer.resumed.base
            todo = pending_tasks(tasks, before, base)
            if writer.resumed is not None:
                done = len(tasks) - len(todo)
                info(args, f"resuming {stream}: {done} of {len(tasks)} tasks done")
            new = _execute(args, todo, executor, writer.write)
        info(args, f"wrote {stream}")
    found = rows_of_tasks(tasks, before, base)
    found.update(rows_of_tasks(tasks, new))
    return [found[i] for i in sorted(found)]


def _execute(
    args: argparse.Namespace, todo: list[Any], executor: Any, write: Callable[[Any], None] | None
) -> list[Any]:
    """The rows of ``todo``, each passed to ``write`` as it comes and its plan kept in
    ``--plans DIR``."""
    from dataclasses import replace

    from tamp.suite import run_tasks

    if todo and not (args.executor == "dask" and args.scheduler):
        # run_tasks loads or builds them before the first task (geometry/warm.py)
        info(args, "loading the compiled shape functions (built once per machine, ~1 min)")
    keeper = PlanKeeper(Path(args.plans)) if args.plans else None
    rows = []
    for row in run_tasks(todo, executor):
        if keeper is not None and row.plan is not None:
            keeper.keep(row)
        row = replace(row, plan=None)
        if write is not None:
            write(row)
        rows.append(row)
    return rows


class PlanKeeper:
    """Writes each returned plan of a run to ``folder``/PROBLEM--PLANNER--seedN.json (the
    problem file's stem; a stem two different files share gets a digest of the path)."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.used: dict[str, str] = {}

    def keep(self, row: Any) -> Path:
        """Write ``row.plan``; returns its path. InputError naming it when it cannot."""
        import hashlib
        import os
        import re

        real = os.path.realpath(row.file)
        stem = Path(row.file).stem or row.problem
        name = f"{stem}--{row.planner}--seed{row.seed}"
        if self.used.setdefault(name, real) != real:
            name += "-" + hashlib.sha256(real.encode()).hexdigest()[:8]
        path = self.folder / (re.sub(r"[^A-Za-z0-9._-]", "_", name) + ".json")
        with writing(path):
            self.folder.mkdir(parents=True, exist_ok=True)
        write_plan(row.plan, path)
        return path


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
        "cwd": os.getcwd(),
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

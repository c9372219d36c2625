"""A symbolic engine in its own process group: ``python -P tamp/symbolic/engine_child.py``
(internal).

A standalone script (standard library only; pyperplan or unified-planning imported when
needed), so the child does not pay for importing dlotamp's geometry or, for Fast Downward
and pyperplan, unified-planning's engines (seconds).

Reads ``{"engine": NAME, "domain": PDDL, "problem": PDDL, "workdir": DIR}`` as JSON on stdin
and writes ``{"plan": [[action, [object, ...]], ...]}`` (PDDL names) or ``{"reason": "...",
"status": "no-plan" | "timeout" | "error"}`` as JSON on stdout. ``fast-downward`` runs the
Fast Downward driver shipped with ``up-fast-downward`` (LAMA-first), ``pyperplan`` runs
pyperplan (weighted A*, h_add), each on files in ``workdir`` and configured as
unified-planning's engines of the same names run them, without the cost of importing
unified-planning; ``up:NAME`` reads the files with unified-planning's PDDL reader and solves
them with its one-shot planner ``NAME``.

The parent (:mod:`tamp.symbolic.planner`) starts this process in a new session, with
``PYTHONHASHSEED=0`` (pyperplan grounds through hash-ordered sets: the same plan in every
run) and ``TMPDIR=workdir``, a temporary directory it owns, and at the end, on its time
limit or on any exception (Ctrl-C, SIGTERM turned into KeyboardInterrupt) kills the whole
process group and removes the directory. Should the parent die without doing so (SIGKILL),
this process notices that it was orphaned, kills the rest of its group and removes
``workdir`` itself.
"""

from __future__ import annotations

import contextlib
import importlib.util
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path
from typing import Any

FD_STATUS = {
    10: "no-plan",
    11: "no-plan",
    12: "no-plan",
    13: "no-plan",
    21: "timeout",
    23: "timeout",
}
"""Fast Downward driver exit code (fast-downward.org/ExitCodes) → the status of a planless
run: unsolvable (proven or not) → no plan, out of time → timeout; any other code is an
error (out of memory, unsupported, crash)."""


def solve_fast_downward(domain: str, problem: str, workdir: Path) -> dict[str, Any]:
    """Run Fast Downward's driver (LAMA-first) on the PDDL texts, in ``workdir``: {'plan':
    [...]} when it finds one, else {'reason': ..., 'status': ...} from its exit code."""
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or spec.origin is None:
        return {"reason": "up-fast-downward is not installed", "status": "error"}
    driver = Path(spec.origin).parent / "downward" / "fast-downward.py"
    (workdir / "domain.pddl").write_text(domain)
    (workdir / "problem.pddl").write_text(problem)
    plan_file = workdir / "plan.txt"
    cmd = [sys.executable, str(driver), "--plan-file", str(plan_file), "--alias", "lama-first"]
    cmd += ["domain.pddl", "problem.pddl"]
    code = subprocess.call(cmd, cwd=workdir, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if code in (0, 1, 2, 3) and plan_file.is_file():
        lines = plan_file.read_text().splitlines()
        steps = [ln.strip().strip("()").split() for ln in lines if ln.startswith("(")]
        return {"plan": [[name, args] for name, *args in steps]}
    status = "no-plan" if code in (0, 1, 2, 3) else FD_STATUS.get(code, "error")
    return {"reason": f"fast downward ended with exit code {code}", "status": status}


def solve_pyperplan(domain: str, problem: str, workdir: Path) -> dict[str, Any]:
    """Solve the PDDL texts with pyperplan's weighted A* and h_add (the search and heuristic
    unified-planning's pyperplan engine uses) on files in ``workdir``: {'plan': [...]} or
    {'reason': ..., 'status': ...}; an exception of pyperplan is an error, not a crash."""
    (workdir / "domain.pddl").write_text(domain)
    (workdir / "problem.pddl").write_text(problem)
    try:
        from pyperplan.planner import HEURISTICS, SEARCHES, search_plan

        solution = search_plan(
            str(workdir / "domain.pddl"),
            str(workdir / "problem.pddl"),
            SEARCHES["wastar"],
            HEURISTICS["hadd"],
        )
    except Exception as exc:  # reported to the parent as an engine failure
        return {"reason": f"pyperplan failed: {exc}", "status": "error"}
    if solution is None:
        return {"reason": "pyperplan's search space is exhausted", "status": "no-plan"}
    steps = [op.name.strip().strip("()").split() for op in solution]
    return {"plan": [[name, args] for name, *args in steps]}


UP_STATUS = {
    "UNSOLVABLE_PROVEN": "no-plan",
    "UNSOLVABLE_INCOMPLETELY": "no-plan",
    "TIMEOUT": "timeout",
}
"""unified-planning result status of a planless run → its status here; any other is an
error (out of memory, internal error, unsupported problem)."""


def solve_unified_planning(engine: str, domain: str, problem: str, workdir: Path) -> dict[str, Any]:
    """Read the PDDL texts (files in ``workdir``) with unified-planning's PDDL reader and solve
    them with its one-shot planner ``engine``: {'plan': [...]} in the files' PDDL names, or
    {'reason': ..., 'status': ...}; an exception of the engine is an error, not a crash."""
    (workdir / "domain.pddl").write_text(domain)
    (workdir / "problem.pddl").write_text(problem)
    try:
        from unified_planning.io import PDDLReader
        from unified_planning.shortcuts import get_environment

        env = get_environment()
        env.credits_stream = None
        env.error_used_name = False
        model = PDDLReader(environment=env).parse_problem(
            str(workdir / "domain.pddl"), str(workdir / "problem.pddl")
        )
        with env.factory.OneshotPlanner(name=engine) as planner:
            result = planner.solve(model)
    except Exception as exc:  # reported to the parent as an engine failure
        return {"reason": f"{engine} failed: {exc}", "status": "error"}
    status = result.status.name
    if result.plan is not None and status.startswith("SOLVED"):
        steps = [
            [a.action.name, [str(p.object().name) for p in a.actual_parameters]]
            for a in result.plan.actions
        ]
        return {"plan": steps}
    why = f"{engine} ended with status {status}"
    return {"reason": why, "status": UP_STATUS.get(status, "error")}


def watch_parent(workdir: Path, parent: int, period_s: float = 0.2) -> threading.Thread:
    """Start (and return) a daemon thread that, once this process is orphaned (``parent``
    died without cleaning up), kills the rest of its process group, removes ``workdir``
    and exits the process."""

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(period_s)
        kill_group_members()
        shutil.rmtree(workdir, ignore_errors=True)
        os._exit(1)

    thread = threading.Thread(target=watch, name="dlotamp-orphan-watch", daemon=True)
    thread.start()
    return thread


def kill_group_members(rounds: int = 20) -> None:
    """SIGKILL every other process of this process group, read from /proc, again until none
    is left (a process may have forked between two reads); without /proc the whole group,
    this process included."""
    me, group = os.getpid(), os.getpgid(0)
    if not Path("/proc").is_dir():
        os.killpg(group, signal.SIGKILL)
        return
    for _ in range(rounds):
        members = [pid for pid in _group_members(group) if pid != me]
        if not members:
            return
        for pid in members:
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGKILL)
        time.sleep(0.05)


def _group_members(group: int) -> list[int]:
    """Pids of the live (not zombie) processes of process group ``group``."""
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            with contextlib.suppress(OSError, ValueError, IndexError):
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
                if int(fields[2]) == group and fields[0] != "Z":
                    out.append(int(entry.name))
    return out


def main() -> None:
    warnings.simplefilter("ignore")
    request = json.load(sys.stdin)
    workdir = Path(request["workdir"])
    parent = os.getppid()
    watcher = watch_parent(workdir, parent)
    try:
        engine, texts = request["engine"], (request["domain"], request["problem"])
        if engine == "fast-downward":
            answer = solve_fast_downward(*texts, workdir)
        elif engine.startswith("up:"):
            answer = solve_unified_planning(engine[3:], *texts, workdir)
        else:
            answer = solve_pyperplan(*texts, workdir)
        json.dump(answer, sys.stdout)
    finally:
        if os.getppid() != parent:  # orphaned: let the watcher clean up before exiting
            watcher.join()


if __name__ == "__main__":
    main()

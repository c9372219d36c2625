"""Run one compiler command so that nothing of it outlives the process that asked for it.

Started by :mod:`geometry.compiled` as ``python -I -S compile_guard.py TIMEOUT PARENT CMD...``
(a script: it imports nothing of ours, and ``-S`` keeps its start at ~20 ms). It

- asks the kernel (Linux ``PR_SET_PDEATHSIG``) for SIGTERM when its parent thread dies,
  and exits at once when the parent is already gone (``getppid() != PARENT``);
- starts ``CMD`` in a process group of its own (``gcc`` and its ``cc1`` / ``as``
  children), so that one ``killpg`` ends all of them;
- kills that group on SIGTERM, SIGHUP and SIGINT, after ``TIMEOUT`` seconds (exit 124:
  the timeout lives here, not in a thread of the parent) and when ``CMD`` ends (a
  straggler it left).

Its exit code is the command's, 124 on a timeout, 128 + N when stopped by signal N.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
from types import FrameType

TIMED_OUT = 124
_PR_SET_PDEATHSIG = 1


def _kill_group(pgid: int) -> None:
    with contextlib.suppress(OSError):
        os.killpg(pgid, signal.SIGKILL)


def _die_with_parent(parent: int) -> None:
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() != parent:  # the parent died before the request took effect
        raise SystemExit(128 + signal.SIGTERM)


def main(argv: list[str]) -> int:
    """Run ``argv[3:]`` with timeout ``argv[1]`` [s] for parent pid ``argv[2]``; its exit
    code (see the module docstring)."""
    timeout, parent, command = float(argv[1]), int(argv[2]), argv[3:]
    child: subprocess.Popen[bytes] | None = None
    stopping: list[int] = []

    def stop(signum: int, frame: FrameType | None) -> None:
        stopping.append(signum)
        if child is not None:
            _kill_group(child.pid)
            os._exit(128 + signum)

    for sig in (signal.SIGTERM, signal.SIGHUP, signal.SIGINT):
        signal.signal(sig, stop)
    _die_with_parent(parent)
    child = subprocess.Popen(command, start_new_session=True)
    if stopping:  # a signal between the fork and the assignment
        _kill_group(child.pid)
        return 128 + stopping[0]
    try:
        code = child.wait(timeout)
    except subprocess.TimeoutExpired:
        print(f"compile_guard: {command[0]} timed out after {timeout:g} s", file=sys.stderr)
        code = TIMED_OUT
    _kill_group(child.pid)
    child.wait()
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv))

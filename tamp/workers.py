"""What every worker process dlotamp starts does first (suite workers, ensemble replays):
it dies with its parent, so that nothing a run starts outlives it."""

from __future__ import annotations

import contextlib
import signal
import sys


def die_with_parent() -> None:
    """On Linux, have the kernel kill this worker when its parent dies (a killed run leaves
    no orphan still planning); elsewhere the worker ends at its next pipe read."""
    if not sys.platform.startswith("linux"):
        return
    with contextlib.suppress(OSError, AttributeError):
        import ctypes

        pr_set_pdeathsig = 1
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(pr_set_pdeathsig, signal.SIGKILL)

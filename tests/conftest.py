"""Shared fixtures: the shipped problem files and a runner of the command line."""

from __future__ import annotations

import signal
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).parents[1]

if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    # A shell without job control starts a background command (`cmd &`, nohup) with SIGINT
    # ignored, and every process it starts inherits that: Python then raises no
    # KeyboardInterrupt, and the interrupt tests fail. Ctrl-C's default, for this process
    # and (a handler is reset to the default across exec) for the commands it starts.
    signal.signal(signal.SIGINT, signal.default_int_handler)

CliRunner = Callable[..., subprocess.CompletedProcess[str]]


@pytest.fixture(scope="session")
def problems_dir() -> Path:
    """The shipped scenario folder ``problems/``."""
    return ROOT / "problems"


@pytest.fixture(scope="session")
def run_cli() -> CliRunner:
    """``run_cli(*args, **popen_kwargs)``: ``python -m tamp ARGS`` in the repository root,
    text output captured, 60 s timeout; returns the CompletedProcess."""

    def run(*args: str | Path, **kwargs: Any) -> subprocess.CompletedProcess[str]:
        options: dict[str, Any] = {"capture_output": True, "text": True, "cwd": ROOT}
        options.update(kwargs)
        return subprocess.run(
            [sys.executable, "-m", "tamp", *map(str, args)], timeout=60, check=False, **options
        )

    return run


@pytest.fixture(scope="session", autouse=True)
def _compiled_shape_functions() -> None:
    """Build the compiled shape functions once, before the first test. A fresh machine's
    cache is empty, and every test process would otherwise run them interpreted while it
    compiles them in the background: on 2 idle cores the default suite took 525 s so, 278 s
    with the cache built (16 s to build it cold, well under a second to load it warm)."""
    from geometry.warm import build_cache

    build_cache(timeout_s=300.0)

"""Shared fixtures: the shipped problem files and a runner of the command line."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).parents[1]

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

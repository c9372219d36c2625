"""What the CLI writes: JSON documents, output files (atomic, never over an input) and the
live progress bars drawn from the library's stages."""

from __future__ import annotations

import argparse
import contextlib
import enum
import json
import math
import os
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, TextIO

from domain import InputError
from domain.plan import Plan
from domain.progress import reporting


def int_between(low: int, high: int | None = None) -> Callable[[str], int]:
    """An argparse type: an integer in [low, high] (no upper bound when ``high`` is None);
    ArgumentTypeError ("not an integer: …", "must be between …" / "must be >= …")
    otherwise."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
        if high is None and value < low:
            raise argparse.ArgumentTypeError(f"must be >= {low}, got {value}")
        if high is not None and not low <= value <= high:
            raise argparse.ArgumentTypeError(f"must be between {low} and {high}, got {value}")
        return value

    return parse


def info(args: argparse.Namespace, text: str) -> None:
    """An informational line on stderr, unless -q."""
    if not args.quiet:
        print(text, file=sys.stderr)


def plain(value: Any) -> Any:
    """``value`` as strict JSON data: numpy values as lists / numbers, enums by value,
    non-finite floats as null, anything else unknown as its text."""
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple | set | frozenset):
        return [plain(v) for v in value]
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if value is None or isinstance(value, bool | int | str):
        return value
    if isinstance(value, enum.Enum):
        return plain(value.value)
    if hasattr(value, "tolist"):
        return plain(value.tolist())
    return str(value)


def print_json(data: Any) -> None:
    print(json.dumps(plain(data), indent=1, allow_nan=False))


def same_file(a: str | Path, b: str | Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def refuse_inputs(outputs: Sequence[Path], inputs: Sequence[tuple[str, str | Path]]) -> None:
    """InputError when an output is one of the ``(role, path)`` inputs, also through a
    symbolic or hard link."""
    for out in outputs:
        for role, path in inputs:
            if same_file(out, path):
                raise InputError(
                    str(out), "", f"the output is the input {role} file {path}; not overwriting it"
                )


@contextlib.contextmanager
def writing(path: Path) -> Iterator[None]:
    """Turn an OSError while writing ``path`` into an InputError naming it (exit 2)."""
    try:
        yield
    except OSError as exc:
        raise InputError(str(path), "", exc.strerror or str(exc)) from exc


def write_bytes(path: Path, data: bytes) -> None:
    """Write an output file with :func:`domain.atomic.write_bytes_atomic` (atomically, through
    a symbolic link to its target, a device such as /dev/null in place); InputError naming
    ``path`` if it cannot be written."""
    from domain.atomic import write_bytes_atomic

    with writing(path):
        write_bytes_atomic(path, data)


def write_plan(plan: Plan, path: Path) -> None:
    """Write a plan file with :func:`domain.plan.save_plan` (as :func:`write_bytes`)."""
    from domain.plan import save_plan

    with writing(path):
        save_plan(plan, path)


class LiveBars:
    """A :class:`domain.progress.Reporter` drawing each stage as a tqdm bar on a terminal.

    Nested stages stack; a stage without a total shows its name and elapsed time, redrawn
    every half second so that a long engine search does not look frozen.
    """

    def __init__(self, stream: TextIO) -> None:
        from tqdm import tqdm

        self._tqdm = tqdm
        self.stream = stream
        self.bars: list[Any] = []
        self.lock = threading.Lock()
        self.stopped = threading.Event()
        self.ticker = threading.Thread(target=self._tick, name="dlotamp-progress", daemon=True)

    def __enter__(self) -> LiveBars:
        self.ticker.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stopped.set()
        self.ticker.join(timeout=2.0)
        with self.lock:
            bars, self.bars = self.bars, []
        for bar in reversed(bars):
            bar.close()

    def start(self, name: str, total: int | None) -> None:
        # without a total a bar means nothing: the stage's name and elapsed time instead
        fmt = "{desc} [{elapsed}]" if total is None else None
        bar = self._tqdm(
            total=total,
            desc=name,
            file=self.stream,
            leave=False,
            unit="",
            dynamic_ncols=True,
            bar_format=fmt,
        )
        with self.lock:
            self.bars.append(bar)

    def advance(self, n: int) -> None:
        with self.lock:
            bar = self.bars[-1] if self.bars else None
        if bar is not None:
            bar.update(n)

    def end(self) -> None:
        with self.lock:
            bar = self.bars.pop() if self.bars else None
        if bar is not None:
            bar.close()

    def _tick(self) -> None:
        while not self.stopped.wait(0.5):
            with self.lock:
                for bar in self.bars:
                    bar.refresh()


@contextlib.contextmanager
def progress(args: argparse.Namespace) -> Iterator[None]:
    """Draw the library's progress stages as live bars when stderr is a terminal (and not
    -q); otherwise draw nothing (at -v the stages' log lines tell each stage)."""
    if args.quiet or not sys.stderr.isatty():
        with reporting(None):
            yield
        return
    from tqdm.contrib.logging import logging_redirect_tqdm

    with LiveBars(sys.stderr) as bars, logging_redirect_tqdm(), reporting(bars):
        yield

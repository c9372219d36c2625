"""Progress of long work, reported by the library and drawn by whoever listens (the CLI).

The library never prints: a long stage is wrapped in :func:`stage`, which logs its start and
end at INFO and tells the reporter installed with :func:`reporting` (if any) how far it got.
The CLI installs a reporter that draws a live bar on a terminal and nothing otherwise;
library users install their own or none (then a stage costs one log line).

    with stage("certifying facts", total=len(facts)) as advance:
        for fact in facts:
            ...
            advance()
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from typing import Protocol

log = logging.getLogger("dlotamp.progress")


class Reporter(Protocol):
    """Receives progress: ``start`` once per stage, ``advance`` as it goes, ``end`` once."""

    def start(self, name: str, total: int | None) -> None: ...

    def advance(self, n: int) -> None: ...

    def end(self) -> None: ...


_REPORTER: ContextVar[Reporter | None] = ContextVar("dlotamp_progress", default=None)


@contextmanager
def reporting(reporter: Reporter | None) -> Iterator[None]:
    """Send the progress of the stages run inside this block to ``reporter``."""
    token = _REPORTER.set(reporter)
    try:
        yield
    finally:
        _REPORTER.reset(token)


@contextmanager
def stage(name: str, total: int | None = None) -> Iterator[Callable[..., None]]:
    """A named stage of long work with ``total`` units (None: unknown); yields
    ``advance(n=1)``. Nested stages are reported as they start and end."""
    reporter = _REPORTER.get()
    log.info("%s%s ...", name, f" ({total})" if total is not None else "")
    t0 = time.perf_counter()
    if reporter is not None:
        reporter.start(name, total)

    def advance(n: int = 1) -> None:
        if reporter is not None:
            reporter.advance(n)

    try:
        yield advance
    finally:
        if reporter is not None:
            reporter.end()
        log.info("%s done in %.2f s", name, time.perf_counter() - t0)

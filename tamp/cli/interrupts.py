"""Signals for the CLI: Ctrl-C and SIGTERM unwind the stack (so cleanup runs); a closed
stdout is recognised."""

from __future__ import annotations

import select
import signal
import sys
import threading
from types import FrameType
from typing import Any


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like Ctrl-C so that every ``finally`` runs."""


class Interrupts:
    """While active, Ctrl-C (SIGINT) raises KeyboardInterrupt and SIGTERM :class:`Terminated`
    in the main thread, so that cleanup (``finally`` blocks, engine processes) runs.

    A C extension may swallow the raise (casadi clears Python errors while it converts
    arguments), so after a signal the raise is repeated every :attr:`RETRY_S` seconds (by
    SIGALRM) until :meth:`settle`, but never while an interrupt is being handled: neither a
    repeat nor a second signal breaks into the cleanup the first one started. A SIGINT that
    is ignored (``nohup``, a background job) or handled by the caller stays so.
    """

    RETRY_S = 0.2

    def __init__(self) -> None:
        self.pending: type[KeyboardInterrupt] | None = None
        self.saved: dict[int, Any] = {}

    def __enter__(self) -> Interrupts:
        if threading.current_thread() is not threading.main_thread():
            return self  # signals are the main thread's
        if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            self.saved[signal.SIGINT] = signal.signal(signal.SIGINT, self._on_sigint)
        self.saved[signal.SIGTERM] = signal.signal(signal.SIGTERM, self._on_sigterm)
        self.saved[signal.SIGALRM] = signal.signal(signal.SIGALRM, self._retry)
        return self

    def __exit__(self, exc_type: type[BaseException] | None, *exc: object) -> None:
        pending = self.pending
        self.settle()
        for sig, handler in self.saved.items():
            signal.signal(sig, handler)
        if exc_type is None and pending is not None:
            raise pending  # swallowed all along: the work ended, the interrupt still holds

    def settle(self) -> None:
        """Stop repeating: the interrupt has arrived where it is handled."""
        if self.pending is not None:
            signal.setitimer(signal.ITIMER_REAL, 0)
            self.pending = None

    def _on_sigint(self, signum: int, frame: FrameType | None) -> None:
        self._received(KeyboardInterrupt)

    def _on_sigterm(self, signum: int, frame: FrameType | None) -> None:
        self._received(Terminated)

    def _received(self, kind: type[KeyboardInterrupt]) -> None:
        if self.pending is None or kind is Terminated:  # SIGTERM outranks Ctrl-C
            self.pending = kind
        signal.setitimer(signal.ITIMER_REAL, self.RETRY_S, self.RETRY_S)
        self._retry(signal.SIGALRM, None)

    def _retry(self, signum: int, frame: FrameType | None) -> None:
        if self.pending is not None and not handling_interrupt():
            raise self.pending


def handling_interrupt() -> bool:
    """True while an interrupt is being handled (an ``except`` or ``finally`` it entered, or
    an error raised there)."""
    exc = sys.exc_info()[1]
    while exc is not None:
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc = exc.__context__
    return False


def stdout_closed() -> bool:
    """True when stdout is a pipe (or socket) whose reader has gone."""
    try:
        poller = select.poll()
        poller.register(sys.stdout.fileno(), select.POLLOUT)
        return any(ev & (select.POLLERR | select.POLLHUP) for _, ev in poller.poll(0))
    except (OSError, ValueError, AttributeError):
        return False

"""The JSON Lines results file of a run: a header line, then one row per line, each written
as soon as its task finishes (append, flush, fsync), so a killed run loses nothing.

The first line is ``{"format": "dlotamp-results/1", ...}`` with what the run was asked
for; every further line is one :meth:`~tamp.suite.rows.Row.to_data`. One run at a time
writes a file (an exclusive lock; lines appended with ``O_APPEND``). A run resumed on the
file (:class:`ResultsWriter` with ``resume``) skips the tasks whose (problem file, planner,
seed) it already holds, except those of an ``error`` row, which run again; files are keyed
by their real path, a relative one resolved against the run's working directory (the
header's ``cwd``), so a run resumed from another directory finds them. A last line without
its newline or that is not JSON is a row torn by a kill mid-write: it is dropped (the file
is cut back to the last whole line) and its task runs again. An empty file (a run killed
before its header) starts afresh.
"""

from __future__ import annotations

import fcntl
import json
import logging
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from domain import InputError
from tamp.suite.rows import Row, row_from_data

log = logging.getLogger(__name__)

RESULTS_FORMAT = "dlotamp-results/1"
"""The ``format`` of the header line of a results file."""


@dataclass(frozen=True, slots=True)
class Results:
    """What a results file holds: its ``header`` (a dict), its ``rows`` in file order and
    ``whole_bytes``, the length of its whole lines (where a torn last line starts)."""

    header: dict[str, Any]
    rows: tuple[Row, ...]
    whole_bytes: int
    torn: bool

    @property
    def base(self) -> str | None:
        """The directory the rows' relative ``file`` paths are relative to: the run's
        working directory, which the header records (``cwd``); None for a file written
        before it did (its paths are then taken relative to the current directory)."""
        cwd = self.header.get("cwd")
        return cwd if isinstance(cwd, str) and os.path.isabs(cwd) else None

    def latest(self) -> tuple[Row, ...]:
        """One row per task (problem file, planner, seed): the last one written (a resumed
        run's retry of an ``error`` row, or a task a second run repeated), at the place of
        the task's first row."""
        last: dict[tuple[str, str, int], Row] = {}
        real: dict[str, str] = {}  # one path lookup per file, not per row
        for row in self.rows:
            if row.file not in real:
                real[row.file] = task_key(row.file, "", 0, self.base)[0]
            last[(real[row.file], row.planner, row.seed)] = row
        return tuple(last.values())


def task_key(file: str, planner: str, seed: int, base: str | None = None) -> tuple[str, str, int]:
    """What identifies a task across runs: (the problem file's real path, ``file``
    resolved against ``base`` or else the current directory, planner, seed)."""
    path = file if base is None else os.path.join(base, file)
    return (os.path.realpath(path), planner, seed)


def read_results(path: str | Path) -> Results:
    """Read a results file; a torn last line is left out (``torn`` True).

    Raises InputError naming the file and line for a missing or unreadable file, a header
    that is not ``dlotamp-results/1`` and a line that is not a row (a last line that is not
    JSON is a torn write, dropped; one that is JSON but not a valid row is an error).
    """
    source = str(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise InputError(source, "", exc.strerror or str(exc)) from exc
    return parse_results(raw, source)


def parse_results(raw: bytes, source: str) -> Results:
    """The :class:`Results` of a results file's bytes (see :func:`read_results`)."""
    lines = raw.split(b"\n")
    # a file that ends in a newline splits into its lines and one empty tail
    tail, lines = lines[-1], lines[:-1]
    whole = len(raw) - len(tail)
    torn = bool(tail)
    if not lines:
        raise InputError(source, "line 1", f"no {RESULTS_FORMAT} header line")
    header = _parse(lines[0], source, 1)
    if not isinstance(header, dict) or header.get("format") != RESULTS_FORMAT:
        raise InputError(source, "line 1", f"not a {RESULTS_FORMAT} header")
    rows = []
    for i, line in enumerate(lines[1:], start=2):
        try:
            data = _parse(line, source, i)
        except InputError:
            if i == len(lines) and not torn:
                # a kill between the row's bytes and its newline cannot happen (one write),
                # but a partial write that ended at a newline byte can: drop the last line
                log.warning("%s: dropping the unreadable last line %d", source, i)
                whole -= len(line) + 1
                torn = True
                break
            raise
        try:
            rows.append(row_from_data(data, f"line {i}"))
        except ValueError as exc:
            raise InputError(source, f"line {i}", str(exc).split(": ", 1)[-1]) from exc
    if tail:
        log.warning("%s: dropping a torn last line (%d bytes)", source, len(tail))
    return Results(header, tuple(rows), whole, torn)


def _parse(line: bytes, source: str, number: int) -> Any:
    try:
        return json.loads(line)
    except (ValueError, UnicodeDecodeError) as exc:
        raise InputError(source, f"line {number}", f"not JSON: {exc}") from None


class ResultsWriter:
    """Appends rows to a results file, one durable line each (a context manager), holding
    an exclusive lock on it.

    Entering opens the file (created if missing; ``O_APPEND``, so every line lands at the
    end) and takes an exclusive ``flock``: a second writer (another ``dlotamp bench`` on
    the same file) is refused with an InputError. A new run (``resume`` False, or a file
    that is empty or missing) truncates the file and writes ``header``; a resumed one reads
    the file under the lock (:attr:`resumed`), cuts a torn last line and appends after the
    whole ones. Raises InputError naming the file when it cannot be read or written.
    """

    def __init__(self, path: Path, header: dict[str, Any], resume: bool = False) -> None:
        self.path = path
        self.header = {"format": RESULTS_FORMAT, **header}
        self.resume = resume
        self.resumed: Results | None = None
        self.fd: int | None = None

    def __enter__(self) -> ResultsWriter:
        source = str(self.path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_APPEND | os.O_CLOEXEC, 0o644)
        except OSError as exc:
            raise InputError(source, "", exc.strerror or str(exc)) from exc
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise InputError(
                    source, "", "another dlotamp bench is writing this results file"
                ) from None
            raw = _read_all(fd)
            if self.resume and raw:
                self.resumed = parse_results(raw, source)
                os.ftruncate(fd, self.resumed.whole_bytes)
            else:
                os.ftruncate(fd, 0)
                self.fd = fd
                self._line(self.header)
        except OSError as exc:
            os.close(fd)
            raise InputError(source, "", exc.strerror or str(exc)) from exc
        except BaseException:
            os.close(fd)
            raise
        self.fd = fd
        return self

    def __exit__(self, *exc: object) -> None:
        if self.fd is not None:
            os.close(self.fd)  # releases the lock
            self.fd = None

    def write(self, row: Row) -> None:
        """Append ``row`` and make it durable before returning."""
        self._line(row.to_data())

    def _line(self, data: dict[str, Any]) -> None:
        assert self.fd is not None
        text = json.dumps(data, allow_nan=False, separators=(",", ":")) + "\n"
        try:
            # one write call per line (O_APPEND), so a kill leaves at most one torn line
            os.write(self.fd, text.encode())
            os.fsync(self.fd)
        except OSError as exc:
            raise InputError(str(self.path), "", exc.strerror or str(exc)) from exc


def _read_all(fd: int) -> bytes:
    os.lseek(fd, 0, os.SEEK_SET)
    chunks = []
    while chunk := os.read(fd, 1 << 20):
        chunks.append(chunk)
    return b"".join(chunks)

"""The JSON Lines results file of a run: a header line, then one row per line, each written
as soon as its task finishes (append, flush, fsync), so a killed run loses nothing.

The first line is ``{"format": "dlotamp-results/1", ...}`` with what the run was asked
for; every further line is one :meth:`~tamp.suite.rows.Row.to_data`. A run resumed on the
file (:func:`read_results` then :class:`ResultsWriter` with ``resume``) skips the tasks
whose (problem file, planner, seed) it already holds. A last line without its newline or
that does not parse is a row torn by a kill mid-write: it is dropped (the file is cut back
to the last whole line) and its task runs again.
"""

from __future__ import annotations

import json
import logging
import os
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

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


def read_results(path: str | Path) -> Results:
    """Read a results file; a torn last line is left out (``torn`` True).

    Raises InputError naming the file and line for a missing or unreadable file, a header
    that is not ``dlotamp-results/1`` and a line before the last that is not a row.
    """
    source = str(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise InputError(source, "", exc.strerror or str(exc)) from exc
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
            rows.append(row_from_data(_parse(line, source, i), f"line {i}"))
        except (InputError, ValueError) as exc:
            if i == len(lines) and not torn:
                # a kill between the row's bytes and its newline cannot happen (one write),
                # but a partial write that ended at a newline byte can: drop the last line
                log.warning("%s: dropping the unreadable last line %d", source, i)
                whole -= len(line) + 1
                torn = True
                break
            message = exc.message if isinstance(exc, InputError) else str(exc).split(": ", 1)[-1]
            raise InputError(source, f"line {i}", message) from exc
    if tail:
        log.warning("%s: dropping a torn last line (%d bytes)", source, len(tail))
    return Results(header, tuple(rows), whole, torn)


def _parse(line: bytes, source: str, number: int) -> Any:
    try:
        return json.loads(line)
    except (ValueError, UnicodeDecodeError) as exc:
        raise InputError(source, f"line {number}", f"not JSON: {exc}") from None


class ResultsWriter:
    """Appends rows to a results file, one durable line each (a context manager).

    A new run truncates the file and writes ``header``; a resumed one (``resume_from``, the
    file as :func:`read_results` read it) cuts a torn last line and appends after the
    whole ones. Raises InputError naming the file when it cannot be written.
    """

    def __init__(
        self, path: Path, header: dict[str, Any], resume_from: Results | None = None
    ) -> None:
        self.path = path
        self.header = {"format": RESULTS_FORMAT, **header}
        self.resume_from = resume_from
        self.handle: IO[bytes] | None = None

    def __enter__(self) -> ResultsWriter:
        try:
            if self.resume_from is None:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                self.handle = open(self.path, "wb")  # noqa: SIM115 - closed in __exit__
                self._line(self.header)
            else:
                self.handle = open(self.path, "r+b")  # noqa: SIM115 - closed in __exit__
                self.handle.truncate(self.resume_from.whole_bytes)
                self.handle.seek(self.resume_from.whole_bytes)
        except OSError as exc:
            raise InputError(str(self.path), "", exc.strerror or str(exc)) from exc
        return self

    def __exit__(self, *exc: object) -> None:
        if self.handle is not None:
            self.handle.close()
            self.handle = None

    def write(self, row: Row) -> None:
        """Append ``row`` and make it durable before returning."""
        self._line(row.to_data())

    def _line(self, data: dict[str, Any]) -> None:
        assert self.handle is not None
        text = json.dumps(data, allow_nan=False, separators=(",", ":")) + "\n"
        try:
            # one write call per line, so a kill leaves at most one torn line at the end
            self.handle.write(text.encode())
            self.handle.flush()
            os.fsync(self.handle.fileno())
        except OSError as exc:
            raise InputError(str(self.path), "", exc.strerror or str(exc)) from exc

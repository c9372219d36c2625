"""Which problem files a suite holds, and reading them before anything runs.

A suite is a problem file or a directory. A directory with an ``index.yaml`` (format
``dlotamp-suite/1``, written by ``dlotamp generate``) holds the files its index lists, in
the index's order; any other directory holds its ``*.yaml``, ``*.yml`` and ``*.json`` files
that are problems (plan files and bench results beside them are skipped), sorted by name.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from domain import InputError, load_problem
from domain.model import Problem
from domain.reading import read_document
from domain.schema import PROBLEM_FORMAT

SUITE_FORMAT = "dlotamp-suite/1"
"""The ``format`` of a suite's ``index.yaml``."""

INDEX_NAME = "index.yaml"


def suite_files(suites: Sequence[str | Path]) -> list[Path]:
    """The problem files of ``suites``, in suite order.

    Raises InputError for a missing path and for an index that is not a suite index (the
    field named) or lists a file that does not exist.
    """
    files: list[Path] = []
    for suite in suites:
        path = Path(suite)
        if path.is_dir() and (path / INDEX_NAME).is_file():
            files += index_files(path / INDEX_NAME)
        elif path.is_dir():
            candidates = sorted(p for p in path.iterdir() if p.suffix in (".yaml", ".yml", ".json"))
            files += [p for p in candidates if _is_problem_file(p)]
        elif path.is_file():
            files.append(path)
        else:
            raise InputError(str(suite), "", "no such problem file or suite directory")
    return files


def index_files(index: Path) -> list[Path]:
    """The files a suite index lists, relative to its directory.

    The index is ``{format: dlotamp-suite/1, problems: [{file: NAME, ...}, ...]}`` (the
    list may also be called ``files``, an entry's path ``path``; other entry fields, such as
    family, seed and expected, are the generator's and are not read here). Raises InputError
    naming the index and field when it is malformed or a listed file is missing.
    """
    data = read_document(index)
    if data.get("format") != SUITE_FORMAT:
        raise InputError(
            str(index), "format", f"expected {SUITE_FORMAT!r}, got {data.get('format')!r}"
        )
    key = "problems" if "problems" in data else "files"
    entries = data.get(key)
    if not isinstance(entries, list):
        raise InputError(str(index), key, "expected a list of problem files")
    files = []
    for i, entry in enumerate(entries):
        name = entry_file(entry)
        if name is None:
            raise InputError(str(index), f"{key}[{i}]", "expected a file name or {file: NAME}")
        path = index.parent / name
        if not path.is_file():
            raise InputError(str(index), f"{key}[{i}]", f"no such problem file {path}")
        files.append(path)
    return files


def entry_file(entry: Any) -> str | None:
    """The file a suite index entry names (``NAME`` or ``{file: NAME}``; ``path`` is read
    as ``file``), or None when it names none."""
    if isinstance(entry, str):
        return entry
    if isinstance(entry, dict):
        value = entry.get("file", entry.get("path"))
        return value if isinstance(value, str) else None
    return None


def _is_problem_file(path: Path) -> bool:
    """False for files of another dlotamp format (plans, bench results, a suite index) in
    a suite directory; everything else is kept, so that loading a broken problem reports it."""
    if path.suffix == ".jsonl":
        return False
    try:
        data = read_document(path)
    except InputError:
        return True
    fmt = data.get("format")
    return not (isinstance(fmt, str) and fmt.startswith("dlotamp-") and fmt != PROBLEM_FORMAT)


def load_suites(files: Sequence[Path]) -> list[Problem]:
    """Read and check every problem file of a run, without solving any shape.

    Returns the problems in order. Raises :class:`InputError` for the first file that is not
    a valid problem (the initial-state geometry is checked per task, in the worker).
    """
    return [load_problem(path, geometry=False) for path in files]

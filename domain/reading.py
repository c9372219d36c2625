"""The guarded reading of YAML / JSON files into plain data.

Whatever a file holds, reading it ends in plain data or in an :class:`InputError` naming the
file (and the field when there is one), quickly and in bounded memory. The limits, far
beyond any real problem or plan file:

- only regular files are read (never a FIFO, device or directory), of at most
  :data:`MAX_FILE_BYTES`;
- a file holds at most :data:`MAX_VALUES` values; containers (mappings and lists) nest at
  most :data:`MAX_DEPTH` levels;
- integer literals have at most :data:`MAX_INT_DIGITS` digits;
- mapping keys are strings, given once per mapping;
- YAML is read as JSON-compatible data: mappings, lists, strings, numbers, booleans and null.
  Other tags (``!!binary``, ``!!set``, ``!!timestamp``, ``!!python/...``) are refused; a
  date-like plain scalar is a string. YAML aliases (``*name``) are refused, so that a
  document cannot expand beyond its size ("billion laughs").
"""

from __future__ import annotations

import json
import os
import re
import stat
from collections import Counter
from pathlib import Path
from typing import Any

import yaml
import yaml.cyaml
from yaml.constructor import SafeConstructor
from yaml.resolver import Resolver

from domain.errors import InputError, field_path, short_repr

MAX_FILE_BYTES = 16 * 1024 * 1024
"""Largest problem or plan file read [bytes] (16 MiB)."""
MAX_DEPTH = 64
"""Deepest nesting of mappings and lists in a file (the top-level mapping is level 1)."""
MAX_INT_DIGITS = 100
"""Most digits of an integer literal (signs, underscores and base prefixes not counted)."""
MAX_VALUES = 250_000
"""Most values (mappings, lists and scalars) in a file."""


def read_document(path: str | Path) -> dict[str, Any]:
    """Read a YAML or JSON file (``.json``: strict JSON; otherwise YAML) into plain data.

    Returns the top-level mapping. Raises :class:`InputError` for a missing or unreadable
    path, a path that is not a regular file, a file over :data:`MAX_FILE_BYTES`, text that
    is not UTF-8 (a leading byte-order mark is allowed), an empty or unparsable document, a
    top level that is not a mapping, and for a document beyond the limits of this module
    (nesting, integer digits, non-string or duplicate keys, YAML tags and aliases).
    """
    source = str(path)
    raw = read_bytes(path, source)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(source, "", f"not UTF-8 text (byte {exc.start})") from exc
    if not text.strip():
        raise InputError(source, "", "file is empty")
    data = _load_json(source, text) if source.endswith(".json") else _load_yaml(source, text)
    if data is None:
        raise InputError(source, "", "file is empty")
    if not isinstance(data, dict):
        raise InputError(
            source, "", f"expected a mapping at the top level, got {type(data).__name__}"
        )
    check_plain_data(data, source)
    return data


def read_bytes(path: str | Path, source: str) -> bytes:
    """The bytes of the regular file ``path``; never opens a FIFO or device for reading."""
    try:
        _check_regular(source, os.stat(path))
        # O_NONBLOCK: should the path become a FIFO after the stat, open() does not wait
        # for a writer, and the fstat refuses it.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
        with os.fdopen(fd, "rb") as handle:
            _check_regular(source, os.fstat(handle.fileno()))
            raw = handle.read(MAX_FILE_BYTES + 1)
    except InputError:
        raise
    except (OSError, ValueError) as exc:  # ValueError: a NUL byte in the path
        reason = (exc.strerror if isinstance(exc, OSError) else None) or str(exc)
        raise InputError(source, "", f"cannot read file: {reason}") from exc
    if len(raw) > MAX_FILE_BYTES:
        raise InputError(source, "", f"file is larger than the limit of {_MIB} MiB")
    return raw


_MIB = MAX_FILE_BYTES // 2**20
_KINDS = {
    stat.S_IFDIR: "a directory",
    stat.S_IFIFO: "a FIFO (named pipe)",
    stat.S_IFCHR: "a character device",
    stat.S_IFBLK: "a block device",
    stat.S_IFSOCK: "a socket",
}


def _check_regular(source: str, info: os.stat_result) -> None:
    if not stat.S_ISREG(info.st_mode):
        kind = _KINDS.get(stat.S_IFMT(info.st_mode), "of an unknown kind")
        raise InputError(source, "", f"not a regular file: {kind}")
    if info.st_size > MAX_FILE_BYTES:
        message = f"file is larger than the limit of {_MIB} MiB ({info.st_size} bytes)"
        raise InputError(source, "", message)


class _LongInteger:
    """Stands for a JSON integer literal beyond :data:`MAX_INT_DIGITS` (never converted)."""

    def __init__(self, digits: int) -> None:
        self.digits = digits


class _DuplicateKeys(dict[str, Any]):
    """A JSON object that named ``key`` twice (the later value kept, as JSON does)."""

    key = ""


def _json_int(literal: str) -> int | _LongInteger:
    digits = len(literal.lstrip("-"))
    return _LongInteger(digits) if digits > MAX_INT_DIGITS else int(literal)


def _json_object(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out = dict(pairs)
    if len(out) == len(pairs):
        return out
    marked = _DuplicateKeys(out)
    marked.key = next(k for k, n in Counter(k for k, _ in pairs).items() if n > 1)
    return marked


def _load_json(source: str, text: str) -> Any:
    try:
        return json.loads(text, parse_int=_json_int, object_pairs_hook=_json_object)
    except json.JSONDecodeError as exc:
        raise InputError(
            source, "", f"not valid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}"
        ) from exc
    except RecursionError:
        # The C parser recurses per level; the position is found by a scan of the text.
        raise InputError(source, "", f"{_TOO_DEEP}{_deep_at(text)}") from None


_TOO_DEEP = f"nested deeper than the limit of {MAX_DEPTH} levels"
_TOO_MANY = f"more than the limit of {MAX_VALUES:,} values"


def _deep_field(loc: tuple[int | str, ...] | list[int | str]) -> str:
    """The start of the path to a too deep place: the whole path would be a line of ``[0]``."""
    return field_path(loc[:4]) + ("..." if len(loc) > 4 else "")


_JSON_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|[\[\]{}]', re.DOTALL)


def _deep_at(text: str) -> str:
    """`` at line L, column C`` of the first bracket beyond :data:`MAX_DEPTH` in JSON text."""
    depth = 0
    for match in _JSON_TOKEN.finditer(text):
        token = match.group()
        if token in "[{":
            depth += 1
            if depth > MAX_DEPTH:
                return _at(text, match.start())
        elif token in "]}":
            depth -= 1
    return ""


def _at(text: str, index: int) -> str:
    line = text.count("\n", 0, index) + 1
    return f" at line {line}, column {index - text.rfind(chr(10), 0, index)}"


def check_plain_data(data: Any, source: str) -> None:
    """Check that ``data`` keeps the limits of this module, without recursion.

    Returns None. Raises :class:`InputError` naming the field for more than
    :data:`MAX_VALUES` values, nesting deeper than :data:`MAX_DEPTH` (a cyclic structure
    included), a mapping key that is not a string, a duplicate key in a JSON object and an
    integer of more than :data:`MAX_INT_DIGITS` digits.
    """
    limit = 10**MAX_INT_DIGITS
    count = 1
    deepest: dict[int, int] = {}  # a container shared by many places: walked once per depth
    stack: list[tuple[Any, int, tuple[int | str, ...]]] = [(data, 1, ())]
    while stack:
        value, depth, loc = stack.pop()
        if not isinstance(value, dict | list | tuple):
            continue
        if depth > MAX_DEPTH:
            raise InputError(source, _deep_field(loc), _TOO_DEEP)
        if deepest.get(id(value), 0) >= depth:
            continue
        deepest[id(value)] = depth
        count += len(value)
        if count > MAX_VALUES:
            raise InputError(source, field_path(loc), _TOO_MANY)
        if isinstance(value, _DuplicateKeys):
            raise InputError(
                source, field_path((*loc, value.key)), f"duplicate key {short_repr(value.key)}"
            )
        if isinstance(value, dict) and not all(isinstance(key, str) for key in value):
            key = next(key for key in value if not isinstance(key, str))
            message = f"mapping keys must be strings, got {type(key).__name__} {short_repr(key)}"
            raise InputError(source, field_path(loc), message)
        items = value.items() if isinstance(value, dict) else enumerate(value)
        for key, item in items:
            if isinstance(item, dict | list | tuple):
                stack.append((item, depth + 1, (*loc, key)))
            elif isinstance(item, _LongInteger) or (
                isinstance(item, int) and not isinstance(item, bool) and abs(item) >= limit
            ):
                digits = item.digits if isinstance(item, _LongInteger) else None
                raise InputError(source, field_path((*loc, key)), _long_int(digits))


def _long_int(digits: int | None) -> str:
    if digits is None:
        return f"integer of more than {MAX_INT_DIGITS} digits, beyond the limit"
    return f"integer literal of {digits} digits is beyond the limit of {MAX_INT_DIGITS} digits"


_YAML = "tag:yaml.org,2002:"
_EXP_FLOAT = re.compile(r"^[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+$")
"""A float in exponent form without a dot (``1e-3``, ``5E+2``)."""
_SCALAR_TAGS = {f"{_YAML}{name}" for name in ("str", "int", "float", "bool", "null")}
_SCALARS = SafeConstructor()
_KEY_KINDS = {
    bool: "a boolean",
    int: "an integer",
    float: "a number",
    type(None): "null",
    list: "a list",
    dict: "a mapping",
}


class _PyEvents(yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser):
    def __init__(self, text: str) -> None:
        yaml.reader.Reader.__init__(self, text)
        yaml.scanner.Scanner.__init__(self)
        yaml.parser.Parser.__init__(self)


# libyaml, when present, parses some 25 times faster; the data are built in Python either way.
_Events: Any = yaml.cyaml.CParser if yaml.__with_libyaml__ else _PyEvents  # type: ignore[attr-defined]


class _GuardedBuilder(_Events, Resolver):
    """Builds plain data straight from the YAML events (no node graph), keeping the limits
    of this module as it goes and refusing with the field path and the line.

    Only the implicit types of JSON are resolved: a date-like or ``=`` plain scalar is a
    string and ``<<`` a plain key. Anchors are ignored; aliases are refused.
    """

    yaml_implicit_resolvers = {
        first: [(tag, regexp) for tag, regexp in resolvers if tag in _SCALAR_TAGS]
        for first, resolvers in Resolver.yaml_implicit_resolvers.items()
    }
    # YAML 1.1 needs a dot in a float (``1e-3`` would be a string); JSON and YAML 1.2 do not
    for _first in "+-0123456789":
        yaml_implicit_resolvers.setdefault(_first, []).insert(0, (f"{_YAML}float", _EXP_FLOAT))
    del _first

    def __init__(self, text: str, source: str) -> None:
        _Events.__init__(self, text)
        Resolver.__init__(self)
        self.source = source
        self.loc: list[int | str] = []
        self.count = 0

    def refuse(self, message: str, mark: Any, field: str | None = None) -> InputError:
        where = field_path(self.loc) if field is None else field
        return InputError(self.source, where, f"{message} (line {mark.line + 1})")

    def document(self) -> Any:
        """The data of the one document of the stream (None when there is none)."""
        self.get_event()
        data = None
        if not self.check_event(yaml.StreamEndEvent):
            self.get_event()
            data = self.value()
            self.get_event()
        if not self.check_event(yaml.StreamEndEvent):
            mark = self.peek_event().start_mark
            raise self.refuse("a second YAML document: a file holds one", mark, "")
        return data

    def value(self) -> Any:
        event = self.get_event()
        self.count += 1
        if self.count > MAX_VALUES:
            raise self.refuse(_TOO_MANY, event.start_mark)
        if isinstance(event, yaml.AliasEvent):
            message = f"YAML aliases (*{event.anchor}) are not supported: write the value out"
            raise self.refuse(message, event.start_mark)
        if isinstance(event, yaml.ScalarEvent):
            return self.scalar(event)
        is_list = isinstance(event, yaml.SequenceStartEvent)
        tag = event.tag
        if tag is None or tag == "!":
            tag = self.resolve(yaml.SequenceNode if is_list else yaml.MappingNode, None, True)
        if tag != _YAML + ("seq" if is_list else "map"):
            raise self.refuse(_unsupported_tag(tag), event.start_mark)
        if len(self.loc) + 1 > MAX_DEPTH:
            raise self.refuse(_TOO_DEEP, event.start_mark, _deep_field(self.loc))
        return self.sequence() if is_list else self.mapping()

    def sequence(self) -> list[Any]:
        out: list[Any] = []
        while not self.check_event(yaml.SequenceEndEvent):
            self.loc.append(len(out))
            out.append(self.value())
            self.loc.pop()
        self.get_event()
        return out

    def mapping(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        while not self.check_event(yaml.MappingEndEvent):
            event = self.peek_event()
            key = self.value()
            if not isinstance(key, str):
                raise self.refuse(
                    f"mapping keys must be strings, got {_key(event, key)}", event.start_mark
                )
            if key in out:
                raise self.refuse(
                    f"duplicate key {short_repr(key)}",
                    event.start_mark,
                    field_path([*self.loc, key]),
                )
            self.loc.append(key)
            out[key] = self.value()
            self.loc.pop()
        self.get_event()
        return out

    def scalar(self, event: Any) -> Any:
        tag = event.tag
        if tag is None or tag == "!":
            tag = self.resolve(yaml.ScalarNode, event.value, event.implicit)
        if tag == f"{_YAML}str":
            return event.value
        if tag not in _SCALAR_TAGS:
            raise self.refuse(_unsupported_tag(tag), event.start_mark)
        if tag == f"{_YAML}int":
            digits = re.sub(r"^[-+]?(0[box])?|[_:]", "", event.value)
            if len(digits) > MAX_INT_DIGITS:
                raise self.refuse(_long_int(len(digits)), event.start_mark)
        node = yaml.ScalarNode(tag, event.value, event.start_mark, event.end_mark)
        try:  # an explicit tag may sit on a bad value: ``!!int abc``, ``!!bool maybe``
            return SafeConstructor.yaml_constructors[tag](_SCALARS, node)
        except (ValueError, KeyError, IndexError) as exc:
            message = f"{short_repr(event.value)} is not a valid {tag.removeprefix(_YAML)}"
            raise self.refuse(message, event.start_mark) from exc


def _unsupported_tag(tag: str) -> str:
    short = "!!" + tag.removeprefix(_YAML) if tag.startswith(_YAML) else tag
    return (
        f"YAML tag {short_repr(short)} is not supported: dlotamp files hold mappings, lists, "
        "strings, numbers, booleans and null"
    )


def _key(event: Any, key: Any) -> str:
    """What a key that is not a string is, for the message."""
    kind = _KEY_KINDS.get(type(key), "a tagged value")
    if isinstance(event, yaml.ScalarEvent) and event.value:
        return f"{kind} {event.value[:20]} (quote the key to make it a string)"
    return kind


def _load_yaml(source: str, text: str) -> Any:
    builder = None
    try:
        builder = _GuardedBuilder(text, source)  # checks the characters already
        return builder.document()
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        if problem == "exceeded maximum nesting depth":  # libyaml's own limit, at 1000
            raise InputError(source, "", f"{_TOO_DEEP}{where}") from exc
        raise InputError(source, "", f"not valid YAML or JSON{where}: {problem}") from exc
    finally:
        if builder is not None:
            builder.dispose()

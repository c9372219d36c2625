"""The one error type for bad input files, and the reading of YAML / JSON text."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError


class InputError(ValueError):
    """A file that cannot be used, with the file, the field path and what is wrong.

    ``str(error)`` is the one-line message the CLI prints, e.g.
    ``problems/a.yaml: cables[1].grip_points[0].s: 4.5 is beyond the cable length 4.0``.
    """

    def __init__(self, source: str, field: str, message: str) -> None:
        self.source = source
        self.field = field
        self.message = message
        where = f"{source}: {field}" if field else source
        super().__init__(f"{where}: {message}")


def field_path(loc: tuple[int | str, ...]) -> str:
    """Render a location tuple such as ``('cables', 1, 's')`` as ``cables[1].s``."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


def from_validation_error(source: str, error: ValidationError) -> InputError:
    """The first error of a pydantic ``ValidationError`` as an :class:`InputError`."""
    errors = error.errors(include_url=False)
    first = errors[0]
    loc = tuple(first["loc"])
    if len(loc) > 3 and loc[0] == "action_sets" and loc[3] in _UNION_TAGS:
        loc = loc[:3] + loc[4:]  # pydantic names the union member: not a field of the file
    message = _MESSAGES.get(first["type"], first["msg"])
    if first["type"] not in ("missing", "extra_forbidden", "literal_error"):
        message = f"{message} (got {_show(first.get('input'))})"
    more = len(errors) - 1
    if more:
        message += f" (and {more} more error{'s' if more > 1 else ''})"
    return InputError(source, field_path(loc), message)


_UNION_TAGS = {"grasp", "clamp", "reposition", "release"}
_MESSAGES = {
    "missing": "required field is missing",
    "extra_forbidden": "unknown field",
    "model_type": "expected a mapping of fields",
}


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def read_document(path: str | Path) -> Any:
    """Read a YAML or JSON file (JSON is YAML) into plain Python data.

    Raises :class:`InputError` for a missing, unreadable, empty or unparsable file.
    """
    source = str(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise InputError(source, "", f"cannot read file: {exc.strerror or exc}") from exc
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(source, "", f"not UTF-8 text (byte {exc.start})") from exc
    if not text.strip():
        raise InputError(source, "", "file is empty")
    if source.endswith(".json"):
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise InputError(
                source, "", f"not valid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}"
            ) from exc
    else:
        data = _load_yaml(source, text)
    if data is None:
        raise InputError(source, "", "file is empty")
    if not isinstance(data, dict):
        raise InputError(
            source, "", f"expected a mapping at the top level, got {type(data).__name__}"
        )
    return data


class _UniqueKeyLoader(yaml.SafeLoader):
    """A safe loader that refuses a key given twice in one mapping (instead of keeping the
    last value silently)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r}", key_node.start_mark
                )
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def _load_yaml(source: str, text: str) -> Any:
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise InputError(source, "", f"not valid YAML or JSON{where}: {problem}") from exc

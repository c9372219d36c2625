"""The one error type for bad input (:class:`InputError`: file, field path, message) and
the conversion of pydantic's validation errors into it. Reading files within limits is
:mod:`domain.reading`."""

from __future__ import annotations

import re
import reprlib
from typing import Any

from pydantic import ValidationError

_MAX_TEXT = 300
"""Longest field path or message kept in an :class:`InputError` [characters]."""


class InputError(ValueError):
    """A file that cannot be used, with the file, the field path and what is wrong.

    ``str(error)`` is the one-line message the CLI prints, e.g.
    ``problems/a.yaml: cables[1].grip_points[0].s: 4.5 is beyond the cable length 4.0``.
    Line breaks in ``field`` and ``message`` are escaped and each is cut to a few hundred
    characters, so the message stays one line whatever the file held.
    """

    def __init__(self, source: str, field: str, message: str) -> None:
        self.source = source
        self.field = _one_line(field)
        self.message = _one_line(message)
        where = f"{source}: {self.field}" if self.field else source
        super().__init__(f"{where}: {self.message}")

    def __reduce__(self) -> tuple[type[InputError], tuple[str, str, str]]:
        return (InputError, (self.source, self.field, self.message))


def _one_line(text: str) -> str:
    """``text`` with control characters escaped (no line breaks), cut to :data:`_MAX_TEXT`."""
    text = text[: 2 * _MAX_TEXT]
    if not text.isprintable():
        text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
    return text if len(text) <= _MAX_TEXT else text[: _MAX_TEXT - 3] + "..."


_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def field_path(loc: tuple[int | str, ...] | list[int | str]) -> str:
    """Render a location such as ``('cables', 1, 's')`` as ``cables[1].s``.

    A key that is not a plain name (``'a b'``, a key with a line break) is shown quoted in
    brackets, shortened: ``stats['a b']``.
    """
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif _NAME.match(part):
            out += f".{part}" if out else part
        else:
            out += f"[{short_repr(part)}]"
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
        message = f"{message} (got {short_repr(first.get('input'))})"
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

_REPR = reprlib.Repr()
_REPR.maxlevel = 3
_REPR.maxstring = _REPR.maxother = _REPR.maxlong = 40
for _limit in ("maxlist", "maxtuple", "maxdict", "maxset", "maxfrozenset", "maxdeque"):
    setattr(_REPR, _limit, 6)


def short_repr(value: Any) -> str:
    """A short repr of ``value`` (at most 40 characters), built without the full repr: a
    value from a file may be huge or deeply shared."""
    try:
        text = _REPR.repr(value)
    except Exception:  # a repr that fails must not hide the error being reported
        text = f"<{type(value).__name__}>"
    return text if len(text) <= 40 else text[:37] + "..."

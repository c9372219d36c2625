"""Argument checks of the public API: the public function checks, a private one computes.

A wrong type raises :class:`ArgumentTypeError`, which is a ``TypeError`` and, so that code
written against the earlier ``ValueError`` keeps working, also a ``ValueError``. A value of
the right type outside its range raises ``ValueError``. Every message names the argument.
"""

from __future__ import annotations

import math
from numbers import Integral, Real
from typing import TypeVar

import numpy as np

T = TypeVar("T")


class ArgumentTypeError(TypeError, ValueError):
    """An argument of the wrong type (a ``TypeError``, also caught as ``ValueError``)."""


def require(value: object, cls: type[T], name: str, what: str | None = None) -> T:
    """``value`` itself when it is an instance of ``cls``; else :class:`ArgumentTypeError`
    saying that ``name`` must be ``what`` (default: "a <cls name>") and what it got."""
    if not isinstance(value, cls):
        expected = what or f"a {cls.__name__}"
        raise ArgumentTypeError(f"{name} must be {expected}, got {type(value).__name__}")
    return value


def optional(value: object, cls: type[T], name: str) -> T | None:
    """``value`` when it is None or an instance of ``cls``; else :class:`ArgumentTypeError`."""
    if value is None:
        return None
    return require(value, cls, name, f"a {cls.__name__} or None")


def numeric_array(value: object, expected: str) -> np.ndarray:
    """``value`` as a numpy array of numbers (any shape; the caller checks it);
    :class:`ArgumentTypeError` saying ``expected`` for anything that is not numbers."""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise ArgumentTypeError(f"{expected}, got {value!r:.80}") from exc
    if raw.dtype.kind not in "iuf":
        raise ArgumentTypeError(f"{expected}, got {value!r:.80}")
    return raw


def real_number(value: object, name: str) -> float:
    """``value`` as a finite float; a bool, a string or a non-number raises
    :class:`ArgumentTypeError`, NaN or ±inf ``ValueError``."""
    if type(value) is float:  # the common case, without the slower ABC check
        out = value
    elif isinstance(value, Real) and not isinstance(value, bool):
        out = float(value)
    else:
        raise ArgumentTypeError(f"{name} must be a real number, got {type(value).__name__}")
    if not math.isfinite(out):
        raise ValueError(f"{name} must be finite, got {out}")
    return out


def integer(value: object, name: str, low: int, high: int) -> int:
    """``value`` as an int in ``[low, high]``; a bool, a float or a non-number raises
    :class:`ArgumentTypeError`, a value out of range ``ValueError``."""
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise ArgumentTypeError(f"{name} must be an integer, got {type(value).__name__}")
    out = int(value)
    if not low <= out <= high:
        raise ValueError(f"{name} must be an integer in [{low}, {high}], got {out}")
    return out

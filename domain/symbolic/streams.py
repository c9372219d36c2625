"""The streams of the symbolic domain: what the geometric oracle may certify, declared as data.

Each :class:`Stream` maps symbolic inputs (problem ids of the given types) to one certified
fact, PDDLStream-style, for example ``safe_pair(r1, r2)``: "aligning references r1 and r2 in
one action set leaves every interlink slack and every segment slack". The symbolic model has
one predicate per stream, written as static facts; the oracle that evaluates them
(:mod:`tamp.symbolic.oracle`) is the planner's, not the domain's: the domain only names the
facts and their inputs.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Stream:
    """A stream: ``name``, the types of its ``inputs``, the ``fact`` it certifies in words,
    whether it needs shape solves (``geometric``; the others are reach checks) and whether
    its first two inputs are unordered (``symmetric``: one certificate stands for both
    orders, the model states both)."""

    name: str
    inputs: tuple[str, ...]
    fact: str
    geometric: bool = True
    symmetric: bool = False


_STREAMS = (
    Stream(
        "reach_grip",
        ("manipulator", "grip"),
        "(m, g): manipulator m reaches grip g where it rests in the initial state",
        geometric=False,
    ),
    Stream(
        "reach_clamp",
        ("manipulator", "clamp_site"),
        "(m, k): manipulator m reaches clamp k",
        geometric=False,
    ),
    Stream(
        "reach_lift",
        ("manipulator", "grip"),
        "(m, g): manipulator m reaches the lift pose of grip g",
        geometric=False,
    ),
    Stream("safe", ("reference",), "(r): aligning r alone from rest leaves the system valid"),
    Stream(
        "safe_pair",
        ("reference", "reference"),
        "(r1, r2): aligning r1 and r2 in one action set leaves the system valid",
        symmetric=True,
    ),
    Stream(
        "safe_after",
        ("reference", "reference"),
        "(r, r0): aligning r once r0 is clamped leaves the system valid",
    ),
    Stream(
        "safe_pair_after",
        ("reference", "reference", "reference"),
        "(r1, r2, r0): aligning r1 and r2 in one set once r0 is clamped is valid",
        symmetric=True,
    ),
    Stream("safe_lift", ("grip",), "(g): lifting grip g to its goal pose leaves the system valid"),
    Stream(
        "safe_beside",
        ("reference", "grip"),
        "(r, g): aligning r while grip g of a neighbour is at its lift pose is valid",
    ),
    Stream(
        "safe_lifting",
        ("reference", "grip"),
        "(r, g): aligning r while repositioning grip g of a neighbour in the same set to the "
        "reposition rule's target is valid",
    ),
    Stream(
        "safe_held",
        ("reference", "grip", "reference"),
        "(r, g, r0): aligning r while g is held at its target beside r0 is valid",
    ),
    Stream(
        "safe_release",
        ("grip", "reference"),
        "(g, r0): releasing g, held at its target beside r0, once the references flanking g "
        "are clamped is valid",
    ),
    Stream(
        "safe_next",
        ("grip", "reference", "reference"),
        "(g, r0, r): aligning r right after r0 in the reference chain of g, held at its "
        "target, with every earlier step of the chain clamped, is valid",
    ),
    Stream(
        "safe_done",
        ("grip", "reference"),
        "(g, r): releasing g once its reference chain up to r is clamped is valid",
    ),
)

STREAMS: dict[str, Stream] = {s.name: s for s in _STREAMS}
"""Stream name → :class:`Stream`, in the order the model declares their predicates."""

GEOMETRIC = frozenset(s.name for s in _STREAMS if s.geometric)
"""Streams that need shape solves (the others are cheap reach checks)."""


@dataclass(frozen=True, slots=True, order=True)
class Certificate:
    """A fact of stream ``stream`` on the problem ids ``args`` (e.g. ``safe_pair(c1r1, c2r1)``).

    The args of a symmetric stream are stored with the first two sorted
    (:meth:`of`), so that one certificate stands for both orders.
    """

    stream: str
    args: tuple[str, ...]

    @classmethod
    def of(cls, stream: str, args: tuple[str, ...]) -> Certificate:
        """The certificate of ``stream`` on ``args`` in canonical order. KeyError for an
        unknown stream name (a programming error)."""
        if STREAMS[stream].symmetric:
            args = (*sorted(args[:2]), *args[2:])
        return cls(stream, args)

    def orders(self) -> tuple[tuple[str, ...], ...]:
        """Every argument order this certificate states (both first-two orders of a
        symmetric stream, else its own)."""
        if self.stream in STREAMS and STREAMS[self.stream].symmetric:
            return (self.args, (self.args[1], self.args[0], *self.args[2:]))
        return (self.args,)

    def __str__(self) -> str:
        return f"{self.stream}({', '.join(self.args)})"

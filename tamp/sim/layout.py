"""How a cable is cut into MuJoCo elements (docs/simulation.md, "The scene").

A cable is cut at its interior supports into spans, each a ``cable`` composite of its own:
a support is a weld that holds position and orientation for good, so the pieces on its two
sides never act on each other through it, and a chain's cost grows with the cube of its
length (MuJoCo factorises a kinematic chain's mass matrix densely: 1.7 ms a step for two
41-element chains, 75 ms for two of 217, measured on ``bay-0-k2``). Element k of a span
of length ℓ cut into n is centred at start + k·ℓ/n, k = 0 … n: the first and last elements
overhang the span by half an element (their mass is halved and moved inside it when the
model is compiled), and a support or a clamp at a span's end holds an element at its centre.

The element length is the smaller of L/N (N the requested count) and the shortest piece
between the cable's supports and reference points over :data:`PIECE_ELEMENTS`: the sim's
error is second order in the element length over the piece (38 mm on a 1 m piece of
``paper_3x2`` with 5 elements, 8.9 mm with 10, 2.1 mm with 20). Each span's count is
then snapped (:func:`span_elements`) so that every support, reference point and grip point
lies on an element centre: a weld off a centre holds a rigid element at the wrong tangent
by κ·offset, a first-order error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from domain.model import Cable
from geometry.rotations import Array

SNAP_TOLERANCE = 0.1
"""A boundary condition within SNAP_TOLERANCE × ds of an element centre counts as on it."""
SNAP_RANGE = 2
"""A span's count is searched in [n, SNAP_RANGE·n]; when none puts every boundary
condition on a centre, the one with the smallest largest offset is taken."""
PIECE_ELEMENTS = 10
"""Elements at least on the shortest piece between supports and reference points."""
MAX_SPAN_ELEMENTS = 160
"""A span never has more elements than this (the cost of a chain is cubic in its length)."""


@dataclass(frozen=True, slots=True)
class Span:
    """A chain of ``elements`` + 1 elements, element k centred at ``start`` + k·ds."""

    prefix: str
    start: float
    length: float
    elements: int

    @property
    def ds(self) -> float:
        return self.length / self.elements

    @property
    def node_s(self) -> Array:
        """Arc lengths [m] of the element centres, start … start + length."""
        return self.start + np.arange(self.elements + 1, dtype=float) * self.ds

    def names(self) -> list[str]:
        """Body names of the elements, in arc-length order (MuJoCo's composite names)."""
        inner = [f"{self.prefix}B_{k}" for k in range(1, self.elements)]
        return [f"{self.prefix}B_first", *inner, f"{self.prefix}B_last"]


@dataclass(frozen=True, slots=True)
class CableLayout:
    """The spans of cable ``cable``; its elements are numbered along the cable, span after
    span (a support between two spans has an element of each centred on it)."""

    cable: str
    length: float
    spans: tuple[Span, ...]

    @property
    def elements(self) -> int:
        return sum(sp.elements for sp in self.spans)

    @property
    def node_s(self) -> Array:
        """Arc lengths [m] of every element centre, 0 … L (Σ (n + 1) values)."""
        return np.concatenate([sp.node_s for sp in self.spans])

    @property
    def node_ds(self) -> Array:
        """The element length [m] of every element, as :attr:`node_s`."""
        return np.concatenate([np.full(sp.elements + 1, sp.ds) for sp in self.spans])

    @property
    def first_nodes(self) -> list[int]:
        """The index of each span's first element (the root of its chain)."""
        return np.cumsum([0, *(sp.elements + 1 for sp in self.spans)])[:-1].tolist()

    def locate(self, s: Array | float) -> tuple[np.ndarray, Array]:
        """(element index, offset [m] from the element's body origin along its axis) of arc
        lengths ``s``; the body origin is the element's start, ds/2 before its centre. An
        arc length on a support between two spans goes to the span that starts there."""
        arr = np.atleast_1d(np.asarray(s, float))
        starts = np.array([sp.start for sp in self.spans])
        j = np.clip(np.searchsorted(starts, arr, side="right") - 1, 0, len(self.spans) - 1)
        ds = np.array([sp.ds for sp in self.spans])[j]
        count = np.array([sp.elements for sp in self.spans])[j]
        local = np.clip(np.rint((arr - starts[j]) / ds), 0, count).astype(int)
        base = np.array(self.first_nodes)[j]
        return base + local, arr - starts[j] - local * ds + 0.5 * ds


def bc_arcs(cable: Cable) -> list[float]:
    """Arc lengths [m] where a weld may hold ``cable``: supports, reference points, grips."""
    return sorted(
        {sp.s for sp in cable.supports}
        | {r.s for r in cable.reference_points}
        | {g.s for g in cable.grip_points}
    )


def snap_offset(length: float, elements: int, arcs: list[float]) -> float:
    """The largest distance, in element lengths (0 … 0.5), from an arc length of ``arcs``
    (measured from the span's start) to the nearest element centre of a span of ``length``
    cut into ``elements``."""
    ds = length / elements
    return max((abs(s / ds - round(s / ds)) for s in arcs), default=0.0)


def span_elements(length: float, arcs: list[float], minimum: int) -> int:
    """Elements of a span of ``length`` with welds at ``arcs`` (from its start): the smallest
    n in [minimum, SNAP_RANGE·minimum] (at most :data:`MAX_SPAN_ELEMENTS`) whose element
    centres lie within :data:`SNAP_TOLERANCE`·ds of every arc, or the n of that range with
    the smallest largest offset."""
    low = min(minimum, MAX_SPAN_ELEMENTS)
    best, best_offset = low, math.inf
    for n in range(low, min(SNAP_RANGE * minimum, MAX_SPAN_ELEMENTS) + 1):
        offset = snap_offset(length, n, arcs)
        if offset <= SNAP_TOLERANCE:
            return n
        if offset < best_offset - 1e-12:
            best, best_offset = n, offset
    return best


def shortest_piece(cable: Cable) -> float:
    """The shortest distance [m] between two of the cable's supports and reference points
    (the pieces of its goal state); L without two of them."""
    arcs = sorted({sp.s for sp in cable.supports} | {r.s for r in cable.reference_points})
    gaps = [b - a for a, b in zip(arcs[:-1], arcs[1:], strict=True) if b - a > 1e-9]
    return min(gaps, default=cable.length)


def cable_layout(cable: Cable, prefix: str, minimum: int) -> CableLayout:
    """The layout of ``cable`` with at least ``minimum`` elements (see the module)."""
    ds = min(cable.length / minimum, shortest_piece(cable) / PIECE_ELEMENTS)
    inner = sorted({sp.s for sp in cable.supports if 1e-9 < sp.s < cable.length - 1e-9})
    cuts = [0.0, *inner, cable.length]
    arcs = bc_arcs(cable)
    spans = []
    for j, (a, b) in enumerate(zip(cuts[:-1], cuts[1:], strict=True)):
        local = [s - a for s in arcs if a - 1e-9 <= s <= b + 1e-9]
        n = span_elements(b - a, local, max(2, math.ceil((b - a) / ds - 1e-9)))
        spans.append(Span(f"{prefix}S{j}", a, b - a, n))
    return CableLayout(cable.id, cable.length, tuple(spans))


def element_names(lay: CableLayout) -> list[str]:
    """Body names of the elements of ``lay``, in the order of :attr:`CableLayout.node_s`."""
    return [name for sp in lay.spans for name in sp.names()]

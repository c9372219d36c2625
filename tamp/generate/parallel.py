"""The skeleton the ``bay``, ``chain`` and ``scale`` families share: parallel cables hung in
bays, references clamped a little above the sag, interlinks between neighbours, and
manipulators around them. A family says only what differs (:class:`ParallelFamily`):
its ranges, its own draws, the references per bay and where its interlinks may go.

The draws are made in one order for every family, the order the suites were generated in:
cables, bays, length, spacing, span ratio, lift, the family's own draws, manipulators,
reach; then the cables' layout, the family's interlink places, the interlink lengths.
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from tamp.generate import Draft, Options
from tamp.generate.builder import ProblemData, drawn_or, load, require_goal_state, uniform
from tamp.generate.layout import (
    Candidate,
    Parallel,
    clamp_above,
    manipulators_around,
    parallel_cables,
    size_links,
    slots,
)


@dataclass(frozen=True, slots=True)
class Links:
    """Where a family's interlinks may go (``candidates``, in the order they are sized)
    and how many to keep at most (``limit``: None for every one that fits)."""

    candidates: Sequence[Candidate]
    limit: int | None = None


@dataclass(frozen=True, slots=True)
class Sketch:
    """A scenario being drawn, as a family's :meth:`ParallelFamily.links` sees it: the
    ``rng``, the problem ``data`` so far, the cables' ``layout``, the references' arc
    lengths ``arcs`` [m] and the drawn ``params``."""

    rng: random.Random
    data: ProblemData
    layout: Parallel
    arcs: list[float]
    params: dict[str, Any]


@dataclass(frozen=True)
class ParallelFamily:
    """What a family of parallel cables draws: ``cables``, ``bays`` and ``manipulators``
    ranges (inclusive, where the options give none), the ``spacing`` range [m] and the
    ``jitter`` of the cables' lengths (:func:`tamp.generate.layout.parallel_cables`)."""

    cables: tuple[int, int]
    bays: tuple[int, int]
    spacing: tuple[float, float]
    manipulators: tuple[int, int]
    jitter: float

    def draws(self, rng: random.Random, options: Options, bays: int) -> dict[str, Any]:
        """The family's own parameters, drawn after the lift (none by default)."""
        return {}

    def references(self, params: dict[str, Any]) -> list[int]:
        """The goal references of each bay."""
        return [1] * params["bays"]

    def flank(self, layout: Parallel, arcs: list[float]) -> float | None:
        """The flank [m] of :func:`~tamp.generate.layout.clamp_above` (None: none)."""
        return None

    def links(self, sketch: Sketch) -> Links:
        """Where the interlinks may go (adding the grips they need to ``sketch.data``)."""
        raise NotImplementedError

    def draft(self, rng: random.Random, name: str, options: Options) -> Draft:
        """A scenario of this family. Raises Reject for a draw whose initial or goal state
        breaks a rule."""
        k = options.cables if options.cables is not None else rng.randint(*self.cables)
        bays = options.bays if options.bays is not None else rng.randint(*self.bays)
        params: dict[str, Any] = {
            "cables": k,
            "bays": bays,
            "length": uniform(rng, "length"),
            "spacing": uniform(rng, self.spacing),
            "span_ratio": uniform(rng, (0.75, 0.9)),
            "lift": uniform(rng, (0.05, 0.3)),
            **self.draws(rng, options, bays),
            "manipulators": drawn_or(options.manipulators, rng, *self.manipulators),
            "reach": rng.random() < 0.5,
        }
        data = ProblemData(name)
        layout, drawn = parallel_cables(
            rng, data, k, bays, params["length"], params["spacing"], params["span_ratio"],
            self.jitter,
        )  # fmt: skip
        params.update(drawn)
        _, initial = load(data)
        arcs = slots(layout, self.references(params))
        clamp_above(data, layout, initial, arcs, params["lift"], flank=self.flank(layout, arcs))
        links = self.links(Sketch(rng, data, layout, arcs, params))
        params["interlinks"] = size_links(rng, data, links.candidates, limit=links.limit)
        manipulators_around(data, params["manipulators"], params["reach"])
        problem, _ = load(data)
        require_goal_state(problem)
        return Draft(data, params)

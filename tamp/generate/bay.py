"""The ``bay`` family: k parallel cables hung in bays between supports, references in each
bay clamped a little above the sag, neighbours interlinked at equal or shifted arc lengths
(paper Fig. 1, ``problems/paper_3x2.yaml``)."""

from __future__ import annotations

import random
from typing import Any

from tamp.generate import Draft, Options
from tamp.generate.builder import uniform
from tamp.generate.layout import Parallel, neighbour_candidates
from tamp.generate.parallel import Links, ParallelFamily, Sketch


class _Bay(ParallelFamily):
    def draws(self, rng: random.Random, options: Options, bays: int) -> dict[str, Any]:
        return {
            "references_per_bay": [float(rng.randint(1, 3)) for _ in range(bays)],
            "shifted": rng.random() < 0.5,
            "link_share": uniform(rng, (0.4, 0.8)),
        }

    def references(self, params: dict[str, Any]) -> list[int]:
        return [int(n) for n in params["references_per_bay"]]

    def flank(self, layout: Parallel, arcs: list[float]) -> float | None:
        return round(_step(layout, arcs) / 2, 4)

    def links(self, sketch: Sketch) -> Links:
        shift = round(_step(sketch.layout, sketch.arcs) / 4, 4) if sketch.params["shifted"] else 0.0
        return Links(
            neighbour_candidates(
                sketch.rng, sketch.layout, sketch.arcs, sketch.params["link_share"], shift
            )
        )


def _step(layout: Parallel, arcs: list[float]) -> float:
    """The shortest stretch of cable between two references (or a reference and an end)."""
    ends = [0.0, *arcs], [*arcs, layout.arc * layout.bays]
    return min(b - a for a, b in zip(*ends, strict=True))


BAY = _Bay(cables=(2, 8), bays=(2, 3), spacing=(0.15, 0.35), manipulators=(2, 4), jitter=0.15)


def bay(rng: random.Random, name: str, options: Options, seed: int) -> Draft:
    """A bay scenario: 2–8 cables (or ``options.cables``), 2–3 bays (``options.bays``), 1–3
    references per bay, 2–4 manipulators (``options.manipulators``) with or without reach
    balls. Raises Reject for a draw whose initial or goal state breaks a rule."""
    return BAY.draft(rng, name, options)

"""The ``scale`` family: many parallel cables (10–40) in bays, 40–100 interlinks between
neighbours, 4–8 manipulators: the size axis of a benchmark."""

from __future__ import annotations

import random
from typing import Any

from tamp.generate import Draft, Options
from tamp.generate.builder import drawn_or, r
from tamp.generate.parallel import Links, ParallelFamily, Sketch


class _Scale(ParallelFamily):
    def draws(self, rng: random.Random, options: Options, bays: int) -> dict[str, Any]:
        return {"target_interlinks": drawn_or(options.interlinks, rng, 40, 100)}

    def links(self, sketch: Sketch) -> Links:
        # places: each reference, and a quarter bay either side of it
        places = [r(s + d * sketch.layout.arc / 4) for s in sketch.arcs for d in (-1, 0, 1)]
        pairs = [
            (a, b, s)
            for a, b in zip(sketch.layout.ids, sketch.layout.ids[1:], strict=False)
            for s in places
        ]
        sketch.rng.shuffle(pairs)
        for a, _, s in pairs:
            if s not in sketch.arcs:
                sketch.data.grip(a, s)
        return Links([(a, s, b, s) for a, b, s in pairs], limit=sketch.params["target_interlinks"])


SCALE = _Scale(cables=(10, 40), bays=(2, 3), spacing=(0.15, 0.3), manipulators=(4, 8), jitter=0.1)


def scale(rng: random.Random, name: str, options: Options, seed: int) -> Draft:
    """A scale scenario: 10–40 cables (or ``options.cables``), 2–3 bays (``options.bays``)
    with one reference each, 40–100 interlinks (``options.interlinks``; fewer when the
    neighbours offer fewer places) at the references and between them, 4–8 manipulators
    (``options.manipulators``). Raises Reject for a draw whose initial or goal state breaks
    a rule."""
    return SCALE.draft(rng, name, options)

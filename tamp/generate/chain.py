"""The ``chain`` family: parallel cables, each tied to the next by several interlinks at
arc lengths of its own (not only at the references)."""

from __future__ import annotations

import random
from typing import Any

from tamp.generate import Draft, Options
from tamp.generate.builder import drawn_or, r
from tamp.generate.layout import Candidate
from tamp.generate.parallel import Links, ParallelFamily, Sketch


class _Chain(ParallelFamily):
    def draws(self, rng: random.Random, options: Options, bays: int) -> dict[str, Any]:
        return {
            "references_per_bay": [float(rng.randint(1, 2)) for _ in range(bays)],
            "links_per_pair": drawn_or(options.links_per_pair, rng, 2, 4),
        }

    def references(self, params: dict[str, Any]) -> list[int]:
        return [int(n) for n in params["references_per_bay"]]

    def links(self, sketch: Sketch) -> Links:
        supports = [b * sketch.layout.arc for b in range(sketch.layout.bays + 1)]
        length = sketch.params["length"]
        candidates: list[Candidate] = []
        for a, b in zip(sketch.layout.ids, sketch.layout.ids[1:], strict=False):
            count = 0
            while count < sketch.params["links_per_pair"]:
                s = sketch.rng.uniform(0.05, 0.95) * length
                other = min(length, max(0.0, s + sketch.rng.uniform(-0.15, 0.15)))
                if min(abs(s - x) for x in supports) < 0.1:
                    continue
                candidates.append((a, r(s), b, r(other)))
                sketch.data.grip(a, s)
                count += 1
        return Links(candidates)


CHAIN = _Chain(cables=(2, 5), bays=(1, 2), spacing=(0.15, 0.3), manipulators=(2, 4), jitter=0.1)


def chain(rng: random.Random, name: str, options: Options, seed: int) -> Draft:
    """A chain scenario: 2–5 cables (or ``options.cables``) in 1–2 bays (``options.bays``),
    1–2 references per bay, 2–4 interlinks (``options.links_per_pair``) between each cable
    and the next at drawn arc lengths (the second end up to 0.15 m further or back), 2–4
    manipulators (``options.manipulators``). Raises Reject for a draw whose initial or goal
    state breaks a rule."""
    return CHAIN.draft(rng, name, options)

"""The ``scale`` family: many parallel cables (10–40) in bays, 40–100 interlinks between
neighbours, 4–8 manipulators: the size axis of a benchmark."""

from __future__ import annotations

import random
from typing import Any

from tamp.generate import Draft, Options
from tamp.generate.builder import (
    ProblemData,
    drawn_or,
    load,
    r,
    require_goal_state,
    uniform,
)
from tamp.generate.layout import (
    clamp_above,
    manipulators_around,
    parallel_cables,
    size_links,
    slots,
)


def scale(rng: random.Random, name: str, options: Options, seed: int) -> Draft:
    """A scale scenario: 10–40 cables (or ``options.cables``), 2–3 bays (``options.bays``)
    with one reference each, 40–100 interlinks (``options.interlinks``; fewer when the
    neighbours offer fewer places) at the references and between them, 4–8 manipulators
    (``options.manipulators``). Raises Reject for a draw whose initial or goal state breaks
    a rule."""
    k = options.cables if options.cables is not None else rng.randint(10, 40)
    bays = options.bays if options.bays is not None else rng.randint(2, 3)
    params: dict[str, Any] = {
        "cables": k,
        "bays": bays,
        "length": uniform(rng, "length"),
        "spacing": uniform(rng, (0.15, 0.3)),
        "span_ratio": uniform(rng, (0.75, 0.9)),
        "lift": uniform(rng, (0.05, 0.3)),
        "target_interlinks": drawn_or(options.interlinks, rng, 40, 100),
        "manipulators": drawn_or(options.manipulators, rng, 4, 8),
        "reach": rng.random() < 0.5,
    }
    data = ProblemData(name)
    layout, drawn = parallel_cables(
        rng, data, k, bays, params["length"], params["spacing"], params["span_ratio"], 0.1
    )
    params.update(drawn)
    _, initial = load(data)
    arcs = slots(layout, [1] * bays)
    clamp_above(data, layout, initial, arcs, params["lift"], flank=None)
    # places: each reference, and a quarter bay either side of it
    places = [r(s + d * layout.arc / 4) for s in arcs for d in (-1, 0, 1)]
    pairs = [(a, b, s) for a, b in zip(layout.ids, layout.ids[1:], strict=False) for s in places]
    rng.shuffle(pairs)
    for a, _, s in pairs:
        if s not in arcs:
            data.grip(a, s)
    candidates = [(a, s, b, s) for a, b, s in pairs]
    params["interlinks"] = size_links(rng, data, candidates, limit=params["target_interlinks"])
    manipulators_around(data, params["manipulators"], params["reach"])
    problem, _ = load(data)
    require_goal_state(problem)
    return Draft(data, params)

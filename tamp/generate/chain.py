"""The ``chain`` family: parallel cables, each tied to the next by several interlinks at
arc lengths of its own (not only at the references)."""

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
    Candidate,
    clamp_above,
    manipulators_around,
    parallel_cables,
    size_links,
    slots,
)


def chain(rng: random.Random, name: str, options: Options, seed: int) -> Draft:
    """A chain scenario: 2–5 cables (or ``options.cables``) in 1–2 bays (``options.bays``),
    1–2 references per bay, 2–4 interlinks (``options.links_per_pair``) between each cable
    and the next at drawn arc lengths (the second end up to 0.15 m further or back), 2–4
    manipulators (``options.manipulators``). Raises Reject for a draw whose initial or goal
    state breaks a rule."""
    k = options.cables if options.cables is not None else rng.randint(2, 5)
    bays = options.bays if options.bays is not None else rng.randint(1, 2)
    params: dict[str, Any] = {
        "cables": k,
        "bays": bays,
        "length": uniform(rng, "length"),
        "spacing": uniform(rng, (0.15, 0.3)),
        "span_ratio": uniform(rng, (0.75, 0.9)),
        "lift": uniform(rng, (0.05, 0.3)),
        "references_per_bay": [float(rng.randint(1, 2)) for _ in range(bays)],
        "links_per_pair": drawn_or(options.links_per_pair, rng, 2, 4),
        "manipulators": drawn_or(options.manipulators, rng, 2, 4),
        "reach": rng.random() < 0.5,
    }
    data = ProblemData(name)
    layout, drawn = parallel_cables(
        rng, data, k, bays, params["length"], params["spacing"], params["span_ratio"], 0.1
    )
    params.update(drawn)
    _, initial = load(data)
    arcs = slots(layout, [int(n) for n in params["references_per_bay"]])
    clamp_above(data, layout, initial, arcs, params["lift"], flank=None)
    supports = [b * layout.arc for b in range(bays + 1)]
    candidates: list[Candidate] = []
    for a, b in zip(layout.ids, layout.ids[1:], strict=False):
        count = 0
        while count < params["links_per_pair"]:
            s = rng.uniform(0.05, 0.95) * params["length"]
            other = min(params["length"], max(0.0, s + rng.uniform(-0.15, 0.15)))
            if min(abs(s - x) for x in supports) < 0.1:
                continue
            candidates.append((a, r(s), b, r(other)))
            data.grip(a, s)
            count += 1
    params["interlinks"] = size_links(rng, data, candidates)
    manipulators_around(data, params["manipulators"], params["reach"])
    problem, _ = load(data)
    require_goal_state(problem)
    return Draft(data, params)

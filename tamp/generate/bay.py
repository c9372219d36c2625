"""The ``bay`` family: k parallel cables hung in bays between supports, references in each
bay clamped a little above the sag, neighbours interlinked at equal or shifted arc lengths
(paper Fig. 1, ``problems/paper_3x2.yaml``)."""

from __future__ import annotations

import random

from tamp.generate import Draft, Options
from tamp.generate.builder import ProblemData, drawn_or, load, require_goal_state, uniform
from tamp.generate.layout import (
    clamp_above,
    manipulators_around,
    neighbour_candidates,
    parallel_cables,
    size_links,
    slots,
)


def bay(rng: random.Random, name: str, options: Options, seed: int) -> Draft:
    """A bay scenario: 2–8 cables (or ``options.cables``), 2–3 bays (``options.bays``), 1–3
    references per bay, 2–4 manipulators (``options.manipulators``) with or without reach
    balls. Raises Reject for a draw whose initial or goal state breaks a rule."""
    k = options.cables if options.cables is not None else rng.randint(2, 8)
    bays = options.bays if options.bays is not None else rng.randint(2, 3)
    params: dict = {
        "cables": k,
        "bays": bays,
        "length": uniform(rng, "length"),
        "spacing": uniform(rng, (0.15, 0.35)),
        "span_ratio": uniform(rng, (0.75, 0.9)),
        "lift": uniform(rng, (0.05, 0.3)),
        "references_per_bay": [float(rng.randint(1, 3)) for _ in range(bays)],
        "shifted": rng.random() < 0.5,
        "link_share": uniform(rng, (0.4, 0.8)),
        "manipulators": drawn_or(options.manipulators, rng, 2, 4),
        "reach": rng.random() < 0.5,
    }
    data = ProblemData(name)
    layout, drawn = parallel_cables(
        rng, data, k, bays, params["length"], params["spacing"], params["span_ratio"], 0.15
    )
    params.update(drawn)
    _, initial = load(data)
    arcs = slots(layout, [int(n) for n in params["references_per_bay"]])
    step = min(b - a for a, b in zip([0.0, *arcs], [*arcs, layout.arc * bays], strict=True))
    clamp_above(data, layout, initial, arcs, params["lift"], flank=round(step / 2, 4))
    shift = round(step / 4, 4) if params["shifted"] else 0.0
    candidates = neighbour_candidates(rng, layout, arcs, params["link_share"], shift)
    params["interlinks"] = size_links(rng, data, candidates)
    manipulators_around(data, params["manipulators"], params["reach"])
    problem, _ = load(data)
    require_goal_state(problem)
    return Draft(data, params)

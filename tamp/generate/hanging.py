"""The ``hanging`` family: cables held by one support each, the far end free (a
clamped–free rod), references lifted into clamps, neighbours interlinked."""

from __future__ import annotations

import math
import random
from typing import Any

import numpy as np

from tamp.generate import Draft, Options
from tamp.generate.builder import ProblemData, load, r, require_goal_state, uniform
from tamp.generate.layout import Candidate, manipulators_around, size_links


def hanging(rng: random.Random, name: str, options: Options, seed: int) -> Draft:
    """A hanging scenario: 1–4 cables (or ``options.cables``) of 2–4 m, each held at s = 0
    by a support tilted 0–40° below horizontal, 1–2 references clamped where they hang but
    raised: the chord from the previous boundary condition turned 5–25° up and shortened to
    85–97 % (the tangent turned up alike), interlinks between neighbours
    at the references, 1–3 manipulators. Raises Reject for a draw whose initial or goal
    state breaks a rule (a long soft cable may have no equilibrium)."""
    k = options.cables if options.cables is not None else rng.randint(1, 4)
    params: dict[str, Any] = {
        "cables": k,
        "length": uniform(rng, (2.0, 4.0)),
        "bending_stiffness": uniform(rng, (1.0, 5.0)),
        "weight": uniform(rng, (0.5, 2.0)),
        "spacing": uniform(rng, (0.15, 0.3)),
        "tilt_deg": uniform(rng, (0.0, 40.0)),
        "references": rng.randint(1, 2),
        "raise_deg": uniform(rng, (5.0, 25.0)),
        "shrink": uniform(rng, (0.85, 0.97)),
        "manipulators": rng.randint(1, 3),
        "reach": rng.random() < 0.5,
    }
    data = ProblemData(name)
    tilt = math.radians(params["tilt_deg"])
    tangent = (math.cos(tilt), 0.0, -math.sin(tilt))
    ids = []
    for i in range(k):
        support = [(0.0, (0.0, r(i * params["spacing"]), 1.0), tangent)]
        ids.append(
            data.cable(params["length"], params["bending_stiffness"], params["weight"], support)
        )
    _, initial = load(data)
    length = params["length"]
    arcs = [r(length * (j + 1) / (params["references"] + 0.5)) for j in range(params["references"])]
    for cid in ids:
        previous, prev_s = (
            np.array(data.cables[ids.index(cid)]["supports"][0]["pose"]["position"]),
            0.0,
        )
        for s in arcs:
            p = initial.shapes[cid].pose(s)
            chord = p.position - previous
            size = min(float(np.linalg.norm(chord)), 0.95 * (s - prev_s)) * params["shrink"]
            turn = _raise(chord, math.radians(params["raise_deg"]))
            position = previous + size * turn
            data.reference(cid, s, position, _raise(p.tangent, math.radians(params["raise_deg"])))
            data.grip(cid, s - 0.25 * arcs[0])
            previous, prev_s = position, s
    candidates: list[Candidate] = [
        (a, s, b, s) for a, b in zip(ids, ids[1:], strict=False) for s in arcs
    ]
    params["interlinks"] = size_links(rng, data, candidates)
    manipulators_around(data, params["manipulators"], params["reach"])
    problem, _ = load(data)
    require_goal_state(problem)
    return Draft(data, params)


def _raise(direction: np.ndarray, angle: float) -> np.ndarray:
    """The unit vector of ``direction`` turned ``angle`` rad up, in its vertical plane."""
    d = direction / np.linalg.norm(direction)
    horizontal = math.hypot(d[0], d[1])
    pitch = math.atan2(d[2], horizontal) + angle
    heading = math.atan2(d[1], d[0])
    return np.array(
        [math.cos(pitch) * math.cos(heading), math.cos(pitch) * math.sin(heading), math.sin(pitch)]
    )

"""The ``crossing`` family: cables at angles to one another in plan view, at different
heights, interlinked where they pass closest; clamps moved sideways and up with turned
tangents, so goal shapes are not planar (the 3D solver's work)."""

from __future__ import annotations

import math
import random
from typing import Any

import numpy as np

from tamp.generate import Draft, Options
from tamp.generate.builder import ProblemData, load, r, require_goal_state, uniform
from tamp.generate.layout import Candidate, manipulators_around, size_links

SAMPLES = 41
"""Arc-length samples per cable when looking for the closest pass of two cables."""


def crossing(rng: random.Random, name: str, options: Options, seed: int) -> Draft:
    """A crossing scenario: 2–4 cables (or ``options.cables``), one bay each, headings
    spread over ±45°, support heights 0.1–0.25 m apart, 1–2 references per cable clamped up
    to ±0.2 m sideways and 0.05–0.3 m up with the tangent turned up to ±20° in heading and
    ±15° in pitch, an interlink at the closest pass of every pair that can have one, 2–3
    manipulators. Raises Reject for a draw whose initial or goal state breaks a rule."""
    k = options.cables if options.cables is not None else rng.randint(2, 4)
    params: dict[str, Any] = {
        "cables": k,
        "length": uniform(rng, "length"),
        "bending_stiffness": uniform(rng, "bending_stiffness"),
        "weight": uniform(rng, "weight"),
        "span_ratio": uniform(rng, (0.75, 0.9)),
        "height_step": uniform(rng, (0.1, 0.25)),
        "headings_deg": [r(-45 + 90 * (i + rng.uniform(0.2, 0.8)) / k) for i in range(k)],
        "references": rng.randint(1, 2),
        "manipulators": rng.randint(2, 3),
        "reach": rng.random() < 0.5,
    }
    data = ProblemData(name)
    length = params["length"]
    half = params["span_ratio"] * length / 2
    ids = []
    for i, heading in enumerate(params["headings_deg"]):
        u = np.array([math.cos(math.radians(heading)), math.sin(math.radians(heading)), 0.0])
        centre = np.array([rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), 1.0])
        centre[2] += i * params["height_step"]
        ends = [(0.0, centre - half * u, u), (length, centre + half * u, u)]
        ids.append(data.cable(length, params["bending_stiffness"], params["weight"], ends))
    _, initial = load(data)
    n_refs = params["references"]
    for cid in ids:
        for j in range(n_refs):
            s = r(length * (j + 1) / (n_refs + 1) + rng.uniform(-0.1, 0.1) * length / (n_refs + 1))
            p = initial.shapes[cid].pose(s)
            side = np.cross([0.0, 0.0, 1.0], p.tangent)
            side /= np.linalg.norm(side)
            offset = rng.uniform(-0.2, 0.2) * side + np.array([0, 0, rng.uniform(0.05, 0.3)])
            tangent = _turned(p.tangent, rng.uniform(-20, 20), rng.uniform(-15, 15))
            data.reference(cid, s, p.position + offset, tangent)
    arcs = np.linspace(0.05 * length, 0.95 * length, SAMPLES)
    candidates: list[Candidate] = []
    for i, a in enumerate(ids):
        for b in ids[i + 1 :]:
            pa, pb = initial.shapes[a].points(arcs), initial.shapes[b].points(arcs)
            gaps = np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2)
            ia, ib = np.unravel_index(int(np.argmin(gaps)), gaps.shape)
            candidates.append((a, r(arcs[ia]), b, r(arcs[ib])))
            data.grip(a, arcs[ia])
            data.grip(b, arcs[ib])
    params["interlinks"] = size_links(rng, data, candidates)
    manipulators_around(data, params["manipulators"], params["reach"])
    problem, _ = load(data)
    require_goal_state(problem)
    return Draft(data, params)


def _turned(tangent: np.ndarray, heading_deg: float, pitch_deg: float) -> np.ndarray:
    """``tangent`` turned by ``heading_deg`` about +z, then by ``pitch_deg`` up."""
    yaw = math.atan2(tangent[1], tangent[0]) + math.radians(heading_deg)
    pitch = math.atan2(tangent[2], math.hypot(tangent[0], tangent[1])) + math.radians(pitch_deg)
    return np.array(
        [math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw), math.sin(pitch)]
    )

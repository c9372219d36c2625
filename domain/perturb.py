"""A problem with every physical parameter and pose moved by a tiny relative amount: on one
machine, a stand-in for another machine's last bits (CPU, libm, compiler), used to check that
answers do not hinge on them (tests/test_reproducible.py, bench/reproducibility.py). Arc
lengths and cable lengths stay exact (a support at ``s = L`` must stay at the end);
everything the solver and the checks compute from is moved."""

from __future__ import annotations

import random
from dataclasses import replace

import numpy as np

from domain.model import Problem
from geometry import Pose


def perturbed(problem: Problem, rel: float = 1e-12, seed: int = 0) -> Problem:
    """``problem`` with every stiffness, weight, interlink length and every coordinate of
    every pose (positions and tangents of supports, clamps and manipulators) multiplied by
    ``1 ± rel`` (signs drawn from ``seed``), rolls moved by ``± rel`` rad."""
    rng = random.Random(seed)

    def f(x: float) -> float:
        return float(x) * (1.0 + rel * rng.choice((-1.0, 1.0)))

    def pose(p: Pose) -> Pose:
        return Pose(
            np.array([f(x) for x in p.position]),
            np.array([f(x) for x in p.tangent]),
            p.roll + rel * rng.choice((-1.0, 1.0)),
        )

    cables = tuple(
        replace(
            c,
            bending_stiffness=f(c.bending_stiffness),
            torsional_stiffness=f(c.torsional_stiffness),
            weight=f(c.weight),
            supports=tuple(replace(s, pose=pose(s.pose)) for s in c.supports),
        )
        for c in problem.cables
    )
    return replace(
        problem,
        cables=cables,
        clamps=tuple(replace(k, pose=pose(k.pose)) for k in problem.clamps),
        manipulators=tuple(replace(m, pose=pose(m.pose)) for m in problem.manipulators),
        interlinks=tuple(replace(link, length=f(link.length)) for link in problem.interlinks),
    )

"""Ensembles of perturbed problems for robust validation and planning (docs/robustness.md).

An :class:`~domain.model.Uncertainty` says how far each parameter may be off. An ensemble
is a tuple of :class:`Member` problems drawn from it: first the **corners** of the global
scalings (every cable's EI at its low or its high end × every cable's w at its low or high
end, every interlink at its shortest; GJ, clamps and grips nominal), then K **samples**
drawn with a seeded generator: for each cable EI, GJ and w independently and uniformly in
nominal · (1 ± tolerance), each interlink length in length ± tolerance, each clamp
coordinate in position ± tolerance, each grip's arc length in s ± tolerance (clipped to the
cable). The same problem, uncertainty, K and seed give the same ensemble on any machine.

A member keeps its :class:`Draw` (what was changed, by how much), so that a failure can be
traced to one parameter: :meth:`Member.only` is the member with every other parameter
nominal. Members are frozen data and pickle (they cross process boundaries).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, replace

import numpy as np

from domain.model import Cable, CableUncertainty, Clamp, GripPoint, Problem, Uncertainty
from geometry import Pose

PARAMETERS = (
    "bending_stiffness",
    "torsional_stiffness",
    "weight",
    "interlink_length",
    "clamp_position",
    "grip_position",
)
"""The parameters an :class:`~domain.model.Uncertainty` perturbs, as the file names them."""

SHORT = {
    "bending_stiffness": "EI",
    "torsional_stiffness": "GJ",
    "weight": "w",
    "interlink_length": "interlink length",
    "clamp_position": "clamp position",
    "grip_position": "grip position",
}
"""Short names of :data:`PARAMETERS` for messages."""


def default_uncertainty() -> Uncertainty:
    """What ``--robust`` assumes of a problem without an ``uncertainty`` block: EI ± 20 %,
    w ± 5 %, everything else nominal (docs/format.md)."""
    return Uncertainty(cables=CableUncertainty(bending_stiffness=0.2, weight=0.05))


class MemberKind(enum.Enum):
    """A corner of the global scalings, a seeded sample of the per-cable parameters, or the
    nominal problem itself (as a robust replay runs it beside the members)."""

    NOMINAL = "nominal"
    CORNER = "corner"
    SAMPLE = "sample"


@dataclass(frozen=True, slots=True)
class Draw:
    """The changes of one member, as data.

    ``cables``: (cable id, EI factor, GJ factor, w factor) per cable; ``interlinks``:
    (interlink id, length change [m]); ``clamps``: (clamp id, position change (dx, dy,
    dz) [m]); ``grips``: (grip id, arc length change [m]). Missing ids are unchanged.
    """

    cables: tuple[tuple[str, float, float, float], ...] = ()
    interlinks: tuple[tuple[str, float], ...] = ()
    clamps: tuple[tuple[str, tuple[float, float, float]], ...] = ()
    grips: tuple[tuple[str, float], ...] = ()

    def only(self, parameter: str) -> Draw:
        """This draw with every parameter but ``parameter`` (one of :data:`PARAMETERS`)
        nominal. ValueError for another name."""
        if parameter not in PARAMETERS:
            raise ValueError(f"unknown parameter {parameter!r}; known: {', '.join(PARAMETERS)}")
        col = {"bending_stiffness": 1, "torsional_stiffness": 2, "weight": 3}.get(parameter)
        cables: tuple[tuple[str, float, float, float], ...] = ()
        if col is not None:
            cables = tuple(
                (c[0], *(float(c[j]) if j == col else 1.0 for j in (1, 2, 3)))  # type: ignore[misc]
                for c in self.cables
            )
        return Draw(
            cables=cables,
            interlinks=self.interlinks if parameter == "interlink_length" else (),
            clamps=self.clamps if parameter == "clamp_position" else (),
            grips=self.grips if parameter == "grip_position" else (),
        )

    def changed(self) -> tuple[str, ...]:
        """The parameters this draw moves away from nominal, in :data:`PARAMETERS` order."""
        out = []
        for j, name in enumerate(PARAMETERS[:3], start=1):
            if any(c[j] != 1.0 for c in self.cables):
                out.append(name)
        if any(d != 0.0 for _, d in self.interlinks):
            out.append("interlink_length")
        if any(any(x != 0.0 for x in d) for _, d in self.clamps):
            out.append("clamp_position")
        if any(d != 0.0 for _, d in self.grips):
            out.append("grip_position")
        return tuple(out)


@dataclass(frozen=True, slots=True)
class Member:
    """One perturbed problem of an ensemble: ``name`` says which ("corner EI low, w high",
    "sample 3"), ``draw`` what changed and ``problem`` is the result (same name and ids as
    the nominal problem, so the same plan replays on it)."""

    name: str
    kind: MemberKind
    draw: Draw
    problem: Problem

    def only(self, parameter: str, nominal: Problem) -> Member:
        """The member with only ``parameter`` perturbed (the others at ``nominal``)."""
        draw = self.draw.only(parameter)
        return Member(
            f"{self.name}, {SHORT[parameter]} only", self.kind, draw, apply_draw(nominal, draw)
        )


def apply_draw(problem: Problem, draw: Draw) -> Problem:
    """``problem`` with the changes of ``draw``; its uncertainty block is kept as it is."""
    factors = {c[0]: c[1:] for c in draw.cables}
    grips = dict(draw.grips)
    cables = tuple(_cable(c, factors.get(c.id, (1.0, 1.0, 1.0)), grips) for c in problem.cables)
    lengths = dict(draw.interlinks)
    interlinks = tuple(
        replace(link, length=link.length + lengths[link.id]) if link.id in lengths else link
        for link in problem.interlinks
    )
    moves = dict(draw.clamps)
    clamps = tuple(_clamp(k, moves[k.id]) if k.id in moves else k for k in problem.clamps)
    return replace(problem, cables=cables, interlinks=interlinks, clamps=clamps)


def _cable(cable: Cable, factors: tuple[float, float, float], grips: dict[str, float]) -> Cable:
    ei, gj, w = factors
    supports = {round(sp.s, 9) for sp in cable.supports}
    moved = []
    for g in cable.grip_points:
        s = min(max(g.s + grips.get(g.id, 0.0), 0.0), cable.length)
        moved.append(g if round(s, 9) in supports else GripPoint(g.id, s))
    return replace(
        cable,
        bending_stiffness=cable.bending_stiffness * ei,
        torsional_stiffness=cable.torsional_stiffness * gj,
        weight=cable.weight * w,
        grip_points=tuple(sorted(moved, key=lambda g: g.s)),
    )


def _clamp(clamp: Clamp, delta: tuple[float, float, float]) -> Clamp:
    p = clamp.pose
    return Clamp(clamp.id, Pose(p.position + np.asarray(delta), p.tangent, p.roll))


def corners(problem: Problem, uncertainty: Uncertainty) -> tuple[Member, ...]:
    """The corners of the global scalings: EI low / high × w low / high for every cable at
    once (each cable by its own tolerance), interlinks at their shortest. A tolerance of 0
    gives one side only, so there are 1, 2 or 4 corners."""
    links = tuple((link.id, -uncertainty.interlink_length) for link in problem.interlinks)
    tols = [uncertainty.of(c.id) for c in problem.cables]
    ei_sides = (-1.0, 1.0) if any(t.bending_stiffness for t in tols) else (0.0,)
    w_sides = (-1.0, 1.0) if any(t.weight for t in tols) else (0.0,)
    out = []
    for ei in ei_sides:
        for w in w_sides:
            draw = Draw(
                cables=tuple(
                    (
                        c.id,
                        1.0 + ei * uncertainty.of(c.id).bending_stiffness,
                        1.0,
                        1.0 + w * uncertainty.of(c.id).weight,
                    )
                    for c in problem.cables
                ),
                interlinks=links if uncertainty.interlink_length else (),
            )
            parts = [f"EI {'low' if ei < 0 else 'high'}"] if ei else []
            parts += [f"w {'low' if w < 0 else 'high'}"] if w else []
            if uncertainty.interlink_length:
                parts.append(f"interlinks -{uncertainty.interlink_length:g} m")
            name = f"corner {', '.join(parts) or 'nominal'}"
            out.append(Member(name, MemberKind.CORNER, draw, apply_draw(problem, draw)))
    return tuple(out)


def samples(
    problem: Problem, uncertainty: Uncertainty, count: int, seed: int
) -> tuple[Member, ...]:
    """``count`` seeded samples of the per-cable parameters, interlink lengths, clamp and
    grip positions (uniform within the tolerances). Every value is drawn whatever the
    tolerance (a tolerance of 0 scales it to nothing), so a sample depends on the seed and
    the problem's ids only. ValueError for ``count`` < 0."""
    if count < 0:
        raise ValueError(f"count must be >= 0, got {count}")
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        cables = []
        for c in problem.cables:
            tol = uncertainty.of(c.id)
            u = rng.uniform(-1.0, 1.0, 3)
            cables.append(
                (
                    c.id,
                    1.0 + float(u[0]) * tol.bending_stiffness,
                    1.0 + float(u[1]) * tol.torsional_stiffness,
                    1.0 + float(u[2]) * tol.weight,
                )
            )
        links = tuple(
            (link.id, float(rng.uniform(-1.0, 1.0)) * uncertainty.interlink_length)
            for link in problem.interlinks
        )
        clamps = tuple(
            (k_.id, _triple(rng.uniform(-1.0, 1.0, 3) * uncertainty.clamp_position))
            for k_ in problem.clamps
        )
        grips = tuple(
            (g.id, float(rng.uniform(-1.0, 1.0)) * uncertainty.grip_position)
            for c in problem.cables
            for g in c.grip_points
        )
        draw = Draw(tuple(cables), links, clamps, grips)
        out.append(Member(f"sample {k}", MemberKind.SAMPLE, draw, apply_draw(problem, draw)))
    return tuple(out)


def _triple(x: np.ndarray) -> tuple[float, float, float]:
    return (float(x[0]), float(x[1]), float(x[2]))


def ensemble(
    problem: Problem, uncertainty: Uncertainty | None = None, members: int = 16, seed: int = 0
) -> tuple[Member, ...]:
    """The corners, then ``members`` seeded samples, of ``uncertainty`` (default: the
    problem's block, else :func:`default_uncertainty`)."""
    u = uncertainty or problem.uncertainty or default_uncertainty()
    return corners(problem, u) + samples(problem, u, members, seed)

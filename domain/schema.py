"""The problem and plan file formats as pydantic models: types, required fields, no extras.

These models only check the *shape* of a file; the rules that relate fields to each other
(ids, arc lengths, clamps) live in :mod:`domain.problem_io`. Every field carries a
description with its unit; the user reference is ``docs/format.md``. The JSON Schema
published in ``docs/schema/`` is generated from them: ``python -m domain.schema DIR``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

from domain.atomic import write_text_atomic

PROBLEM_FORMAT = "dlotamp-problem/1"
PLAN_FORMAT = "dlotamp-plan/1"

BOUND = 1.0e6
"""Largest magnitude [SI units] of any number in a file: far beyond any real installation,
small enough that squares and cubes of it stay finite."""
Coordinate = Annotated[float, Field(ge=-BOUND, le=BOUND)]
Vec3 = Annotated[list[Coordinate], Field(min_length=3, max_length=3)]
Positive = Annotated[float, Field(gt=0, le=BOUND)]
NonNegative = Annotated[float, Field(ge=0, le=BOUND)]
MAX_POSITION_TOLERANCE = 0.5
"""Largest absolute tolerance [m] of the ``uncertainty`` block: beyond it a clamp or grip is
not uncertain but somewhere else."""
Relative = Annotated[float, Field(ge=0, lt=1)]
Absolute = Annotated[float, Field(ge=0, le=MAX_POSITION_TOLERANCE)]
Id = Annotated[str, Field(min_length=1, pattern=r"^[A-Za-z_][A-Za-z0-9_.\-]*$")]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, allow_inf_nan=False)


class PoseIn(_Strict):
    """A point of a cable and its material frame (world frame, z up)."""

    position: Vec3 = Field(description="position [x, y, z] in the world frame [m]")
    tangent: Vec3 = Field(
        description="tangent direction [tx, ty, tz] towards increasing arc length "
        "[dimensionless]; normalised on loading, must not be zero"
    )
    roll: Coordinate = Field(
        default=0.0,
        description="roll of the material frame about the tangent [rad], measured from the "
        "projection of +z onto the plane normal to the tangent (from +x when the tangent is "
        "vertical)",
    )


class TolerancesIn(_Strict):
    """Thresholds of the taut and interlink rules and of the clamp action."""

    taut_ratio: Annotated[float, Field(gt=0, le=1)] = Field(
        default=0.98,
        description="a piece between boundary conditions is taut when its chord >= "
        "taut_ratio x its arc length [dimensionless, in (0, 1]]",
    )
    interlink_margin: NonNegative = Field(
        default=0.0,
        description="an interlink is satisfied while the distance of its ends < its length "
        "- interlink_margin [m]; smaller than every interlink length",
    )
    grip_to_reference: NonNegative = Field(
        default=0.05,
        description="largest |s_grip - s_ref| a clamp action accepts between the held grip "
        "point and the reference point it clamps [m]",
    )


class ClampIn(_Strict):
    """A clamp of the support structure: where one reference point is fixed."""

    id: Id = Field(description="unique id (one namespace for every id of the file)")
    pose: PoseIn = Field(description="pose the clamped reference point takes, permanently")


class GripIn(_Strict):
    """A point where a manipulator may grasp the cable."""

    id: Id = Field(description="unique id (one namespace for every id of the file)")
    s: Coordinate = Field(description="arc length from the cable start [m], in [0, length]")


class ReferenceIn(_Strict):
    """A point of the cable that goes into a clamp."""

    id: Id = Field(description="unique id (one namespace for every id of the file)")
    s: Coordinate = Field(description="arc length from the cable start [m], in [0, length]")
    clamp: Id = Field(
        description="id of the clamp this point goes into; a clamp serves one reference point"
    )


class SupportIn(_Strict):
    """A permanent fixture holding the cable from the initial state on."""

    s: Coordinate = Field(description="arc length from the cable start [m], in [0, length]")
    pose: PoseIn = Field(description="pose at which the support holds the cable")


class CableIn(_Strict):
    """A cable: a heavy, inextensible Kirchhoff rod with its points and supports."""

    id: Id = Field(description="unique id (one namespace for every id of the file)")
    length: Positive = Field(description="length L [m], > 0")
    bending_stiffness: Positive = Field(description="bending stiffness EI [N·m²], > 0")
    torsional_stiffness: Positive = Field(description="torsional stiffness GJ [N·m²], > 0")
    weight: NonNegative = Field(
        description="weight per unit length w [N/m], >= 0 (gravity along -z)"
    )
    grip_points: list[GripIn] = Field(
        default_factory=list, description="points a manipulator may grasp; default none"
    )
    reference_points: list[ReferenceIn] = Field(
        default_factory=list, description="points to be clamped; default none"
    )
    supports: list[SupportIn] = Field(
        description="fixtures holding the cable in the initial state, permanent; at least one"
    )


class ReachIn(_Strict):
    """A manipulator's workspace: a ball."""

    center: Vec3 = Field(description="centre [x, y, z] of the ball [m]")
    radius: Positive = Field(description="radius of the ball [m], > 0")


class ManipulatorIn(_Strict):
    """A robot manipulator, free at its pose in the initial state."""

    id: Id = Field(description="unique id (one namespace for every id of the file)")
    pose: PoseIn = Field(description="initial pose; inside the reach when one is given")
    reach: ReachIn | None = Field(
        default=None, description="workspace ball; default (omitted or null): unlimited"
    )


class InterlinkEndIn(_Strict):
    """One end of an interlink."""

    cable: Id = Field(description="id of the cable the end is tied to")
    s: Coordinate = Field(description="arc length on that cable [m], in [0, its length]")


class InterlinkIn(_Strict):
    """A fragile, load-free link between two cable points."""

    id: Id = Field(description="unique id (one namespace for every id of the file)")
    between: Annotated[list[InterlinkEndIn], Field(min_length=2, max_length=2)] = Field(
        description="its two ends, two different cable points"
    )
    length: Positive = Field(
        description="length l [m], > 0: satisfied while the distance of the ends < l - "
        "interlink_margin"
    )


class GoalIn(_Strict):
    """A reference point that must be clamped when the plan ends."""

    cable: Id = Field(description="id of the cable")
    reference: Id = Field(description="id of a reference point of that cable")


ParameterValue = bool | int | float | str | list[float]
"""A generator parameter: a number, a string, a flag or a list of numbers."""


class MetadataIn(_Strict):
    """Where a problem comes from (``dlotamp generate``) and what is known about it."""

    family: Annotated[str, Field(min_length=1)] = Field(
        description="generator family (bay, chain, hanging, crossing, scale, needs-two, "
        "infeasible) or another provenance tag such as paper"
    )
    seed: int | None = Field(
        default=None, description="seed the problem was generated from; null when hand-made"
    )
    parameters: dict[str, ParameterValue] = Field(
        default_factory=dict,
        description="the drawn parameters, name -> number, string, flag or list of numbers "
        "(units as in docs/generate.md)",
    )
    expected: Literal["feasible", "infeasible"] | None = Field(
        default=None,
        description="feasible or infeasible when known by construction; null when unknown",
    )
    reason: str | None = Field(
        default=None, description="why the expected verdict holds; null when none is known"
    )


_RELATIVE = "relative tolerance +- [fraction of the nominal value, in [0, 1)]"


class CableUncertaintyIn(_Strict):
    """Relative tolerances of one cable's parameters; an omitted one takes the block's."""

    bending_stiffness: Relative | None = Field(default=None, description=f"EI: {_RELATIVE}")
    torsional_stiffness: Relative | None = Field(default=None, description=f"GJ: {_RELATIVE}")
    weight: Relative | None = Field(default=None, description=f"w: {_RELATIVE}")


class UncertaintyIn(_Strict):
    """What is not known exactly; read by ``--robust`` (robust validation and planning)."""

    bending_stiffness: Relative = Field(
        default=0.0, description=f"EI of every cable: {_RELATIVE}; default 0"
    )
    torsional_stiffness: Relative = Field(
        default=0.0, description=f"GJ of every cable: {_RELATIVE}; default 0"
    )
    weight: Relative = Field(default=0.0, description=f"w of every cable: {_RELATIVE}; default 0")
    cables: dict[str, CableUncertaintyIn] = Field(
        default_factory=dict,
        description="cable id -> its own relative tolerances (each omitted one: the "
        "block's); default none",
    )
    interlink_length: Absolute = Field(
        default=0.0,
        description="absolute tolerance +- [m] on every interlink's length, in [0, 0.5] and "
        "below every usable length (length - interlink_margin); default 0",
    )
    clamp_position: Absolute = Field(
        default=0.0,
        description="absolute tolerance +- [m] on each coordinate of every clamp's position, "
        "in [0, 0.5]; default 0",
    )
    grip_position: Absolute = Field(
        default=0.0,
        description="absolute tolerance +- [m] on the arc length at which a grip point is "
        "taken, in [0, 0.5]; default 0",
    )


class ProblemIn(_Strict):
    """A dlotamp problem file (docs/format.md)."""

    format: Literal["dlotamp-problem/1"] = Field(
        description="format tag, exactly dlotamp-problem/1"
    )
    name: Annotated[str, Field(min_length=1)] = Field(
        description="problem name; a plan names it in its problem field"
    )
    tolerances: TolerancesIn = Field(
        default=TolerancesIn(), description="thresholds; every one optional"
    )
    clamps: list[ClampIn] = Field(default_factory=list, description="clamps; default none")
    cables: Annotated[list[CableIn], Field(min_length=1)] = Field(
        description="the cables; at least one"
    )
    manipulators: list[ManipulatorIn] = Field(
        default_factory=list, description="manipulators; default none"
    )
    interlinks: list[InterlinkIn] = Field(
        default_factory=list, description="interlinks; default none"
    )
    goal: list[GoalIn] | None = Field(
        default=None,
        description="reference points to clamp by the end of the plan; default (omitted or "
        "null): every reference point of every cable",
    )
    metadata: MetadataIn | None = Field(
        default=None,
        description="provenance (family, seed, parameters) and expected verdict; optional, "
        "ignored by planners and the validator",
    )
    uncertainty: UncertaintyIn | None = Field(
        default=None,
        description="tolerances on the cable parameters, interlink lengths, clamp and grip "
        "positions, read by --robust; default (omitted or null): nominal values only",
    )


class GraspIn(_Strict):
    """grasp(m, c, g): a free manipulator takes hold of a grip point."""

    action: Literal["grasp"] = Field(description="action tag")
    manipulator: Id = Field(description="id of the manipulator, free before the set")
    cable: Id = Field(description="id of the cable")
    grip: Id = Field(description="id of a grip point of that cable")


class ClampActionIn(_Strict):
    """clamp(m, c, k): the held grip's reference point goes into a clamp."""

    action: Literal["clamp"] = Field(description="action tag")
    manipulator: Id = Field(description="id of the manipulator holding a grip of the cable")
    cable: Id = Field(description="id of the cable")
    clamp: Id = Field(description="id of the clamp of a reference point of that cable")


class RepositionIn(_Strict):
    """reposition(m, pose): a manipulator moves, with what it holds."""

    action: Literal["reposition"] = Field(description="action tag")
    manipulator: Id = Field(description="id of the manipulator")
    pose: PoseIn = Field(description="target pose of the manipulator (and of what it holds)")


class ReleaseIn(_Strict):
    """release(m): a manipulator lets go."""

    action: Literal["release"] = Field(description="action tag")
    manipulator: Id = Field(description="id of the manipulator, holding something")


ActionIn = Annotated[
    GraspIn | ClampActionIn | RepositionIn | ReleaseIn, Field(discriminator="action")
]


class PlanIn(_Strict):
    """A dlotamp plan file (docs/format.md)."""

    format: Literal["dlotamp-plan/1"] = Field(description="format tag, exactly dlotamp-plan/1")
    problem: str = Field(description="name of the problem the plan is for (its name field)")
    action_sets: list[list[ActionIn]] = Field(
        description="the action sets in order; each is applied at once, a manipulator "
        "appears at most once in a set"
    )
    stats: dict[str, object] = Field(
        default_factory=dict, description="free-form planner output; the validator ignores it"
    )


def write_schemas(directory: Path) -> list[Path]:
    """Write ``problem.schema.json`` and ``plan.schema.json`` into ``directory`` (created if
    missing), each atomically.

    Returns the paths written; ``OSError`` propagates when a file cannot be written.
    """
    written = []
    for name, model in (("problem", ProblemIn), ("plan", PlanIn)):
        path = directory / f"{name}.schema.json"
        schema = model.model_json_schema()
        schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
        schema["title"] = f"dlotamp {name} file"
        write_text_atomic(path, json.dumps(schema, indent=2, sort_keys=True) + "\n")
        written.append(path)
    return written


if __name__ == "__main__":
    write_schemas(Path(sys.argv[1] if len(sys.argv) > 1 else "docs/schema"))

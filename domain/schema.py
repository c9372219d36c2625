"""The file formats of SPEC §2 and §3 as pydantic models: types, required fields, no extras.

These models only check the *shape* of a file; the rules that relate fields to each other
(ids, arc lengths, clamps) live in :mod:`domain.problem_io`. The JSON Schema published in
``docs/schema/`` is generated from them: ``python -m domain.schema DIR``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

PROBLEM_FORMAT = "dlotamp-problem/1"
PLAN_FORMAT = "dlotamp-plan/1"

BOUND = 1.0e6
"""Largest magnitude [SI units] of any number in a file: far beyond any real installation,
small enough that squares and cubes of it stay finite."""
Coordinate = Annotated[float, Field(ge=-BOUND, le=BOUND)]
Vec3 = Annotated[list[Coordinate], Field(min_length=3, max_length=3)]
Positive = Annotated[float, Field(gt=0, le=BOUND)]
NonNegative = Annotated[float, Field(ge=0, le=BOUND)]
Id = Annotated[str, Field(min_length=1, pattern=r"^[A-Za-z_][A-Za-z0-9_.\-]*$")]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, allow_inf_nan=False)


class PoseIn(_Strict):
    position: Vec3
    tangent: Vec3
    roll: Coordinate = 0.0


class TolerancesIn(_Strict):
    taut_ratio: Annotated[float, Field(gt=0, le=1)] = 0.98
    interlink_margin: NonNegative = 0.0
    grip_to_reference: NonNegative = 0.05


class ClampIn(_Strict):
    id: Id
    pose: PoseIn


class GripIn(_Strict):
    id: Id
    s: Coordinate


class ReferenceIn(_Strict):
    id: Id
    s: Coordinate
    clamp: Id


class SupportIn(_Strict):
    s: Coordinate
    pose: PoseIn


class CableIn(_Strict):
    id: Id
    length: Positive
    bending_stiffness: Positive
    torsional_stiffness: Positive
    weight: NonNegative
    grip_points: list[GripIn] = Field(default_factory=list)
    reference_points: list[ReferenceIn] = Field(default_factory=list)
    supports: list[SupportIn]


class ReachIn(_Strict):
    center: Vec3
    radius: Positive


class ManipulatorIn(_Strict):
    id: Id
    pose: PoseIn
    reach: ReachIn | None = None


class InterlinkEndIn(_Strict):
    cable: Id
    s: Coordinate


class InterlinkIn(_Strict):
    id: Id
    between: Annotated[list[InterlinkEndIn], Field(min_length=2, max_length=2)]
    length: Positive


class GoalIn(_Strict):
    cable: Id
    reference: Id


class ProblemIn(_Strict):
    """The problem file of SPEC §2."""

    format: Literal["dlotamp-problem/1"]
    name: Annotated[str, Field(min_length=1)]
    tolerances: TolerancesIn = TolerancesIn()
    clamps: list[ClampIn] = Field(default_factory=list)
    cables: Annotated[list[CableIn], Field(min_length=1)]
    manipulators: list[ManipulatorIn] = Field(default_factory=list)
    interlinks: list[InterlinkIn] = Field(default_factory=list)
    goal: list[GoalIn] | None = None


class GraspIn(_Strict):
    action: Literal["grasp"]
    manipulator: Id
    cable: Id
    grip: Id


class ClampActionIn(_Strict):
    action: Literal["clamp"]
    manipulator: Id
    cable: Id
    clamp: Id


class RepositionIn(_Strict):
    action: Literal["reposition"]
    manipulator: Id
    pose: PoseIn


class ReleaseIn(_Strict):
    action: Literal["release"]
    manipulator: Id


ActionIn = Annotated[
    GraspIn | ClampActionIn | RepositionIn | ReleaseIn, Field(discriminator="action")
]


class PlanIn(_Strict):
    """The plan file of SPEC §3."""

    format: Literal["dlotamp-plan/1"]
    problem: str
    action_sets: list[list[ActionIn]]
    stats: dict[str, object] = Field(default_factory=dict)


def write_schemas(directory: Path) -> list[Path]:
    """Write ``problem.schema.json`` and ``plan.schema.json`` into ``directory``.

    Returns the paths written.
    """
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, model in (("problem", ProblemIn), ("plan", PlanIn)):
        path = directory / f"{name}.schema.json"
        schema = model.model_json_schema()
        schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
        schema["title"] = f"dlotamp {name} file"
        path.write_text(json.dumps(schema, indent=2, sort_keys=True) + "\n")
        written.append(path)
    return written


if __name__ == "__main__":
    write_schemas(Path(sys.argv[1] if len(sys.argv) > 1 else "docs/schema"))

"""Plans (docs/format.md, paper eq. 9): a sequence of action sets of the four primitive actions.

The action classes carry the paper's names (§III-C); their ``action`` tag is the one of the
plan file. ``AlignReferencePoint`` is a planner macro and never appears here.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from domain.atomic import write_text_atomic
from domain.errors import InputError, from_validation_error
from domain.problem_io import pose_from
from domain.reading import check_plain_data, read_document
from domain.schema import PLAN_FORMAT, PlanIn
from geometry import Pose

MAX_PLAN_STEPS = 10_000
"""Most action sets, and most actions over all sets, of a plan file; most steps of a PDDL
plan file (:mod:`domain.symbolic.plan_text`). Real plans have a few hundred at most (the
40-cable ``scale-3-k40`` plan: 52 sets); a replay costs about 10 ms per set or more."""


@dataclass(frozen=True, slots=True)
class GraspCable:
    """``grasp(m, c, g)``: manipulator ``manipulator`` grasps ``cable`` at grip ``grip``."""

    manipulator: str
    cable: str
    grip: str
    action: str = field(default="grasp", init=False)


@dataclass(frozen=True, slots=True)
class ClampCable:
    """``clamp(m, c, k)``: the grip held by ``manipulator`` goes into clamp ``clamp``."""

    manipulator: str
    cable: str
    clamp: str
    action: str = field(default="clamp", init=False)


@dataclass(frozen=True, slots=True)
class RepositionManipulator:
    """``reposition(m, pose)``: ``manipulator`` moves to ``pose`` with what it holds."""

    manipulator: str
    pose: Pose
    action: str = field(default="reposition", init=False)


@dataclass(frozen=True, slots=True)
class ReleaseManipulator:
    """``release(m)``: ``manipulator`` lets go of what it holds."""

    manipulator: str
    action: str = field(default="release", init=False)


Action = GraspCable | ClampCable | RepositionManipulator | ReleaseManipulator
ActionSet = tuple[Action, ...]


@dataclass(frozen=True, slots=True)
class Plan:
    """A plan for the problem named ``problem``; ``stats`` is free-form planner output."""

    problem: str
    action_sets: tuple[ActionSet, ...]
    stats: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def n_actions(self) -> int:
        """The number of primitive actions over all sets."""
        return sum(len(a) for a in self.action_sets)


@dataclass(frozen=True, slots=True)
class HeldSpan:
    """Manipulator ``manipulator`` holds a grip of ``cable`` from the action set of its
    grasp, ``start``, to the set of the clamp or release that frees it, ``end`` (None when
    none comes); sets are 0-based."""

    manipulator: str
    cable: str
    start: int
    end: int | None


def held_spans(sets: Sequence[ActionSet]) -> list[HeldSpan]:
    """Every grip held in the action sets ``sets``, in order of the set that frees it (the
    ones never freed last, by manipulator order of their grasp)."""
    since: dict[str, tuple[int, str]] = {}
    out = []
    for k, actions in enumerate(sets):
        for a in actions:
            if isinstance(a, GraspCable):
                since[a.manipulator] = (k, a.cable)
            elif isinstance(a, ClampCable | ReleaseManipulator) and a.manipulator in since:
                start, cable = since.pop(a.manipulator)
                out.append(HeldSpan(a.manipulator, cable, start, k))
    out += [HeldSpan(m, cable, start, None) for m, (start, cable) in since.items()]
    return out


def load_plan(path: str | Path) -> Plan:
    """Read the plan file at ``path`` (JSON, or YAML for another suffix).

    Returns the :class:`Plan`. Raises :class:`InputError` naming the file and the field for
    a file that cannot be read within the limits of :func:`domain.reading.read_document` or
    is not a plan of docs/format.md. Ids are not checked against a problem here:
    :func:`domain.validate.validate_plan` does it.
    """
    return plan_from_data(read_document(path), str(path))


def plan_from_data(data: Any, source: str = "<data>") -> Plan:
    """Validate plain data into a :class:`Plan`.

    Returns the :class:`Plan`. Raises :class:`InputError` naming ``source`` and the field for
    data beyond the limits of :func:`domain.reading.check_plain_data`, more than
    :data:`MAX_PLAN_STEPS` action sets or actions, or data not of docs/format.md.
    """
    check_plain_data(data, source)
    check_plan_size(data, source)
    try:
        parsed = PlanIn.model_validate(data)
    except ValidationError as exc:
        raise from_validation_error(source, exc) from None
    sets: list[ActionSet] = []
    for k, raw_set in enumerate(parsed.action_sets):
        actions: list[Action] = []
        for j, a in enumerate(raw_set):
            if a.action == "grasp":
                actions.append(GraspCable(a.manipulator, a.cable, a.grip))
            elif a.action == "clamp":
                actions.append(ClampCable(a.manipulator, a.cable, a.clamp))
            elif a.action == "reposition":
                pose = pose_from(source, f"action_sets[{k}][{j}].pose", a.pose)
                actions.append(RepositionManipulator(a.manipulator, pose))
            else:
                actions.append(ReleaseManipulator(a.manipulator))
        sets.append(tuple(actions))
    return Plan(parsed.problem, tuple(sets), dict(parsed.stats))


def check_plan_size(data: Any, source: str) -> None:
    """InputError naming ``action_sets`` when the plan data ``data`` has more than
    :data:`MAX_PLAN_STEPS` action sets or actions (counted before anything else is read, so
    a huge plan is refused at once); data of another shape is left to the schema."""
    sets = data.get("action_sets") if isinstance(data, dict) else None
    if not isinstance(sets, list):
        return
    actions = sum(len(s) for s in sets if isinstance(s, list))
    for what, count in (("action sets", len(sets)), ("actions", actions)):
        if count > MAX_PLAN_STEPS:
            raise InputError(
                source, "action_sets", f"{count} {what}, more than the limit of {MAX_PLAN_STEPS}"
            )


def action_to_data(action: Action) -> dict[str, Any]:
    """The plan-file form of one action."""
    if isinstance(action, GraspCable):
        return {
            "action": "grasp",
            "manipulator": action.manipulator,
            "cable": action.cable,
            "grip": action.grip,
        }
    if isinstance(action, ClampCable):
        return {
            "action": "clamp",
            "manipulator": action.manipulator,
            "cable": action.cable,
            "clamp": action.clamp,
        }
    if isinstance(action, RepositionManipulator):
        p = action.pose
        return {
            "action": "reposition",
            "manipulator": action.manipulator,
            "pose": {
                "position": [float(x) for x in p.position],
                "tangent": [float(x) for x in p.tangent],
                "roll": float(p.roll),
            },
        }
    return {"action": "release", "manipulator": action.manipulator}


def plan_to_data(plan: Plan) -> dict[str, Any]:
    """The plan-file form of ``plan`` (docs/format.md)."""
    return {
        "format": PLAN_FORMAT,
        "problem": plan.problem,
        "action_sets": [[action_to_data(a) for a in s] for s in plan.action_sets],
        "stats": plan.stats,
    }


def save_plan(plan: Plan, path: str | Path) -> None:
    """Write ``plan`` as JSON to ``path`` atomically (a temporary file, then a rename).

    Returns None. Raises ``OSError`` (``filename`` set) if the file cannot be written and
    :class:`InputError` for ``stats`` that are not JSON; either way a previous file at
    ``path`` is left as it was.
    """
    text = json.dumps(plan_to_data(plan), indent=1, default=_jsonable)
    write_text_atomic(path, text + "\n")


def _jsonable(value: Any) -> Any:
    if hasattr(value, "tolist"):
        return value.tolist()
    raise InputError("<plan>", "stats", f"value of type {type(value).__name__} is not JSON")

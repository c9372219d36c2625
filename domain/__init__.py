"""The problem: model, file I/O, state, actions, validator (docs/format.md)."""

from domain.checks import Violation
from domain.errors import InputError
from domain.model import (
    Cable,
    Clamp,
    GoalItem,
    GripPoint,
    Interlink,
    InterlinkEnd,
    Manipulator,
    Problem,
    Reach,
    ReferencePoint,
    Support,
    Tolerances,
)
from domain.plan import (
    Action,
    ClampCable,
    GraspCable,
    Plan,
    ReleaseManipulator,
    RepositionManipulator,
    load_plan,
    save_plan,
)
from domain.problem_io import load_problem
from domain.validate import Report, validate_plan

__all__ = [
    "Action",
    "Cable",
    "Clamp",
    "ClampCable",
    "GoalItem",
    "GraspCable",
    "GripPoint",
    "InputError",
    "Interlink",
    "InterlinkEnd",
    "Manipulator",
    "Plan",
    "Problem",
    "Reach",
    "ReferencePoint",
    "ReleaseManipulator",
    "RepositionManipulator",
    "Report",
    "Support",
    "Tolerances",
    "Violation",
    "load_plan",
    "load_problem",
    "save_plan",
    "validate_plan",
]

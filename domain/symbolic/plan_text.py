"""Sequential plans of the symbolic domain as PDDL text, the ``(operator args)`` form VAL reads.

One step per line, ``(clamp m1 c1 c1g1 c1r1 k1)``; ``;`` starts a comment; names are
case-insensitive; an IPC step prefix ``N:`` is allowed. Lines end at ``\n``, ``\r\n`` or
``\r`` only, blanks are ASCII spaces and tabs, and a leading byte-order mark is skipped; a
file is at most :data:`MAX_PDDL_PLAN_BYTES` and :data:`~domain.plan.MAX_PLAN_STEPS` steps,
and an empty one (nothing but blanks) is an error, as for every file of docs/format.md.
Fast Downward writes its ``sas_plan`` in this form. Names are the PDDL names UP's writer
gives the problem's ids and the operators (lower case, renamed where PDDL requires), so a
plan read or written here matches the files of ``dlotamp pddl``. The operator table
(:data:`~domain.symbolic.operators.OPERATORS`) gives the arity and parameter types.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from unified_planning.io import PDDLWriter

from domain.errors import InputError
from domain.model import Problem
from domain.plan import MAX_PLAN_STEPS
from domain.reading import read_bytes
from domain.symbolic.model import build_up_problem
from domain.symbolic.operators import OPERATORS, Step

_STEP = re.compile(r"^(?:\d+(?:\.\d*)?\s*:\s*)?\(\s*([^\s()]+)((?:\s+[^\s()]+)*)\s*\)$", re.ASCII)
"""One step: optional ``N:`` prefix, then ``(name arg …)``; blanks are ASCII only."""

_LINE_END = re.compile(r"\r\n|\r|\n")
"""The line ends of a plan file (not the other breaks of ``str.splitlines``, e.g. U+2028)."""

_BLANKS = " \t\f\v"

MAX_PDDL_PLAN_BYTES = 2 * 1024 * 1024
"""Largest PDDL plan file read [bytes] (2 MiB; a plan of :data:`MAX_PLAN_STEPS` steps and
short comments takes well under 1 MiB)."""


@dataclass(frozen=True, slots=True)
class PddlNames:
    """The PDDL names of a problem's model: ``objects`` PDDL name → (id, type),
    ``operators`` PDDL name → operator name, and the inverse maps ``object_name`` (id → PDDL
    name) and ``operator_name`` (operator → PDDL name)."""

    objects: dict[str, tuple[str, str]]
    operators: dict[str, str]
    object_name: dict[str, str]
    operator_name: dict[str, str]


def pddl_names(problem: Problem) -> PddlNames:
    """The names UP's PDDL writer gives the objects and operators of ``problem``'s model."""
    model = build_up_problem(problem, ())
    writer = PDDLWriter(model)
    writer.get_domain()  # the writer names items as it writes them
    writer.get_problem()
    objects = {writer.get_pddl_name(o): (o.name, o.type.name) for o in model.all_objects}
    operators = {writer.get_pddl_name(a): a.name for a in model.actions}
    return PddlNames(
        objects,
        operators,
        {i: name for name, (i, _) in objects.items()},
        {op: name for name, op in operators.items()},
    )


def parse_pddl_plan(
    problem: Problem, text: str, source: str, names: PddlNames | None = None
) -> tuple[tuple[Step, ...], tuple[int, ...]]:
    """The steps of the PDDL plan ``text`` of ``problem`` and the line number of each.

    ``names`` are the model's PDDL names (:func:`pddl_names` by default). A leading
    byte-order mark is skipped. Raises :class:`InputError` naming ``source`` for a text of
    nothing but blanks ("file is empty") and for more than :data:`MAX_PLAN_STEPS` steps, and
    naming the line ("line 3") for a line that is not one step, an unknown operator, a wrong
    number of arguments, an unknown object or one of the wrong type. A text of comments only
    is a plan of no steps.
    """
    text = text.removeprefix("\ufeff")
    if not text.strip(_BLANKS + "\r\n"):
        raise InputError(source, "", "file is empty")
    names = names if names is not None else pddl_names(problem)
    steps: list[Step] = []
    lines: list[int] = []
    for number, raw in enumerate(_LINE_END.split(text), start=1):
        line = raw.split(";", 1)[0].strip(_BLANKS)
        if not line:
            continue
        where = f"line {number}"
        if len(steps) == MAX_PLAN_STEPS:
            raise InputError(
                source, where, f"more than the limit of {MAX_PLAN_STEPS} steps in a plan"
            )
        match = _STEP.match(line)
        if match is None:
            raise InputError(source, where, f"not a plan step '(operator args)': {line!r}")
        name, values = match.group(1).lower(), match.group(2).lower().split()
        operator = names.operators.get(name)
        if operator is None:
            known = ", ".join(sorted(names.operators))
            raise InputError(source, where, f"unknown operator {name!r}; known: {known}")
        params = OPERATORS[operator].parameters
        if len(values) != len(params):
            wanted = " ".join(p for p, _ in params)
            raise InputError(
                source,
                where,
                f"{name} takes {len(params)} arguments ({wanted}), got {len(values)}",
            )
        ids = []
        for (param, kind), value in zip(params, values, strict=True):
            found = names.objects.get(value)
            if found is None:
                raise InputError(source, where, f"unknown object {value!r} (parameter {param})")
            if found[1] != kind:
                raise InputError(
                    source,
                    where,
                    f"{value!r} is a {found[1]}, parameter {param} of {name} takes a {kind}",
                )
            ids.append(found[0])
        steps.append(Step.of(operator, ids))
        lines.append(number)
    return tuple(steps), tuple(lines)


def read_pddl_plan(problem: Problem, path: str | Path) -> tuple[tuple[Step, ...], tuple[int, ...]]:
    """:func:`parse_pddl_plan` of the file at ``path``; InputError naming the file when it
    cannot be read (not a regular file, larger than :data:`MAX_PDDL_PLAN_BYTES`, not UTF-8),
    is empty, has too many steps or holds a bad step."""
    source = str(path)
    raw = read_bytes(path, source)
    if len(raw) > MAX_PDDL_PLAN_BYTES:
        limit = MAX_PDDL_PLAN_BYTES // 2**20
        raise InputError(
            source, "", f"a PDDL plan is at most {limit} MiB; this file has {len(raw)} bytes"
        )
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(source, "", f"not UTF-8 text: {exc.reason} (byte {exc.start})") from None
    return parse_pddl_plan(problem, text, source)


def format_pddl_plan(
    problem: Problem, steps: tuple[Step, ...], comment: str = "", names: PddlNames | None = None
) -> str:
    """The PDDL text of ``steps``: one ``(operator args)`` line each in the model's PDDL
    names (:func:`pddl_names` by default), after ``comment`` as ``;`` lines. KeyError for a
    step whose operator or ids are not of ``problem``'s model."""
    names = names if names is not None else pddl_names(problem)
    head = [f"; {line}".rstrip() for line in comment.splitlines()]
    body = [
        "("
        + " ".join([names.operator_name[s.operator], *(names.object_name[v] for v in s.values)])
        + ")"
        for s in steps
    ]
    return "\n".join([*head, *body]) + "\n"


def is_pddl_plan_file(path: str | Path) -> bool:
    """True when the plan file at ``path`` is a PDDL plan rather than a JSON / YAML plan
    file: its suffix is ``.pddl``, or its first character that is not blank (after a
    byte-order mark) is ``(`` or ``;`` (Fast Downward's ``sas_plan`` has no suffix). False
    for a file that cannot be read (the plan reader then says why)."""
    if Path(path).suffix.lower() == ".pddl":
        return True
    try:
        head = read_bytes(path, str(path)).removeprefix(b"\xef\xbb\xbf").lstrip()[:1]
    except InputError:
        return False
    return head in (b"(", b";")

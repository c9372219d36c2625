"""Property tests of the loaders and the validator on mutated shipped files.

The property of the loaders: whatever a file holds, :func:`load_problem` and
:func:`load_plan` return a Problem / Plan or raise :class:`InputError` with a one-line
message naming the file; never any other exception. The validator returns a Report for any
loadable plan (or InputError for ids the problem does not have).
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from domain import InputError, Plan, Problem, load_plan, load_problem, validate_plan
from domain.plan import plan_from_data
from domain.validate import Report

PROBLEMS = Path(__file__).parents[1] / "problems"
PROBLEM_FILES = sorted(PROBLEMS.glob("*.yaml"))
PLAN_FILES = sorted(PROBLEMS.glob("*.plan.json"))
TWO_CABLES = PROBLEMS / "two_cables.yaml"

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])

WORDS = [
    "c1", "c2", "k1", "m1", "l1", "c1g1", "c1r1", "grasp", "clamp", "release", "reposition",
    "dlotamp-problem/1", "dlotamp-plan/1", "id", "s", "pose", "position", "tangent", "length",
    "", " ", "\n", "\x00", "\ufeff", "*a", "&a", "!!binary", "2001-12-14", "yes", "~", ".nan",
]  # fmt: skip

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(),
    st.integers(min_value=-(10**130), max_value=10**130),
    st.floats(),
    st.floats(min_value=-1e7, max_value=1e7),
    st.text(max_size=12),
    st.sampled_from(WORDS),
)
values = st.recursive(
    scalars,
    lambda inner: (
        st.lists(inner, max_size=4)
        | st.dictionaries(st.text(max_size=6) | st.sampled_from(WORDS), inner, max_size=4)
    ),
    max_leaves=12,
)
yaml_keys = st.one_of(st.text(max_size=8), st.sampled_from(WORDS), st.integers(), st.booleans())


def data_of(path: Path) -> Any:
    return yaml.safe_load(path.read_text())  # JSON is YAML


def places(data: Any) -> list[tuple[Any, Any]]:
    """Every (container, key or index) of ``data``, outermost first."""
    out: list[tuple[Any, Any]] = []
    stack = [data]
    while stack:
        node = stack.pop()
        keys = list(node) if isinstance(node, dict) else range(len(node))
        for key in keys:
            out.append((node, key))
            if isinstance(node[key], dict | list):
                stack.append(node[key])
    return out


OPERATIONS = ["nudge"] * 4 + ["replace", "delete", "rename", "wrap", "copy", "add"]
"""How a value is changed; ``nudge`` (a number scaled and shifted, a string swapped for
another string of the file) is frequent, so that many mutants still load."""


@st.composite
def mutated(draw: st.DrawFn, original: Any, *, yaml_text: bool) -> Any:
    """``original`` with 1 to 3 values, keys or types changed at random places."""
    data = copy.deepcopy(original)
    for _ in range(draw(st.integers(1, 3))):
        spots = places(data)
        if not spots:
            break
        node, key = draw(st.sampled_from(spots))
        op = draw(st.sampled_from(OPERATIONS))
        if op == "nudge" and isinstance(node[key], float | int) and not isinstance(node[key], bool):
            node[key] = node[key] * draw(st.floats(-2.0, 2.0)) + draw(st.floats(-1.0, 1.0))
        elif op == "nudge" and isinstance(node[key], str):
            strings = [n[k] for n, k in spots if isinstance(n[k], str)]
            node[key] = draw(st.sampled_from(strings))
        elif op == "replace":
            node[key] = draw(values)
        elif op == "delete":
            del node[key]
        elif op == "wrap":
            node[key] = draw(st.sampled_from([[node[key]], {"x": node[key]}, str(node[key])]))
        elif op == "copy":
            other, other_key = draw(st.sampled_from(spots))
            node[key] = copy.deepcopy(other[other_key])
        elif op == "rename" and isinstance(node, dict):
            node[draw(yaml_keys if yaml_text else st.text(max_size=8))] = node.pop(key)
        elif op == "add" and isinstance(node, dict):
            node[draw(yaml_keys if yaml_text else st.text(max_size=8))] = draw(values)
        elif op == "add":
            node.insert(draw(st.integers(0, len(node))), draw(values))
    return data


def dump(data: Any, suffix: str) -> str:
    if suffix == ".json":
        return json.dumps(data)
    return yaml.safe_dump(data, allow_unicode=True)


SNIPPETS = [
    b"&a ", b"*a", b"!!binary ", b"!!set ", b"!!python/object:os.system ", b"!!int ", b"!!bool ",
    b"? [a]\n: 1\n", b"<<: ", b"2001-12-14", b"0x" + b"f" * 120, b"1" * 150, b"[" * 70,
    b"{a: 1, a: 2}", b"\xef\xbb\xbf", b"\t", b"\x00", b"~", b".nan", b"-.inf", b"1e999",
    b"\xff\xfe", b"---\n", b"...\n", b"%YAML 1.2\n", b"'", b'"', b"\\u0000", b": ", b"- ",
    b"#", b"|\n", b">-\n", b"@", b"`", b"NaN", b"Infinity", b"{", b"}", b",", b"]",
]  # fmt: skip


@st.composite
def spliced(draw: st.DrawFn, raw: bytes) -> bytes:
    """``raw`` with 1 to 4 byte ranges inserted, deleted or replaced."""
    out = bytearray(raw)
    for _ in range(draw(st.integers(1, 4))):
        start = draw(st.integers(0, len(out)))
        end = draw(st.integers(start, min(len(out), start + 40)))
        piece = draw(st.sampled_from(SNIPPETS) | st.binary(max_size=12))
        op = draw(st.sampled_from(["insert", "delete", "replace"]))
        if op == "insert":
            out[start:start] = piece
        elif op == "delete":
            del out[start:end]
        else:
            out[start:end] = piece
    return bytes(out)


def load_or_input_error(loader: Any, path: Path, kind: type) -> None:
    """The property: a result of type ``kind`` or an InputError naming ``path`` in one line."""
    try:
        result = loader(path)
    except InputError as exc:
        text = str(exc)
        assert text.startswith(f"{path}: "), text
        assert "\n" not in text and "\r" not in text, text
        event("InputError")
        return
    event("loaded")
    assert isinstance(result, kind)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("properties")


def load_fast(path: Path) -> Problem:
    return load_problem(path, geometry=False)


@FAST
@given(
    data=st.data(),
    source=st.sampled_from(PROBLEM_FILES),
    suffix=st.sampled_from([".yaml", ".json"]),
)
def test_mutated_problem_loads_or_input_error(
    workdir: Path, data: st.DataObject, source: Path, suffix: str
) -> None:
    changed = data.draw(mutated(data_of(source), yaml_text=suffix == ".yaml"))
    path = workdir / f"problem{suffix}"
    path.write_text(dump(changed, suffix), encoding="utf-8")
    load_or_input_error(load_fast, path, Problem)


@settings(max_examples=12, deadline=None)
@given(data=st.data())
def test_mutated_problem_with_geometry_loads_or_input_error(
    workdir: Path, data: st.DataObject
) -> None:
    changed = data.draw(mutated(data_of(TWO_CABLES), yaml_text=True))
    path = workdir / "geometry.yaml"
    path.write_text(dump(changed, ".yaml"), encoding="utf-8")
    load_or_input_error(load_problem, path, Problem)


@FAST
@given(data=st.data(), source=st.sampled_from(PROBLEM_FILES + PLAN_FILES))
def test_spliced_text_loads_or_input_error(
    workdir: Path, data: st.DataObject, source: Path
) -> None:
    raw = data.draw(spliced(source.read_bytes()))
    plan = source.name.endswith(".plan.json")
    suffix = data.draw(st.sampled_from([".json", ".yaml"]))
    path = workdir / f"spliced{suffix}"
    path.write_bytes(raw)
    if plan:
        load_or_input_error(load_plan, path, Plan)
    else:
        load_or_input_error(load_fast, path, Problem)


@FAST
@given(
    data=st.data(), source=st.sampled_from(PLAN_FILES), suffix=st.sampled_from([".json", ".yaml"])
)
def test_mutated_plan_loads_or_input_error(
    workdir: Path, data: st.DataObject, source: Path, suffix: str
) -> None:
    changed = data.draw(mutated(data_of(source), yaml_text=suffix == ".yaml"))
    path = workdir / f"plan{suffix}"
    path.write_text(dump(changed, suffix), encoding="utf-8")
    load_or_input_error(load_plan, path, Plan)


@pytest.fixture(scope="module")
def two_cables() -> Problem:
    return load_problem(TWO_CABLES)


MANIPULATORS = st.sampled_from(["m1", "m2"])
CABLES = st.sampled_from(["c1", "c2"])
GRIPS = st.sampled_from(["c1g1", "c1g2", "c2g1", "c2g2"])
CLAMPS = st.sampled_from(["k1", "k2"])
coordinate = st.floats(min_value=-3.0, max_value=3.0)
poses = st.fixed_dictionaries(
    {
        "position": st.lists(coordinate, min_size=3, max_size=3),
        "tangent": st.lists(coordinate, min_size=3, max_size=3),
    },
    optional={"roll": coordinate},
)
actions = st.one_of(
    st.fixed_dictionaries(
        {"action": st.just("grasp"), "manipulator": MANIPULATORS, "cable": CABLES, "grip": GRIPS}
    ),
    st.fixed_dictionaries(
        {"action": st.just("clamp"), "manipulator": MANIPULATORS, "cable": CABLES, "clamp": CLAMPS}
    ),
    st.fixed_dictionaries(
        {"action": st.just("reposition"), "manipulator": MANIPULATORS, "pose": poses}
    ),
    st.fixed_dictionaries({"action": st.just("release"), "manipulator": MANIPULATORS}),
)


@st.composite
def plans_for_two_cables(draw: st.DrawFn) -> dict[str, Any]:
    """The shipped plan of two_cables with sets dropped, reordered, and actions added."""
    data = data_of(PROBLEMS / "two_cables.plan.json")
    sets: list[list[Any]] = data["action_sets"]
    sets = draw(st.permutations(sets))[: draw(st.integers(0, len(sets)))]
    for _ in range(draw(st.integers(0, 3))):
        new = draw(st.lists(actions, min_size=1, max_size=2))
        sets.insert(draw(st.integers(0, len(sets))), new)
    data["action_sets"] = sets
    return data


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=plans_for_two_cables())
def test_validator_reports_on_any_loadable_plan(two_cables: Problem, data: dict[str, Any]) -> None:
    try:
        plan = plan_from_data(data, "plan.json")
    except InputError as exc:
        assert exc.field.endswith(".pose.tangent"), str(exc)  # a drawn zero tangent
        return
    report = validate_plan(two_cables, plan)
    event("valid" if report.valid else "violations")
    assert isinstance(report, Report)
    assert report.valid == (not report.violations)

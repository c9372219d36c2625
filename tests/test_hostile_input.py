"""Hostile and careless input files: each failure class ends in an InputError naming the file
and the field (or the line), quickly, for problem and plan files, YAML and JSON; through the
CLI in exit 2 with one line and no traceback. Saving a plan never loses the previous one."""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys
import textwrap
import threading
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import pytest
import yaml

import domain.reading
from domain import InputError, Plan, load_plan, load_problem, save_plan
from domain.plan import plan_from_data
from domain.problem_io import problem_from_data
from domain.reading import MAX_DEPTH, MAX_FILE_BYTES, MAX_INT_DIGITS

ROOT = Path(__file__).parents[1]
PROBLEM = ROOT / "problems" / "two_cables.yaml"
PLAN = ROOT / "problems" / "two_cables.plan.json"
PROBLEM_TEXT = PROBLEM.read_text()
PLAN_TEXT = PLAN.read_text()
PROBLEM_JSON = json.dumps(yaml.safe_load(PROBLEM_TEXT))

load_fast = partial(load_problem, geometry=False)
Loader = Callable[[Path], Any]


def finishes(work: Callable[[], Any], seconds: float = 10.0) -> Any:
    """``work()`` run in a thread; fails the test (instead of hanging it) if it takes longer
    than ``seconds``. Returns what ``work`` returned or raises what it raised."""
    out: dict[str, Any] = {}

    def target() -> None:
        try:
            out["value"] = work()
        except BaseException as exc:
            out["error"] = exc

    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    thread.join(seconds)
    if thread.is_alive():
        pytest.fail(f"still running after {seconds} s")
    if "error" in out:
        raise out["error"]
    return out.get("value")


def refused(load: Loader, path: Path, field: str | None, *words: str) -> InputError:
    """The InputError of ``load(path)``: names ``path`` first, then ``field`` (None: any
    field), one line, holding every word of ``words``."""
    with pytest.raises(InputError) as info:
        finishes(lambda: load(path))
    err = info.value
    text = str(err)
    assert text.startswith(f"{path}: "), text
    if field is not None:
        assert err.field == field, text
    for word in words:
        assert word in err.message, text
    assert "\n" not in text and len(text) < len(str(path)) + 700, text
    return err


def write(tmp_path: Path, name: str, content: str | bytes) -> Path:
    path = tmp_path / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    return path


def replaced(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


PROBLEM_FIRST_CABLE = "    weight: 1.0\n"
NON_STRING_KEYS = [
    ("list", "    ? [a, b]\n    : 1\n", "a list"),
    ("mapping", "    ? {a: 1}\n    : 1\n", "a mapping"),
    ("set", "    ? !!set {a}\n    : 1\n", "'!!set' is not supported"),
    ("integer", "    7: x\n", "an integer 7"),
    ("boolean", "    yes: x\n", "a boolean yes"),
]


@pytest.mark.parametrize(("kind", "lines", "words"), NON_STRING_KEYS, ids=lambda x: str(x)[:8])
def test_problem_key_that_is_not_a_string(
    tmp_path: Path, kind: str, lines: str, words: str
) -> None:
    text = replaced(PROBLEM_TEXT, PROBLEM_FIRST_CABLE, PROBLEM_FIRST_CABLE + lines)
    path = write(tmp_path, "p.yaml", text)
    err = refused(load_fast, path, "cables[0]", words, "(line 18)")
    assert kind == "set" or "mapping keys must be strings" in err.message


@pytest.mark.parametrize("key", ["[a, b]", "{a: 1}", "!!set {a}", "3"])
def test_plan_key_that_is_not_a_string(tmp_path: Path, key: str) -> None:
    text = replaced(PLAN_TEXT, '"stats": {', f'"stats": {{{key}: 1, ')
    refused(load_plan, write(tmp_path, "plan.yaml", text), "stats", "(line 7)")


def test_api_data_with_a_non_string_key() -> None:
    with pytest.raises(InputError) as info:
        problem_from_data({"format": "dlotamp-problem/1", ("a",): 1}, "p.yaml")
    assert info.value.field == "" and "keys must be strings" in info.value.message


LONG = "1" * 5000


@pytest.mark.parametrize(
    ("name", "text", "load", "field"),
    [
        (
            "p.yaml",
            replaced(PROBLEM_TEXT, "length: 3.0", f"length: {LONG}"),
            load_fast,
            "cables[0].length",
        ),
        (
            "p.yaml",
            replaced(PROBLEM_TEXT, "length: 3.0", f"length: -0x{'f' * 5000}"),
            load_fast,
            "cables[0].length",
        ),
        (
            "p.json",
            replaced(PROBLEM_JSON, '"length": 3.0', f'"length": {LONG}'),
            load_fast,
            "cables[0].length",
        ),
        (
            "plan.json",
            replaced(PLAN_TEXT, '"hand-written"', f"-{LONG}"),
            load_plan,
            "stats.planner",
        ),
        ("plan.yaml", replaced(PLAN_TEXT, '"hand-written"', LONG), load_plan, "stats.planner"),
    ],
    ids=["problem-yaml", "problem-yaml-hex", "problem-json", "plan-json", "plan-yaml"],
)
def test_integer_literal_of_5000_digits(
    tmp_path: Path, name: str, text: str, load: Loader, field: str
) -> None:
    err = refused(load, write(tmp_path, name, text), field, "5000 digits", str(MAX_INT_DIGITS))
    assert name.endswith(".json") or "(line " in err.message


def test_longest_integer_literal_is_read(tmp_path: Path) -> None:
    text = replaced(PLAN_TEXT, '"hand-written"', "9" * MAX_INT_DIGITS)
    plan = load_plan(write(tmp_path, "plan.json", text))
    assert plan.stats["planner"] == 10**MAX_INT_DIGITS - 1


def test_api_data_with_a_huge_integer() -> None:
    data = json.loads(PLAN_TEXT) | {"stats": {"n": 10**5000}}
    with pytest.raises(InputError) as info:
        plan_from_data(data, "plan.json")
    assert info.value.field == "stats.n" and "beyond the limit" in info.value.message


def nested(levels: int) -> str:
    return "[" * levels + "]" * levels


@pytest.mark.parametrize("levels", [600, 1000])
@pytest.mark.parametrize(
    ("name", "load", "old", "new"),
    [
        ("p.yaml", load_fast, "name: two-cables", "name: {}"),
        ("p.json", load_fast, '"name": "two-cables"', '"name": {}'),
        ("plan.json", load_plan, '"note": "align both midpoints together"', '"note": {}'),
        ("plan.yaml", load_plan, '"note": "align both midpoints together"', '"note": {}'),
    ],
    ids=["problem-yaml", "problem-json", "plan-json", "plan-yaml"],
)
def test_nesting_deeper_than_the_limit(
    tmp_path: Path, name: str, load: Loader, old: str, new: str, levels: int
) -> None:
    base = (
        PLAN_TEXT
        if name.startswith("plan")
        else PROBLEM_TEXT
        if name.endswith("yaml")
        else PROBLEM_JSON
    )
    path = write(tmp_path, name, replaced(base, old, new.format(nested(levels))))
    err = refused(load, path, None, f"nested deeper than the limit of {MAX_DEPTH} levels")
    top = "stats.note" if name.startswith("plan") else "name"
    if err.field:
        assert err.field.startswith(f"{top}[0][0]") and err.field.endswith("..."), str(err)
    else:  # past the parser's own limit (JSON, libyaml): the position instead of the field
        assert levels == 1000 and "at line" in err.message, str(err)


def test_nesting_of_block_mappings(tmp_path: Path) -> None:
    text = PROBLEM_TEXT + "".join("  " * i + f"k{i}:\n" for i in range(200))
    err = refused(load_fast, write(tmp_path, "p.yaml", text), None, "nested deeper", "(line 102)")
    assert err.field == "k0.k1.k2.k3..."


def test_nesting_at_the_limit_is_read(tmp_path: Path) -> None:
    deep: Any = "x"
    for _ in range(MAX_DEPTH - 2):  # the top level and stats are two levels
        deep = [deep]
    data = json.loads(PLAN_TEXT) | {"stats": {"deep": deep}}
    path = write(tmp_path, "plan.json", json.dumps(data))
    assert load_plan(path).stats["deep"] == deep
    data["stats"] = {"deep": [deep]}
    refused(load_plan, write(tmp_path, "plan.json", json.dumps(data)), None, "nested deeper")


def test_cyclic_api_data() -> None:
    loop: list[Any] = []
    loop.append(loop)
    with pytest.raises(InputError, match="nested deeper"):
        finishes(lambda: problem_from_data({"format": "dlotamp-problem/1", "name": loop}))


def billion_laughs(key: str = "id") -> str:
    """A YAML document of 403 bytes that expands to 9**9 strings at ``key``."""
    lines = ['a: &a ["x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    for prev, name in zip("abcdefgh", "bcdefghi", strict=True):
        lines.append(f"{name}: &{name} [" + ", ".join([f"*{prev}"] * 9) + "]")
    return "\n".join([*lines, f"{key}: *i", ""])


def test_billion_laughs_alias_bomb(tmp_path: Path) -> None:
    text = billion_laughs()
    assert len(text.encode()) == 403
    for load in (load_fast, load_plan):
        refused(
            load, write(tmp_path, "bomb.yaml", text), "b[0]", "aliases (*a) are not", "(line 2)"
        )


def test_alias_in_an_id_field(tmp_path: Path) -> None:
    text = replaced(PROBLEM_TEXT, "name: two-cables", "name: &n two-cables")
    text = replaced(text, "  - id: c1\n", "  - id: *n\n")
    refused(load_fast, write(tmp_path, "p.yaml", text), "cables[0].id", "YAML aliases (*n)")
    plan = replaced(PLAN_TEXT, '"manipulator": "m1"', '"manipulator": &m "m1"')
    plan = replaced(plan, '"manipulator": "m2"', '"manipulator": *m')
    refused(load_plan, write(tmp_path, "plan.yaml", plan), "action_sets[0][1].manipulator")


def test_message_of_a_shared_structure_is_short() -> None:
    """The DAG of the alias bomb, given as data: the message is built without its repr."""
    bomb: Any = ["x"] * 9
    for _ in range(8):
        bomb = [bomb] * 9
    problem = {"format": "dlotamp-problem/1", "name": "n", "cables": [{"id": bomb}]}
    with pytest.raises(InputError) as info:
        finishes(lambda: problem_from_data(problem, "p.yaml"))
    assert info.value.field == "cables[0].id" and "valid string" in info.value.message
    assert len(str(info.value)) < 200
    plan = {"format": "dlotamp-plan/1", "problem": "p", "action_sets": [[bomb]]}
    with pytest.raises(InputError) as info:
        finishes(lambda: plan_from_data(plan, "plan.json"))
    assert info.value.field == "action_sets[0][0]" and len(str(info.value)) < 200


@pytest.mark.parametrize(("name", "load"), [("p.yaml", load_fast), ("plan.json", load_plan)])
def test_fifo_is_refused_without_opening_it(tmp_path: Path, name: str, load: Loader) -> None:
    path = tmp_path / name
    os.mkfifo(path)
    refused(load, path, "", "not a regular file: a FIFO")


@pytest.mark.parametrize("load", [load_fast, load_plan])
def test_devices_and_directories_are_refused(tmp_path: Path, load: Loader) -> None:
    refused(load, Path("/dev/zero"), "", "not a regular file: a character device")
    refused(load, tmp_path, "", "not a regular file: a directory")


@pytest.mark.parametrize(("name", "load"), [("p.yaml", load_fast), ("plan.json", load_plan)])
def test_file_over_the_size_limit(tmp_path: Path, name: str, load: Loader) -> None:
    path = tmp_path / name
    with path.open("wb") as handle:
        handle.truncate(MAX_FILE_BYTES + 1)  # sparse: costs no disk
    refused(load, path, "", "larger than the limit of 16 MiB")
    path.write_text(PLAN_TEXT if name.startswith("plan") else PROBLEM_TEXT)
    with path.open("r+b") as handle:
        handle.truncate(MAX_FILE_BYTES)
    refused(load, path, "", "not valid")  # at the limit: read, then refused as text


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs /proc")
def test_file_longer_than_its_stat_size(monkeypatch: pytest.MonkeyPatch) -> None:
    """A /proc file says 0 bytes; the read itself stops after the limit."""
    monkeypatch.setattr(domain.reading, "MAX_FILE_BYTES", 64)
    refused(load_fast, Path("/proc/self/status"), "", "larger than the limit")


TAGS = [
    ("!!python/object:os.system x", "'!!python/object:os.system' is not supported"),
    ("!!python/name:os.system", "is not supported"),
    ("!!binary aGk=", "'!!binary' is not supported"),
    ("!!set {a, b}", "'!!set' is not supported"),
    ("!!omap [{a: 1}]", "'!!omap' is not supported"),
    ("!!timestamp 2001-12-14", "'!!timestamp' is not supported"),
    ("!local x", "'!local' is not supported"),
    ("!!int abc", "'abc' is not a valid int"),
    ('!!int ""', "'' is not a valid int"),
    ("!!bool maybe", "'maybe' is not a valid bool"),
    ("!!float x", "'x' is not a valid float"),
]


@pytest.mark.parametrize(("value", "words"), TAGS, ids=[t[0][:14] for t in TAGS])
def test_yaml_tags_beyond_json(tmp_path: Path, value: str, words: str) -> None:
    path = write(tmp_path, "p.yaml", replaced(PROBLEM_TEXT, "name: two-cables", f"name: {value}"))
    refused(load_fast, path, "name", words, "(line 4)")
    plan = replaced(PLAN_TEXT, '"hand-written"', value)
    refused(load_plan, write(tmp_path, "plan.yaml", plan), "stats.planner", words, "(line 7)")


@pytest.mark.parametrize(
    ("name", "old", "new", "field", "words"),
    [
        ("p.yaml", "length: 3.0", "length: .inf", "cables[0].length", "finite number"),
        ("p.yaml", "length: 3.0", "length: .nan", "cables[0].length", "finite number"),
        ("p.yaml", "length: 3.0", "length: 1.0e+999", "cables[0].length", "finite number"),
        ("p.yaml", "length: 3.0", "length: 3 m", "cables[0].length", "valid number"),
        ("p.yaml", "length: 3.0", f"length: {'9' * 90}", "cables[0].length", "less than"),
        ("p.json", '"length": 3.0', '"length": NaN', "cables[0].length", "finite number"),
        ("p.json", '"length": 3.0', '"length": -Infinity', "cables[0].length", "finite number"),
        ("p.json", '"length": 3.0', f'"length": 1{"0" * 400}.5', "cables[0].length", "finite"),
        ("p.yaml", "id: c1\n", "id: 5\n", "cables[0].id", "valid string"),
        ("p.yaml", "id: c1\n", "id: [c1]\n", "cables[0].id", "valid string"),
        ("p.yaml", "id: c1\n", "id: null\n", "cables[0].id", "valid string"),
        ("p.yaml", "id: c1\n", "id: true\n", "cables[0].id", "valid string"),
        (
            "p.yaml",
            "id: c1\n",
            f"id: c{'x' * 10**6}\n",
            "interlinks[0].between[0].cable",
            "unknown",
        ),
        ("p.yaml", "id: c1\n", "id: c1\n    <<: {x: 1}\n", "cables[0]['<<']", "unknown field"),
        ("p.json", '"id": "c1"', '"id": "c1", "id": "c2"', "cables[0].id", "duplicate key 'id'"),
        ("p.json", '"id": "c1"', '"id": "c1", "a\\nb": 1', "cables[0]['a\\nb']", "unknown field"),
        (
            "p.yaml",
            "name: two-cables",
            'name: two-cables\n"\\u2028x": 1',
            "['\\u2028x']",
            "unknown",
        ),
    ],
)
def test_odd_values(tmp_path: Path, name: str, old: str, new: str, field: str, words: str) -> None:
    base = PROBLEM_TEXT if name.endswith(".yaml") else PROBLEM_JSON
    refused(load_fast, write(tmp_path, name, replaced(base, old, new)), field, words)


def test_dates_and_equals_signs_are_plain_strings(tmp_path: Path) -> None:
    text = replaced(PROBLEM_TEXT, "name: two-cables", "name: 2001-12-14")
    assert load_fast(write(tmp_path, "p.yaml", text)).name == "2001-12-14"
    plan = replaced(PLAN_TEXT, '"hand-written"', "=")
    assert load_plan(write(tmp_path, "plan.yaml", plan)).stats["planner"] == "="


@pytest.mark.parametrize("name", ["p.yaml", "p.json", "plan.json"])
def test_byte_order_mark_is_accepted(tmp_path: Path, name: str) -> None:
    text = (
        PLAN_TEXT
        if name.startswith("plan")
        else PROBLEM_JSON
        if name.endswith("json")
        else PROBLEM_TEXT
    )
    path = write(tmp_path, name, b"\xef\xbb\xbf" + text.encode())
    loaded = load_plan(path) if name.startswith("plan") else load_fast(path)
    assert isinstance(loaded, Plan) or loaded.name == "two-cables"


def test_input_error_pickles() -> None:
    err = InputError("p.yaml", "cables[0].s", "is negative")
    back = pickle.loads(pickle.dumps(err))
    assert (back.source, back.field, back.message, str(back)) == (
        err.source, err.field, err.message, str(err)
    )  # fmt: skip


def test_failed_save_keeps_the_previous_plan(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "plan.json"
    path.write_text(PLAN_TEXT)
    before = path.read_bytes()
    plan = load_plan(path)

    def full(fd: int) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(OSError) as info:
        save_plan(plan, path)
    assert info.value.filename == str(path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]


SAVE_UNDER_FILE_SIZE_LIMIT = """
import resource, signal, sys
from domain import load_plan, save_plan
from domain.plan import Plan, ReleaseManipulator
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # the write fails with EFBIG instead
resource.setrlimit(resource.RLIMIT_FSIZE, (1024, resource.RLIM_INFINITY))
old = load_plan(sys.argv[1])
big = Plan(old.problem, tuple((ReleaseManipulator("m1"),) for _ in range(500)), {})
try:
    save_plan(big, sys.argv[1])
except OSError as exc:
    print("OSError", exc.errno, exc.filename)
"""


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX file size limit")
def test_save_under_a_file_size_limit_keeps_the_previous_plan(tmp_path: Path) -> None:
    """``ulimit -f 1``: the old plan stays byte for byte, no broken JSON, no temp file."""
    path = tmp_path / "plan.json"
    path.write_text(PLAN_TEXT)
    before = path.read_bytes()
    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(SAVE_UNDER_FILE_SIZE_LIMIT), str(path)],
        capture_output=True, text=True, cwd=ROOT, timeout=20,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["OSError", "27", str(path)], proc.stdout
    assert path.read_bytes() == before
    assert load_plan(path).problem == "two-cables"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]


def check_cli(path: Path) -> str:
    """``dlotamp check PATH`` in a subprocess (a hang fails after 20 s); returns the error."""
    proc = subprocess.run(
        [sys.executable, "-m", "tamp", "check", str(path)],
        capture_output=True, text=True, cwd=ROOT, timeout=20,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith(f"dlotamp: error: {path}: "), lines[0]
    return lines[0]


def test_cli_fifo(tmp_path: Path) -> None:
    path = tmp_path / "p.yaml"
    os.mkfifo(path)
    assert "FIFO" in check_cli(path)


def test_cli_alias_bomb(tmp_path: Path) -> None:
    assert ": b[0]: YAML aliases" in check_cli(write(tmp_path, "bomb.yaml", billion_laughs()))


def test_cli_deep_json(tmp_path: Path) -> None:
    path = write(
        tmp_path,
        "p.json",
        replaced(PROBLEM_JSON, '"name": "two-cables"', f'"name": {nested(1000)}'),
    )
    assert "nested deeper" in check_cli(path)


def test_cli_long_integer_and_list_key(tmp_path: Path) -> None:
    text = replaced(PROBLEM_TEXT, "length: 3.0", f"length: {LONG}")
    assert ": cables[0].length: integer literal of 5000 digits" in check_cli(
        write(tmp_path, "a.yaml", text)
    )
    text = replaced(PROBLEM_TEXT, PROBLEM_FIRST_CABLE, PROBLEM_FIRST_CABLE + "    ? [a]\n    : 1\n")
    assert ": cables[0]: mapping keys must be strings" in check_cli(write(tmp_path, "b.yaml", text))


@pytest.mark.parametrize(
    ("name", "load"),
    [
        ("p.yaml", load_fast),
        ("p.json", load_fast),
        ("plan.yaml", load_plan),
        ("plan.json", load_plan),
    ],
)
def test_more_values_than_the_limit(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, name: str, load: Loader
) -> None:
    monkeypatch.setattr(domain.reading, "MAX_VALUES", 1000)
    if name.startswith("plan"):
        text = replaced(PLAN_TEXT, '"hand-written"', json.dumps(list(range(2000))))
        field = "stats.planner"
    else:
        base = PROBLEM_TEXT if name.endswith(".yaml") else PROBLEM_JSON
        old = "name: two-cables" if name.endswith(".yaml") else '"name": "two-cables"'
        text = replaced(base, old, old.split(":")[0] + ": " + json.dumps([[0, 1]] * 600))
        field = "name"
    err = refused(load, write(tmp_path, name, text), None, "more than the limit of")
    assert err.field.startswith(field), str(err)


WITHOUT_LIBYAML = """
import sys, yaml
yaml.__with_libyaml__ = False  # the pure-Python parser, as where libyaml is not installed
import domain.reading
from domain import InputError, load_problem
assert domain.reading._Events is domain.reading._PyEvents
for path in sys.argv[1:]:
    try:
        print(load_problem(path, geometry=False).name)
    except InputError as exc:
        print(exc.field, "|", exc.message)
"""


def test_the_same_refusals_without_libyaml(tmp_path: Path) -> None:
    cases = {
        "bomb.yaml": billion_laughs(),
        "deep.yaml": replaced(PROBLEM_TEXT, "name: two-cables", f"name: {nested(1000)}"),
        "long.yaml": replaced(PROBLEM_TEXT, "length: 3.0", f"length: {LONG}"),
        "key.yaml": replaced(PROBLEM_TEXT, PROBLEM_FIRST_CABLE, PROBLEM_FIRST_CABLE + "    7: x\n"),
        "tag.yaml": replaced(PROBLEM_TEXT, "name: two-cables", "name: !!binary aGk="),
        "date.yaml": replaced(PROBLEM_TEXT, "name: two-cables", "name: 2001-12-14"),
    }
    paths = [str(write(tmp_path, name, text)) for name, text in cases.items()]
    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(WITHOUT_LIBYAML), *paths],
        capture_output=True, text=True, cwd=ROOT, timeout=20,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines() == [
        "b[0] | YAML aliases (*a) are not supported: write the value out (line 2)",
        f"name[0][0][0]... | nested deeper than the limit of {MAX_DEPTH} levels (line 4)",
        "cables[0].length | integer literal of 5000 digits is beyond the limit of 100 digits "
        "(line 14)",
        "cables[0] | mapping keys must be strings, got an integer 7 (quote the key to make it a "
        "string) (line 18)",
        "name | YAML tag '!!binary' is not supported: dlotamp files hold mappings, lists, "
        "strings, numbers, booleans and null (line 4)",
        "2001-12-14",
    ]


def test_a_float_in_exponent_form_without_a_dot_is_a_number(tmp_path: Path) -> None:
    assert "weight: 1.0" in PROBLEM_TEXT
    path = tmp_path / "exp.yaml"
    path.write_text(PROBLEM_TEXT.replace("weight: 1.0", "weight: 2e0", 1))
    problem = load_problem(path, geometry=False)
    assert problem.cables[0].weight == 2.0

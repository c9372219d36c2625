"""``dlotamp generate`` against hostile suite directories and sizes: a broken index, a FIFO
or a symbolic link where an output goes, hand-made problems beside the generated ones, and
runs too large to finish; each is one error line and exit 2 before anything is written, or
a suite that keeps what it held."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import pytest
import yaml

import tamp.generate
from tamp.cli.main import main
from tamp.generate import (
    MAX_CABLES,
    MAX_PROBLEMS,
    Generated,
    GenerationError,
    Options,
    generate_problem,
    iter_problems,
)
from tamp.generate.writer import WIDTH, dump_yaml
from tamp.suite.files import suite_files

ROOT = Path(__file__).parents[1]
NO_OPTIONS = Options()


@pytest.fixture(scope="module")
def hanging0() -> Generated:
    return generate_problem("hanging", 0)


@pytest.fixture
def quick(monkeypatch: pytest.MonkeyPatch, hanging0: Generated) -> list[int]:
    """``generate_problem`` made instant (hanging-0's data under each seed's name); returns
    the seeds asked for, in order."""
    asked: list[int] = []

    def fake(family: str, seed: int, options: Options = NO_OPTIONS) -> Generated:
        asked.append(seed)
        data = {**hanging0.data, "name": tamp.generate.problem_name(family, seed, options)}
        data["metadata"] = {**data["metadata"], "seed": seed}
        return Generated(family, seed, data, options)

    monkeypatch.setattr(tamp.generate, "generate_problem", fake)
    return asked


def generate(out: Path, *argv: str) -> int:
    return main(["-q", "generate", "hanging", *argv, "-o", str(out)])


def one_error_line(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("dlotamp: error:") and "\n" not in err, err
    return err


def listing(directory: Path) -> dict[str, bytes | str]:
    return {
        p.name: os.readlink(p) if p.is_symlink() else p.read_bytes() if p.is_file() else "other"
        for p in directory.iterdir()
    }


@pytest.mark.parametrize(
    "problems",
    [
        "[{file: [a, b]}]",
        "[{name: x}]",
        "[3]",
        "[a.yaml, {file: a.yaml}]",
    ],
)
def test_a_broken_index_is_refused_before_anything_is_written(
    problems: str, tmp_path: Path, capsys: pytest.CaptureFixture[str], quick: list[int]
) -> None:
    (tmp_path / "index.yaml").write_text(
        f"format: dlotamp-suite/1\nsuite: s\ncommands: []\nproblems: {problems}\n"
    )
    before = listing(tmp_path)
    assert generate(tmp_path) == 2
    err = one_error_line(capsys)
    assert "index.yaml" in err and "problems[" in err
    assert listing(tmp_path) == before


def test_an_index_command_that_is_not_a_string_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], quick: list[int]
) -> None:
    (tmp_path / "index.yaml").write_text("format: dlotamp-suite/1\ncommands: [[x]]\nproblems: []\n")
    assert generate(tmp_path) == 2
    assert "commands[0]" in one_error_line(capsys)
    assert quick == []


def test_a_fifo_named_like_an_output_is_refused_without_opening_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], quick: list[int]
) -> None:
    fifo = tmp_path / "hanging-0.yaml"
    os.mkfifo(fifo)
    # a reader, so that a writer opening the FIFO would not block but write into it
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    try:
        assert generate(tmp_path, "--force") == 2
        assert "not a regular file" in one_error_line(capsys)
        assert os.read(reader, 1 << 20) == b""  # nothing was written into it
    finally:
        os.close(reader)
    assert quick == []


def test_a_fifo_index_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], quick: list[int]
) -> None:
    os.mkfifo(tmp_path / "index.yaml")
    assert generate(tmp_path) == 2
    assert "index.yaml" in one_error_line(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["index.yaml"]


@pytest.mark.parametrize("name", ["hanging-0.yaml", "index.yaml"])
@pytest.mark.parametrize("target", ["../outside/deep/x.yaml", "../outside.yaml"])
def test_a_symbolic_link_named_like_an_output_writes_nothing_outside_the_suite(
    name: str, target: str, tmp_path: Path, capsys: pytest.CaptureFixture[str], quick: list[int]
) -> None:
    suite = tmp_path / "suite"
    suite.mkdir()
    if target == "../outside.yaml":
        (tmp_path / "outside.yaml").write_text("mine\n")
    (suite / name).symlink_to(target)
    assert generate(suite, "--force") == 2
    assert "symbolic link" in one_error_line(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["suite", *(["outside.yaml"] if target == "../outside.yaml" else [])]
    )
    if target == "../outside.yaml":
        assert (tmp_path / "outside.yaml").read_text() == "mine\n"
    assert [p.name for p in suite.iterdir()] == [name]


def test_a_dangling_symbolic_link_as_the_suite_directory_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], quick: list[int]
) -> None:
    (tmp_path / "suite").symlink_to("elsewhere/deep")
    assert generate(tmp_path / "suite") == 2
    one_error_line(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["suite"]


def test_problems_already_in_a_directory_without_index_stay_in_the_suite(
    tmp_path: Path, quick: list[int]
) -> None:
    for name in ("tutorial.yaml", "two_cables.yaml"):
        (tmp_path / name).write_bytes((ROOT / "problems" / name).read_bytes())
    (tmp_path / "hanging-0.yaml").write_text("replaced with --force\n")
    before = {p.name for p in suite_files([tmp_path])}
    assert generate(tmp_path, "-n", "2", "--force") == 0
    after = {p.name for p in suite_files([tmp_path])}  # what bench runs: the index's files
    assert after == before | {"hanging-1.yaml"}
    entries = yaml.safe_load((tmp_path / "index.yaml").read_text())["problems"]
    by_file = {e["file"]: e for e in entries}
    assert by_file["tutorial.yaml"]["name"] == "tutorial"
    assert by_file["two_cables.yaml"]["seed"] is None
    assert by_file["hanging-0.yaml"]["seed"] == 0
    assert [e["file"] for e in entries] == sorted(by_file)


def test_an_index_keeps_its_entries_and_its_plain_file_names(
    tmp_path: Path, quick: list[int]
) -> None:
    (tmp_path / "tutorial.yaml").write_bytes((ROOT / "problems" / "tutorial.yaml").read_bytes())
    (tmp_path / "index.yaml").write_text(
        "format: dlotamp-suite/1\nsuite: s\ncommands: [hand-made]\nproblems: [tutorial.yaml]\n"
    )
    assert generate(tmp_path, "--seed", "4") == 0
    index = yaml.safe_load((tmp_path / "index.yaml").read_text())
    assert index["commands"][0] == "hand-made" and len(index["commands"]) == 2
    assert {p.name for p in suite_files([tmp_path])} == {"tutorial.yaml", "hanging-4.yaml"}


@pytest.mark.parametrize(
    "argv",
    [
        ["-n", str(MAX_PROBLEMS + 1)],
        ["-n", "1000000"],
        ["--cables", str(MAX_CABLES + 1)],
        ["--cables", "900"],
    ],
)
def test_sizes_beyond_the_limits_exit_2_before_any_problem_is_made(
    argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str], quick: list[int]
) -> None:
    assert generate(tmp_path / "x", *argv) == 2
    assert argv[0] in one_error_line(capsys)
    assert quick == []
    assert not (tmp_path / "x").exists()


def test_the_limits_are_those_of_the_library() -> None:
    with pytest.raises(ValueError, match=str(MAX_PROBLEMS)):
        iter_problems("hanging", MAX_PROBLEMS + 1, 0)
    with pytest.raises(GenerationError, match=str(MAX_CABLES)):
        generate_problem("hanging", 0, Options(cables=MAX_CABLES + 1))


def test_each_problem_is_written_and_listed_as_it_is_made(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    quick: list[int],
) -> None:
    made = tamp.generate.generate_problem

    def third_fails(family: str, seed: int, options: Options = NO_OPTIONS) -> Generated:
        if seed == 2:
            listed = yaml.safe_load((tmp_path / "index.yaml").read_text())["problems"]
            assert [e["file"] for e in listed] == ["hanging-0.yaml", "hanging-1.yaml"]
            raise GenerationError("hanging-2: no valid scenario")
        return made(family, seed, options)

    monkeypatch.setattr(tamp.generate, "generate_problem", third_fails)
    assert generate(tmp_path, "-n", "5") == 2
    assert "hanging-2" in one_error_line(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "hanging-0.yaml",
        "hanging-1.yaml",
        "index.yaml",
    ]
    assert quick == [0, 1]


def test_problems_are_made_lazily(quick: list[int]) -> None:
    problems = iter_problems("hanging", MAX_PROBLEMS, 0)
    assert quick == []
    assert next(problems).name == "hanging-0"
    assert quick == [0]


def reference_block(value: Any, indent: str) -> list[str]:
    """The writer's layout rule, rendering every collection flat first (no shortcut)."""

    def flow(v: Any) -> str:
        text = yaml.safe_dump(v, default_flow_style=True, width=10**9, sort_keys=False)
        return text.removesuffix("\n...\n").strip()

    lines = []
    items = value.items() if isinstance(value, dict) else ((None, v) for v in value)
    for key, child in items:
        lead = f"{indent}{flow(key)}:" if key is not None else f"{indent}-"
        flat = flow(child)
        nested = isinstance(child, dict | list) and child
        if not nested or len(indent) + len(lead) + len(flat) < WIDTH:
            lines.append(f"{lead} {flat}")
        elif key is None and isinstance(child, dict):
            inner = reference_block(child, indent + "  ")
            lines += [f"{lead} {inner[0].lstrip()}", *inner[1:]]
        else:
            lines += [lead, *reference_block(child, indent + "  ")]
    return lines


@pytest.mark.parametrize("count", [1, 2, 45])
def test_a_long_index_is_laid_out_as_the_rule_says(count: int) -> None:
    entries = [
        {"file": f"b-{i}.yaml", "seed": i, "reason": "x " * (i % 60), "e": [], "n": [1.5, "a: b"]}
        for i in range(count)
    ]
    data = {"format": "f", "problems": entries, "k": {"a": [[1, 2]] * (count % 40)}}
    for _ in range(2):  # the second time from the memo
        assert dump_yaml(data) == "\n".join(reference_block(data, "")) + "\n"
    assert yaml.safe_load(dump_yaml(data)) == data

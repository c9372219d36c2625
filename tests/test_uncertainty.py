"""The optional ``uncertainty`` block of a problem file: read, defaulted, and refused when
hostile (exit 2 naming the field)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import CliRunner

from domain import InputError
from domain.model import CableUncertainty, Uncertainty
from domain.problem_io import problem_from_data

ROOT = Path(__file__).parents[1]
TWO = ROOT / "problems" / "two_cables.yaml"


def data(block: Any) -> dict[str, Any]:
    d: dict[str, Any] = yaml.safe_load(TWO.read_text())
    if block is not None:
        d["uncertainty"] = block
    return d


def test_no_block_is_nominal_only() -> None:
    assert problem_from_data(data(None)).uncertainty is None


def test_block_is_read_with_per_cable_overrides_and_defaults() -> None:
    block = {
        "bending_stiffness": 0.2,
        "weight": 0.05,
        "cables": {"c2": {"bending_stiffness": 0.3}},
        "interlink_length": 0.01,
        "clamp_position": 0.003,
    }
    u = problem_from_data(data(block)).uncertainty
    assert u == Uncertainty(
        cables=CableUncertainty(0.2, 0.0, 0.05),
        per_cable=(("c2", CableUncertainty(0.3, 0.0, 0.05)),),
        interlink_length=0.01,
        clamp_position=0.003,
        grip_position=0.0,
    )
    assert u.of("c1") == CableUncertainty(0.2, 0.0, 0.05)
    assert u.of("c2").bending_stiffness == 0.3
    assert problem_from_data(data({})).uncertainty == Uncertainty()


HOSTILE = [
    ({"bending_stiffness": -0.1}, "uncertainty.bending_stiffness"),
    ({"weight": 1.0}, "uncertainty.weight"),
    ({"torsional_stiffness": 2.5}, "uncertainty.torsional_stiffness"),
    ({"bending_stiffness": math.nan}, "uncertainty.bending_stiffness"),
    ({"weight": math.inf}, "uncertainty.weight"),
    ({"interlink_length": 1e300}, "uncertainty.interlink_length"),
    ({"clamp_position": -0.001}, "uncertainty.clamp_position"),
    ({"grip_position": "5 mm"}, "uncertainty.grip_position"),
    ({"cables": {"c1": {"weight": 7}}}, "uncertainty.cables.c1.weight"),
    ({"cables": {"c9": {"weight": 0.1}}}, "uncertainty.cables.c9"),
    ({"interlink_length": 0.4}, "uncertainty.interlink_length"),
    ({"stiffness": 0.1}, "uncertainty.stiffness"),
    ("lots", "uncertainty"),
]


@pytest.mark.parametrize(("block", "field"), HOSTILE, ids=[f for _, f in HOSTILE])
def test_hostile_blocks_are_refused_naming_the_field(block: Any, field: str) -> None:
    with pytest.raises(InputError) as err:
        problem_from_data(data(block), "bad.yaml")
    assert err.value.field == field, str(err.value)


@pytest.mark.parametrize(
    ("block", "field"),
    [
        ({"bending_stiffness": -0.2}, "uncertainty.bending_stiffness"),
        ({"weight": ".nan"}, "uncertainty.weight"),
        ({"interlink_length": "1e9"}, "uncertainty.interlink_length"),
        ({"weight": 1.5}, "uncertainty.weight"),
    ],
)
def test_cli_exits_2_naming_the_field(
    run_cli: CliRunner, tmp_path: Path, block: dict[str, str], field: str
) -> None:
    text = TWO.read_text() + "uncertainty:\n" + "".join(f"  {k}: {v}\n" for k, v in block.items())
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    out = run_cli("check", path)
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and "Traceback" not in out.stderr
    assert f"{path}: {field}:" in out.stderr

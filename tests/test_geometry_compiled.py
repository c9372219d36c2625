"""Compiled CasADi functions (geometry/compiled.py): same shapes as the interpreted ones,
a clean fallback without a C compiler, and a corrupted cache entry rebuilt (issue 12)."""

from __future__ import annotations

import logging
import os
from collections.abc import Iterator
from functools import partial
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from geometry import (
    Pose,
    RodParams,
    SolverOptions,
    banded_lapack,
    compiled,
    guess,
    planar,
    rod3d,
    solve_hanging,
    solve_segment,
)
from geometry.compiled import CompiledFunction, entry_key, wait_for_compiles
from geometry.fastcall import BufferedFunction

SMALL = SolverOptions(segments=4, planar_segments=6)
ROD = RodParams(2.0, 0.3, 0.2, 1.0)
START = Pose([0.0, 0.0, 1.0], [1, 0, 0])
ENDS = {
    "planar": Pose([1.2, 0.0, 0.8], [1, 0, 0]),
    "3d": Pose([1.0, 0.6, 1.1], [0, 1, 0], 0.3),
}


def _forget_functions() -> None:
    """Drop the per-process function objects so the next solve resolves them again."""
    for cached in (
        rod3d.rod_functions,
        banded_lapack._pivot_function,
        planar.planar_step_function,
        guess._curve_function,
        planar.planar_functions,
    ):
        cached.cache_clear()


@pytest.fixture
def fresh(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    monkeypatch.setenv(compiled.CACHE_ENV, str(tmp_path))
    _forget_functions()
    yield tmp_path
    wait_for_compiles(60.0)
    _forget_functions()


def _shapes() -> list[np.ndarray]:
    out = []
    for end in ENDS.values():
        shape = solve_segment(START, end, ROD, options=SMALL)
        assert shape.success
        out.append(shape.points(np.linspace(0.0, ROD.length, 9)))
    hanging = solve_hanging(START, ROD, options=SMALL)
    assert hanging.success
    out.append(hanging.points(np.linspace(0.0, ROD.length, 9)))
    return out


@pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")
def test_compiled_and_interpreted_paths_give_the_same_shapes(
    fresh: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv(compiled.COMPILER_ENV, "none")
    interpreted = _shapes()
    assert not any(wait_for_compiles(0.0).values())
    monkeypatch.delenv(compiled.COMPILER_ENV)
    _forget_functions()
    _shapes()  # builds, runs interpreted and compiles in the background
    states = wait_for_compiles(120.0)
    assert states and all(states.values()), states
    assert any(p.suffix == ".so" for p in fresh.iterdir())
    _forget_functions()  # a fresh start loads the libraries from the cache, no build
    native = _shapes()
    assert all(wait_for_compiles(0.0).values())
    for a, b in zip(interpreted, native, strict=True):
        assert np.allclose(a, b, rtol=0.0, atol=1e-9)


def test_without_a_compiler_the_interpreted_functions_are_used(
    fresh: Path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    monkeypatch.setenv(compiled.COMPILER_ENV, str(fresh / "no-such-cc"))
    with caplog.at_level(logging.DEBUG, logger="geometry.compiled"):
        shapes = _shapes()
    assert len(shapes) == 3 and not any(wait_for_compiles(0.0).values())
    assert "no C compiler" in caplog.text
    assert not any(p.suffix == ".so" for p in fresh.iterdir())


def _tiny() -> ca.Function:
    x = ca.SX.sym("x", 3)
    return ca.Function("tiny_square", [x], [x * x, ca.sum1(x)])


@pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")
def test_a_corrupted_cache_entry_is_rebuilt(fresh: Path) -> None:
    first = CompiledFunction("tiny_square", (3,), _tiny)
    x = np.array([1.0, 2.0, 3.0])
    first(x)
    assert first.wait(60.0)
    key = entry_key("tiny_square", (3,), _tiny)
    lib = fresh / f"{key}.so"
    assert lib.is_file()
    broken = fresh / "broken"
    broken.write_bytes(b"not a shared library")
    os.replace(broken, lib)  # a new file: the loaded library's mapping is untouched
    assert compiled.load_entry(key, "tiny_square") is None  # detected and removed
    assert not lib.exists()
    again = CompiledFunction("tiny_square", (3,), _tiny)
    squares, total = again(x)
    assert np.array_equal(squares, x * x) and total[0] == 6.0
    assert again.wait(60.0) and lib.is_file()
    assert compiled.load_entry(key, "tiny_square") is not None


def test_compiled_outputs_equal_the_virtual_machine_bitwise(fresh: Path) -> None:
    if compiled.compiler() is None:
        pytest.skip("no C compiler")
    build = partial(rod3d._merit_function, 3)
    fun = CompiledFunction("rod_merit", (3,), build)
    ref = BufferedFunction(build())
    rng = np.random.default_rng(1)
    x, par = rng.normal(size=8), rng.uniform(0.5, 1.5, ref.in_shapes[1][0])
    fun(x, par)
    assert fun.wait(60.0)
    for a, b in zip(fun(x, par), ref(x, par), strict=True):
        assert np.array_equal(a, b)

"""Compiled CasADi functions (geometry/compiled.py): same shapes as the interpreted ones,
a clean fallback without a C compiler, and a corrupted cache entry rebuilt (issue 12); no
compiler outlives its process, an entry others could write is refused, a truncated one is
rebuilt, dead builds and other versions are removed (issue 20)."""

from __future__ import annotations

import hashlib
import json
import logging
import os
import stat
import subprocess
import sys
import threading
import time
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
    compile_cache,
    compiled,
    outofplane,
    rod3d,
    solve_hanging,
    solve_segment,
    warm,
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
    for cached in warm.FACTORIES:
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


@pytest.mark.slow  # compiles every function into a fresh cache: ~25 s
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


# The cache cannot be turned against its user, and no compile outlives its process (issue 20).

needs_cc = pytest.mark.skipif(compiled.compiler() is None, reason="no C compiler")


def _alive(pid: int) -> bool:
    """True while process ``pid`` runs (a zombie waiting to be reaped is dead)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state not in ("Z", "X")


def _wait_dead(pids: list[int], within_s: float = 15.0) -> list[int]:
    """The pids still alive after ``within_s`` seconds."""
    deadline = time.monotonic() + within_s
    while time.monotonic() < deadline and any(_alive(p) for p in pids):
        time.sleep(0.1)
    return [p for p in pids if _alive(p)]


def _hanging_compiler(folder: Path) -> tuple[Path, Path]:
    """A compiler that never ends (a shell waiting on a ``sleep`` child) and the file where
    it writes its pid and its child's."""
    pids = folder / "pids"
    script = folder / "hang-cc"
    script.write_text(f'#!/bin/sh\nsleep 300 &\necho "$$ $!" > {pids}\nwait\n')
    script.chmod(0o755)
    return script, pids


def _read_pids(pids: Path, within_s: float = 30.0) -> list[int]:
    deadline = time.monotonic() + within_s
    while time.monotonic() < deadline:
        text = pids.read_text() if pids.exists() else ""
        if len(text.split()) == 2:
            return [int(p) for p in text.split()]
        time.sleep(0.05)
    raise AssertionError("the compiler never started")


_HANGING_CHILD = """
import sys, time
from pathlib import Path
import casadi as ca
import numpy as np
from geometry.compiled import CompiledFunction

def tiny():
    x = ca.SX.sym("x", 3)
    return ca.Function("tiny_hang", [x], [x * x])

f = CompiledFunction("tiny_hang", (3,), tiny)
print(f(np.ones(3))[0].sum(), flush=True)
pids = Path(sys.argv[1])
while not pids.exists() or len(pids.read_text().split()) < 2:
    time.sleep(0.05)
if sys.argv[2] == "linger":
    time.sleep(120)
"""


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc")
@pytest.mark.parametrize("end", ["exit", "sigkill", "sigterm"])
def test_a_hanging_compiler_ends_with_its_process(fresh: Path, end: str) -> None:
    script, pids = _hanging_compiler(fresh)
    env = {
        **os.environ,
        compiled.CACHE_ENV: str(fresh / "cache"),
        compiled.COMPILER_ENV: str(script),
    }
    mode = "exit" if end == "exit" else "linger"
    proc = subprocess.Popen([sys.executable, "-c", _HANGING_CHILD, str(pids), mode], env=env)
    compiler_pids = _read_pids(pids)
    if end == "sigkill":
        proc.kill()
    elif end == "sigterm":
        proc.terminate()
    proc.wait(60)
    if end == "exit":
        assert proc.returncode == 0
    assert _wait_dead(compiler_pids) == [], f"compiler processes outlived their process ({end})"
    assert not list((fresh / "cache").glob("*.so"))
    if end == "exit":  # a killed process cannot clean up: the next build removes them
        assert not list((fresh / "cache").glob(".build-*"))


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc")
def test_the_compile_timeout_kills_the_compiler_and_its_children(
    fresh: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    script, pids = _hanging_compiler(fresh)
    monkeypatch.setenv(compiled.COMPILER_ENV, str(script))
    monkeypatch.setattr(compiled, "COMPILE_TIMEOUT_S", 1.0)
    fun = CompiledFunction("tiny_square", (3,), _tiny)
    squares, _ = fun(np.array([1.0, 2.0, 3.0]))
    assert list(squares) == [1.0, 4.0, 9.0]
    compiler_pids = _read_pids(pids)
    assert not fun.wait(60.0)  # timed out: interpreted
    assert _wait_dead(compiler_pids) == []


def _planted_entry(folder: Path) -> Path:
    """A genuine entry of ``tiny_square`` built into ``folder``; returns its library."""
    fun = CompiledFunction("tiny_square", (3,), _tiny)
    fun(np.ones(3))
    assert fun.wait(60.0)
    return folder / f"{entry_key('tiny_square', (3,), _tiny)}.so"


def _loads_native() -> bool:
    fun = CompiledFunction("tiny_square", (3,), _tiny)
    fun(np.ones(3))
    return fun.native


@needs_cc
@pytest.mark.parametrize("planted", ["world-writable dir", "group-writable lib", "foreign lib"])
def test_an_entry_others_could_have_written_is_refused(
    fresh: Path, planted: str, caplog: pytest.LogCaptureFixture
) -> None:
    lib = _planted_entry(fresh)
    assert _loads_native()
    if planted == "world-writable dir":
        fresh.chmod(0o1777)
    elif planted == "group-writable lib":
        lib.chmod(0o666)
    else:
        if os.geteuid() != 0:
            pytest.skip("chown to another user needs root")
        os.chown(lib, 65534, 65534)
    with caplog.at_level(logging.WARNING, logger="geometry.compiled"):
        assert not _loads_native()
        assert not _loads_native()
    refusals = [r for r in caplog.records if "refused" in r.getMessage()]
    assert len(refusals) == 1, caplog.text  # said once
    compile_cache._warned.clear()


@needs_cc
def test_the_cache_directory_is_created_private(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    folder = tmp_path / "deeper" / "cache"
    monkeypatch.setenv(compiled.CACHE_ENV, str(folder))
    _planted_entry(folder)
    assert stat.S_IMODE(folder.stat().st_mode) == 0o700


_TRUNCATED_CHILD = """
import casadi as ca
import numpy as np
from geometry.compiled import CompiledFunction

def tiny():
    x = ca.SX.sym("x", 3)
    return ca.Function("tiny_cut", [x], [x * x])

f = CompiledFunction("tiny_cut", (3,), tiny)
print(f(np.array([1.0, 2.0, 3.0]))[0].sum(), f.wait(60.0))
"""


@needs_cc
def test_a_truncated_library_with_a_matching_record_is_rebuilt_not_loaded(fresh: Path) -> None:
    env = {**os.environ, compiled.CACHE_ENV: str(fresh)}
    run = partial(subprocess.run, [sys.executable, "-c", _TRUNCATED_CHILD], env=env)
    first = run(capture_output=True, text=True, timeout=120)
    assert first.returncode == 0 and first.stdout.split() == ["14.0", "True"], first.stderr
    (lib,) = fresh.glob("tiny_cut-*.so")
    data = lib.read_bytes()[: lib.stat().st_size * 6 // 10]
    lib.write_bytes(data)  # what a full disk or a kill leaves; the record says it is whole
    record = lib.with_suffix(".json")
    meta = json.loads(record.read_text())
    meta.update(sha256=hashlib.sha256(data).hexdigest(), size=len(data))
    record.write_text(json.dumps(meta))
    again = run(capture_output=True, text=True, timeout=120)
    assert again.returncode == 0, f"exit {again.returncode}: {again.stderr[-500:]}"  # no SIGBUS
    assert again.stdout.split() == ["14.0", "True"]
    assert "damaged" in again.stderr
    assert lib.stat().st_size > len(data)  # rebuilt whole


@needs_cc
def test_dead_builds_and_other_versions_are_removed(fresh: Path) -> None:
    dead, live = fresh / ".build-dead", fresh / ".build-live"
    for folder in (dead, live):
        folder.mkdir()
        (folder / "tiny_square.c").write_text("/* half a build */")
    (dead / "lock").touch()  # its process is gone: nobody holds the lock
    holder = compile_cache.try_lock(live / "lock")
    assert holder is not None
    old_record = {"sha256": "0", "size": 1, "name": "tiny_square", "parts": repr((3,))}
    for key, age in (("tiny_square-old", 3600.0), ("tiny_square-recent", 0.0)):
        (fresh / f"{key}.so").write_bytes(b"x")
        (fresh / f"{key}.json").write_text(json.dumps(old_record))
        past = time.time() - age
        os.utime(fresh / f"{key}.json", (past, past))
    (fresh / "rod_step-formerformat.so").write_bytes(b"x")
    (fresh / "rod_step-formerformat.sha256").write_text("0")
    try:
        lib = _planted_entry(fresh)
    finally:
        holder.close()
    names = {p.name for p in fresh.iterdir()}
    assert not dead.exists() and live.exists()
    assert "tiny_square-old.so" not in names and "tiny_square-old.json" not in names
    assert "tiny_square-recent.so" in names  # maybe another checkout's, in use
    assert not {"rod_step-formerformat.so", "rod_step-formerformat.sha256"} & names
    assert lib.name in names


@needs_cc
def test_an_entry_another_process_compiles_runs_interpreted_meanwhile(fresh: Path) -> None:
    key = entry_key("tiny_square", (3,), _tiny)
    holder = compile_cache.try_lock(compile_cache.lock_path(fresh, key))
    assert holder is not None
    try:
        fun = CompiledFunction("tiny_square", (3,), _tiny)
        squares, _ = fun(np.array([1.0, 2.0, 3.0]))
        assert list(squares) == [1.0, 4.0, 9.0]
        assert not fun.wait(2.0) and not list(fresh.glob("*.so"))  # waits for the holder
    finally:
        holder.close()  # the holder died without writing the entry: this process builds it
    assert fun.wait(60.0)
    assert len(list(fresh.glob("*.so"))) == 1


def test_a_function_named_unlike_its_entry_is_refused(fresh: Path) -> None:
    # an entry is written under the generated function's name and loaded under the
    # CompiledFunction's: a mismatch would rebuild it in every process (issue 21: the
    # out-of-plane elements were a map named 'map80_oop_element')
    wrong = CompiledFunction("tiny_other", (3,), _tiny)
    with pytest.raises(ValueError, match="tiny_square"):
        wrong(np.ones(3))
    for built in (outofplane._map_element(6),):
        assert built.name() == "oop_element"


def test_casadis_failed_allocation_is_a_memory_error(fresh: Path) -> None:
    # below a memory limit CasADi raises RuntimeError("std::bad_alloc") while building a
    # graph: it comes out as the MemoryError it is (the suite runner's out-of-memory row);
    # any other RuntimeError stays what it is
    def starved() -> ca.Function:
        raise RuntimeError(".../casadi/core/sx_elem.cpp: std::bad_alloc")

    def broken() -> ca.Function:
        raise RuntimeError("some other failure")

    with pytest.raises(MemoryError, match="bad_alloc"):
        CompiledFunction("tiny_starved", (3,), starved)(np.zeros(3))
    with pytest.raises(RuntimeError, match="some other failure"):
        CompiledFunction("tiny_broken", (3,), broken)(np.zeros(3))


def test_without_a_thread_to_compile_in_the_function_runs_interpreted(
    fresh: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def refuse(self: threading.Thread) -> None:
        raise RuntimeError("can't start new thread")

    monkeypatch.setattr(threading.Thread, "start", refuse)
    fun = CompiledFunction("tiny_square", (3,), _tiny)
    square, total = fun(np.arange(3.0))
    assert fun.wait(1.0) is False and not fun.native
    assert np.array_equal(np.ravel(square), [0.0, 1.0, 4.0]) and np.ravel(total)[0] == 3.0


def test_a_buffered_function_is_shared_by_threads_and_returns_its_own_arrays() -> None:
    # one buffer set per thread: concurrent callers each get their own answers, and an
    # output is a copy that the next call does not overwrite
    x = ca.SX.sym("x", 3)
    fun = BufferedFunction(ca.Function("twice", [x, ca.SX.sym("k")], [2 * x, ca.sum1(x)]))
    first, total = fun(np.array([1.0, 2.0, 3.0]), 0.0)
    fun(np.array([7.0, 8.0, 9.0]), 0.0)
    assert first.tolist() == [2.0, 4.0, 6.0] and total.tolist() == [6.0]
    wrong: list[int] = []

    def work(k: int) -> None:
        for i in range(300):
            v = np.full(3, float(k * 1000 + i))
            doubled, _ = fun(v, float(k))  # a float input as a (1,) array
            if not np.array_equal(doubled, 2 * v):
                wrong.append(k)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert wrong == []


@needs_cc
def test_a_verified_entry_that_does_not_load_below_a_memory_limit_is_out_of_memory_and_kept(
    fresh: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # below --memory-limit, dlopen of a whole library can fail for want of address space:
    # that is a MemoryError (an out-of-memory row), and the entry stays for other processes
    first = CompiledFunction("tiny_square", (3,), _tiny)
    first(np.array([1.0, 2.0, 3.0]))
    assert first.wait(60.0)
    key = entry_key("tiny_square", (3,), _tiny)
    lib = fresh / f"{key}.so"

    def no_room(name: str, path: str) -> ca.Function:
        raise RuntimeError(f"{path}: failed to map segment from shared object")

    monkeypatch.setattr(compiled.ca, "external", no_room)
    monkeypatch.setattr(compiled, "_memory_limited", lambda: True)
    with pytest.raises(MemoryError, match="below the memory limit"):
        compiled.load_entry(key, "tiny_square")
    assert lib.is_file()
    # without a limit the same failure is the library's: removed, to be rebuilt
    monkeypatch.setattr(compiled, "_memory_limited", lambda: False)
    assert compiled.load_entry(key, "tiny_square") is None
    assert not lib.exists()

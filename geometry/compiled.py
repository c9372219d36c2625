"""CasADi functions compiled to native code once per machine, kept in a user cache.

A :class:`CompiledFunction` is called like a :class:`~geometry.fastcall.BufferedFunction`.
On its first call it looks for a shared library of the function in the cache directory
(:func:`cache_dir`), keyed by the CasADi version, the function's name, its discretisation,
the compiler flags and the sources of the module that builds it and of the modules of the
package it uses. When one is there (and :mod:`geometry.compile_cache` finds it safe and
whole) it is loaded and the symbolic graph is never built: a fresh process pays a file
load, not the ~1 s of building the graphs. Otherwise the function is built and evaluated by
CasADi's virtual machine at once, while a background thread generates C code
(``casadi.CodeGenerator``), compiles it with the C compiler and writes the library to the
cache atomically; the compiled function replaces the interpreted one when it is ready and
gives the same outputs (the same operations in the same order; checked on a probe input
before the swap, else the interpreted function stays). One process compiles an entry at a
time (a lock per entry); the others run it interpreted meanwhile and then load its entry.

No compile outlives this process: the compiler runs under :mod:`geometry.compile_guard`,
which kills it and its children when this process ends (however it ends) or after
:data:`COMPILE_TIMEOUT_S`. A compile cut short leaves no entry; the next process starts it
again (``dlotamp bench`` builds every entry before its workers start,
:func:`geometry.warm.build_cache`).

Environment: ``DLOTAMP_CACHE_DIR`` (cache directory, default ``$XDG_CACHE_HOME/dlotamp``
or ``~/.cache/dlotamp``); ``DLOTAMP_CC`` (the compiler, default ``$CC``, else ``gcc``;
``none`` or an empty value disables compiling). Without a usable compiler the interpreted
functions are used, which a DEBUG log line says. Nothing happens at import time.
"""

from __future__ import annotations

import atexit
import contextlib
import hashlib
import inspect
import logging
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import weakref
from collections.abc import Callable
from functools import lru_cache, partial
from pathlib import Path
from types import ModuleType

import casadi as ca
import numpy as np

from geometry.compile_cache import (
    CACHE_ENV,
    LIB_SUFFIX,
    EntryState,
    cache_dir,
    elf_damage,
    entry_state,
    lib_path,
    lock_path,
    mark_used,
    prune,
    remove_entry,
    remove_stale_builds,
    safe_dir,
    try_lock,
    warn_once,
    write_entry,
)
from geometry.fastcall import BufferedFunction
from geometry.rotations import Array

log = logging.getLogger(__name__)

__all__ = ["CACHE_ENV", "CompiledFunction", "cache_dir", "compiler", "wait_for_compiles"]

COMPILER_ENV = "DLOTAMP_CC"
COMPILE_FLAGS = ("-O1", "-ffp-contract=off", "-fPIC", "-shared")
"""Flags of the compile: -O1 gives nearly all of -O2's speed in a quarter of its time; no
fused multiply-adds (GCC contracts ``a*b + c`` by default where the target has them, e.g.
aarch64), so compiled code rounds as numpy and CasADi's VM do, operation by operation."""
COMPILE_TIMEOUT_S = 600.0
"""Seconds a compile may take before its guard kills it."""


def compiler() -> str | None:
    """The C compiler's path from ``$DLOTAMP_CC`` / ``$CC`` / ``gcc``, or None when it is
    disabled (``none`` or empty) or not found."""
    name = os.environ.get(COMPILER_ENV, os.environ.get("CC", "gcc")).strip()
    if not name or name.lower() == "none":
        return None
    return shutil.which(name)


@lru_cache(maxsize=64)
def _source_digest(source: str) -> bytes:
    """The bytes of a builder's source file (read once per process and file)."""
    return Path(source).read_bytes()


@lru_cache(maxsize=32)
def _module_sources(module_name: str) -> tuple[str, ...]:
    """Source files of module ``module_name`` and of every module of its top-level package
    that it uses, transitively (functions, classes and modules in their namespaces): a
    graph built with a helper from another module changes when that module does."""
    package = module_name.partition(".")[0]
    seen: set[str] = set()
    todo = [module_name]
    while todo:
        name = todo.pop()
        module = sys.modules.get(name)
        if name in seen or module is None:
            continue
        seen.add(name)
        for value in vars(module).values():
            is_module = isinstance(value, ModuleType)
            dep = value.__name__ if is_module else getattr(value, "__module__", None)
            if isinstance(dep, str) and dep.partition(".")[0] == package and dep not in seen:
                todo.append(dep)
    files = (getattr(sys.modules[name], "__file__", None) for name in seen)
    return tuple(sorted(f for f in files if f and f.endswith(".py")))


def entry_key(name: str, parts: tuple[object, ...], builder: Callable[..., object]) -> str:
    """The cache key of one function: a digest of the CasADi version, the name, ``parts``
    (the discretisation), the compiler flags and the source files of ``builder``'s module
    and of the modules of its package that it uses (:func:`_module_sources`; they stand for
    the dlotamp version, whose metadata lookup would cost a fresh process milliseconds)."""
    target = builder.func if isinstance(builder, partial) else builder
    try:
        sources: tuple[str, ...] = (inspect.getsourcefile(target) or "",)
    except TypeError:
        sources = ()
    module = getattr(target, "__module__", None)
    if isinstance(module, str) and module in sys.modules:
        sources = tuple(sorted({*sources, *_module_sources(module)} - {""}))
    digest = hashlib.sha256()
    for item in (ca.CasadiMeta.version(), name, repr(parts), COMPILE_FLAGS):
        digest.update(repr(item).encode())
    for source in sources:
        if Path(source).is_file():  # not a builder defined in ``python -c`` ("<string>")
            digest.update(_source_digest(source))
    return f"{name}-{digest.hexdigest()[:24]}"


def load_entry(key: str, name: str) -> ca.Function | None:
    """The compiled function of cache entry ``key``, or None when it is missing, damaged
    (the entry is then removed, to be rebuilt) or unsafe to load (warned once; see
    :mod:`geometry.compile_cache`). Marks the entry used. Raises MemoryError when a verified
    entry does not load in a process below a memory limit (the entry is kept)."""
    folder = safe_dir(create=False)
    if folder is None:
        return None
    state, why = entry_state(folder, key)
    if state is EntryState.UNSAFE:
        warn_once(lib_path(folder, key), f"cache entry refused: {why}")
        return None
    if state is EntryState.DAMAGED:
        log.warning("cache entry %s is damaged (%s): rebuilding it", lib_path(folder, key), why)
        remove_entry(folder, key)
        return None
    if state is EntryState.MISSING:
        return None
    try:
        loaded = ca.external(name, str(lib_path(folder, key)))
    except RuntimeError as err:
        if _memory_limited():
            # the entry was verified just now (size, digest, ELF headers): below a memory
            # limit a library that does not load is the process short of memory, and the
            # entry stays for the processes that are not (building it here would fail too)
            raise MemoryError(f"loading {key} below the memory limit: {err}") from err
        log.warning("cache entry %s does not load (%s): rebuilding it", key, err)
        remove_entry(folder, key)
        return None
    mark_used(folder, key)
    return loaded


def _memory_limited() -> bool:
    """Whether this process runs below an address-space limit (``dlotamp bench
    --memory-limit`` sets one in each worker)."""
    try:
        import resource
    except ImportError:  # not on POSIX
        return False
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    return soft != resource.RLIM_INFINITY


def compile_entry(
    fun: ca.Function, key: str, cc: str, parts: tuple[object, ...] = ()
) -> ca.Function:
    """Generate C for ``fun``, compile it with ``cc`` (guarded: :func:`run_compiler`) and
    store it as cache entry ``key``; returns the loaded compiled function. Raises
    ``OSError`` / ``RuntimeError`` / ``subprocess.SubprocessError`` when the cache is
    refused or generating, compiling or loading fails."""
    folder = safe_dir(create=True)
    if folder is None:
        raise OSError(f"cache directory {cache_dir()} refused")
    remove_stale_builds(folder)
    build = Path(tempfile.mkdtemp(dir=folder, prefix=".build-"))
    alive = try_lock(build / "lock")  # held while this build lives (stale = lock free)
    with _RUNNING_LOCK:
        _BUILDS.add(build)
    try:
        # a fixed source name: the library's bytes do not depend on the temporary folder
        gen = ca.CodeGenerator(f"{fun.name()}.c", {"with_header": False})
        gen.add(fun)
        gen.generate(str(build) + os.sep)
        out = build / (key + LIB_SUFFIX)
        run_compiler(
            [cc, *COMPILE_FLAGS, f"{fun.name()}.c", "-o", out.name, "-lm"],
            cwd=build,
            # the compiler's own temporary files stay in the build folder
            env={**os.environ, "TMPDIR": str(build)},
        )
        data = out.read_bytes()
    finally:
        shutil.rmtree(build, ignore_errors=True)
        with _RUNNING_LOCK:
            _BUILDS.discard(build)
        if alive is not None:
            alive.close()
    damage = elf_damage(data)
    if damage is not None:
        raise OSError(f"the compiler wrote a broken library: {damage}")
    lib = write_entry(folder, key, data, fun.name(), parts)
    prune(folder, key)
    return ca.external(fun.name(), str(lib))


_GUARD = str(Path(__file__).with_name("compile_guard.py"))
_RUNNING: set[subprocess.Popen[bytes]] = set()
_BUILDS: set[Path] = set()
_RUNNING_LOCK = threading.Lock()
_AT_EXIT: list[bool] = []


def run_compiler(command: list[str], cwd: Path, env: dict[str, str]) -> None:
    """Run ``command`` under :mod:`geometry.compile_guard`: the compiler and its children
    are killed when this process ends (normally: an ``atexit`` hook; by a signal or a kill:
    the kernel's parent-death signal to the guard) or after :data:`COMPILE_TIMEOUT_S`.
    Raises ``subprocess.CalledProcessError`` when it fails or times out."""
    proc = subprocess.Popen(
        [sys.executable, "-I", "-S", _GUARD, str(COMPILE_TIMEOUT_S), str(os.getpid()), *command],
        cwd=cwd,
        env=env,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    with _RUNNING_LOCK:
        _RUNNING.add(proc)
        if not _AT_EXIT:
            atexit.register(stop_compiles)
            _AT_EXIT.append(True)
    try:
        out, err = proc.communicate()
    finally:
        with _RUNNING_LOCK:
            _RUNNING.discard(proc)
    if proc.returncode != 0:
        raise subprocess.CalledProcessError(proc.returncode, command, out, err)


def stop_compiles(wait_s: float = 2.0) -> None:
    """Kill every compile this process runs (their guards kill the compilers' process
    groups) and remove their build folders; registered with ``atexit`` at the first
    compile."""
    with _RUNNING_LOCK:
        running = list(_RUNNING)
    for proc in running:
        with contextlib.suppress(OSError):
            proc.terminate()
    for proc in running:
        try:
            proc.wait(wait_s)
        except subprocess.TimeoutExpired:
            proc.kill()
    with _RUNNING_LOCK:
        builds = list(_BUILDS)
    for build in builds:  # the compile threads may not run again before the process ends
        shutil.rmtree(build, ignore_errors=True)


def _same_outputs(a: BufferedFunction, b: BufferedFunction) -> bool:
    """Equal outputs (to 1e-12 relative, NaN where NaN) of two functions of one signature on
    a seeded probe input."""
    rng = np.random.default_rng(12)
    args = [rng.uniform(0.5, 1.5, int(np.prod(s))).reshape(s) for s in a.in_shapes]
    for x, y in zip(a(*args), b(*args), strict=True):
        if not np.allclose(x, y, rtol=1e-12, atol=1e-12, equal_nan=True):
            return False
    return True


_INSTANCES: weakref.WeakSet[CompiledFunction] = weakref.WeakSet()


def wait_for_compiles(timeout: float | None = None) -> dict[str, bool]:
    """Wait for the background compiles of every function used so far (each at most
    ``timeout`` s); returns ``{name and discretisation: native}``."""
    return {f"{f.name}{f.parts}": f.wait(timeout) for f in list(_INSTANCES) if f.started}


def _built(build: Callable[[], ca.Function], name: str) -> ca.Function:
    """``build()``, with CasADi's failed C++ allocation raised as the MemoryError it is.

    CasADi turns ``std::bad_alloc`` into a RuntimeError whose text names it, the only sign
    it gives; below a memory limit (``dlotamp bench --memory-limit``) building a graph is
    where it shows, and the suite runner reports a MemoryError as out of memory."""
    try:
        return build()
    except RuntimeError as err:
        if "bad_alloc" in str(err):
            raise MemoryError(f"building {name}: {err}") from err
        raise


class CompiledFunction:
    """A numeric CasADi function, native when a compiled library is cached or has been
    built, interpreted (CasADi's VM) until then or when no compiler is available.

    ``build()`` makes the symbolic ``casadi.Function`` (called at most once, only when no
    cached library exists); ``parts`` identify the discretisation. Thread-safe; outputs as
    :class:`~geometry.fastcall.BufferedFunction`.
    """

    def __init__(self, name: str, parts: tuple[object, ...], build: Callable[[], ca.Function]):
        self.name = name
        self.parts = parts
        self._build = build
        self._impl: BufferedFunction | None = None
        self._native = False
        self._lock = threading.Lock()
        self._done = threading.Event()
        _INSTANCES.add(self)

    @property
    def started(self) -> bool:
        """True once the function has been called (or waited for)."""
        return self._impl is not None

    @property
    def native(self) -> bool:
        """True when calls run compiled code."""
        return self._native

    def __call__(self, *args: Array | float) -> tuple[Array, ...]:
        impl = self._impl
        if impl is None:
            impl = self._resolve()
        return impl(*args)

    def wait(self, timeout: float | None = None) -> bool:
        """Wait for a background compile to end (at most ``timeout`` s); returns
        :attr:`native`."""
        if self._impl is None:
            self._resolve()
        self._done.wait(timeout)
        return self.native

    def _resolve(self) -> BufferedFunction:
        with self._lock:
            if self._impl is not None:
                return self._impl
            key = entry_key(self.name, self.parts, self._build)
            loaded = load_entry(key, self.name)
            if loaded is not None:
                self._impl = BufferedFunction(loaded)
                self._native = True
                self._done.set()
                return self._impl
            fun = _built(self._build, self.name)
            if fun.name() != self.name:
                # the entry would be written under one name and looked up under another
                raise ValueError(f"{self.name} builds a function named {fun.name()!r}")
            interpreted = BufferedFunction(fun)
            self._impl = interpreted
            cc = compiler()
            if cc is None:
                log.debug("no C compiler (%s): %s runs interpreted", COMPILER_ENV, self.name)
                self._done.set()
            else:
                worker = threading.Thread(
                    target=self._compile, args=(fun, key, cc, interpreted), daemon=True
                )
                try:
                    worker.start()
                except RuntimeError as err:  # no thread to spare (a memory limit, say)
                    log.debug("cannot compile %s in the background (%s): interpreted", key, err)
                    self._done.set()
            return interpreted

    def _compile(self, fun: ca.Function, key: str, cc: str, interpreted: BufferedFunction) -> None:
        try:
            folder = safe_dir(create=True)
            if folder is None:
                return  # refused (warned once): interpreted
            lock = try_lock(lock_path(folder, key))
            if lock is None:
                # another process compiles it: run interpreted until its entry is written
                log.debug("%s is compiled by another process: waiting for it", key)
                lock = try_lock(lock_path(folder, key), wait=True)
            if lock is None:
                return
            with lock:
                found = load_entry(key, self.name)  # another process may have just built it
                compiled = found if found is not None else compile_entry(fun, key, cc, self.parts)
            native = BufferedFunction(compiled)
            if _same_outputs(native, interpreted):
                self._impl, self._native = native, True
                log.debug("%s compiled with %s", self.name, cc)
            else:
                log.warning("compiled %s differs from the interpreted one: not used", self.name)
        except (OSError, RuntimeError, subprocess.SubprocessError) as err:
            log.debug("compiling %s failed (%s): it runs interpreted", self.name, err)
        finally:
            self._done.set()

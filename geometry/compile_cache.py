"""The files of the compiled-function cache: where it is, which entries are safe to load,
writing an entry, and removing what dead builds and other versions left.

An entry is two files in :func:`cache_dir`: ``KEY.so`` (the shared library) and
``KEY.json`` (``{"sha256", "size", "name", "parts"}`` of the library, written after it).
Loading an entry runs its code, so it is loaded only when

- the directory is owned by this user and not writable by group or others (created
  ``0700``), and so is the library (:func:`safe_dir`, :func:`entry_state`): otherwise a
  WARNING says so once and the functions run interpreted;
- the library is a regular file whose size and SHA-256, computed from the file, are the
  ones recorded, and whose ELF headers, program headers and section headers lie inside
  the file (a truncated library would be mapped and die of SIGBUS on first use): a
  damaged entry is removed and rebuilt.

A build runs in ``.build-*`` holding an exclusive ``flock`` on its ``lock`` file while it
lives; a build folder whose lock can be taken belongs to a dead process and is removed
(:func:`remove_stale_builds`). After an entry is written, entries of the same function and
discretisation with another key (another CasADi version, other sources), unused for
:data:`OTHER_VERSION_AGE_S`, and any entry unused for :data:`UNUSED_AGE_S` are removed
(:func:`prune`); loading an entry marks it used (the ``.json`` file's mtime).
"""

from __future__ import annotations

import contextlib
import enum
import fcntl
import hashlib
import json
import logging
import os
import shutil
import stat
import struct
import sys
import tempfile
import time
from pathlib import Path
from typing import IO, Any

log = logging.getLogger("geometry.compiled")

CACHE_ENV = "DLOTAMP_CACHE_DIR"
LIB_SUFFIX = ".so"
META_SUFFIX = ".json"
OTHER_VERSION_AGE_S = 600.0
"""An entry of another version of a function is removed once unused this long [s] (two
checkouts sharing a cache do not evict each other's entries while both are in use)."""
UNUSED_AGE_S = 30 * 86400.0
"""Any entry unused this long [s] is removed."""
_ORPHAN_AGE_S = 60.0
"""A library without its record, or a build folder without a lock, this old [s] is debris."""

_warned: set[str] = set()


class EntryState(enum.Enum):
    """What :func:`entry_state` found."""

    MISSING = "missing"
    UNSAFE = "unsafe"
    DAMAGED = "damaged"
    GOOD = "good"


def cache_dir() -> Path:
    """The directory of compiled functions: ``$DLOTAMP_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/dlotamp``, else ``~/.cache/dlotamp`` (created when first written)."""
    explicit = os.environ.get(CACHE_ENV)
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "dlotamp"


def warn_once(path: Path, message: str) -> None:
    """A WARNING about ``path``, the first time in this process."""
    if str(path) not in _warned:
        _warned.add(str(path))
        log.warning("%s: %s; the shape functions run interpreted", path, message)


def _unsafe(st: os.stat_result) -> str | None:
    """Why a file or directory with status ``st`` must not be trusted, or None."""
    if st.st_uid != os.geteuid():
        return f"owned by uid {st.st_uid}, not by this user (uid {os.geteuid()})"
    if st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        return f"writable by group or others (mode {stat.S_IMODE(st.st_mode):o})"
    return None


def safe_dir(create: bool) -> Path | None:
    """The cache directory if it is safe to load from (and, with ``create``, made ``0700``
    when missing); None when it is missing (without ``create``) or unsafe (warned once)."""
    folder = cache_dir()
    try:
        if create and not folder.exists():
            folder.parent.mkdir(parents=True, exist_ok=True)
            with contextlib.suppress(FileExistsError):
                folder.mkdir(mode=0o700)
        st = folder.lstat()
    except FileNotFoundError:
        return None
    except OSError as err:
        warn_once(folder, f"unusable cache directory ({err.strerror or err})")
        return None
    if stat.S_ISLNK(st.st_mode):
        st = folder.stat()
    why = "not a directory" if not stat.S_ISDIR(st.st_mode) else _unsafe(st)
    if why is not None:
        warn_once(folder, f"cache directory refused: {why}")
        return None
    return folder


def lib_path(folder: Path, key: str) -> Path:
    return folder / (key + LIB_SUFFIX)


def meta_path(folder: Path, key: str) -> Path:
    return folder / (key + META_SUFFIX)


def lock_path(folder: Path, key: str) -> Path:
    """The lock a process holds while it compiles entry ``key`` (others run the function
    interpreted and wait for the lock, then load the entry)."""
    return folder / f".{key}.lock"


def entry_state(folder: Path, key: str) -> tuple[EntryState, str]:
    """Whether entry ``key`` of the (safe) ``folder`` may be loaded, with the reason."""
    lib, meta = lib_path(folder, key), meta_path(folder, key)
    try:
        st = lib.lstat()
        record = json.loads(meta.read_bytes())
    except FileNotFoundError:
        return EntryState.MISSING, "no entry"
    except (OSError, ValueError) as err:
        return EntryState.DAMAGED, f"unreadable record ({err})"
    if not stat.S_ISREG(st.st_mode):
        return EntryState.UNSAFE, "the library is not a regular file"
    why = _unsafe(st)
    if why is not None:
        return EntryState.UNSAFE, f"library {why}"
    try:
        data = _read_nofollow(lib)
    except OSError as err:
        return EntryState.DAMAGED, f"unreadable library ({err.strerror or err})"
    if not isinstance(record, dict) or record.get("size") != len(data):
        return EntryState.DAMAGED, f"{len(data)} bytes, not the recorded size"
    if record.get("sha256") != hashlib.sha256(data).hexdigest():
        return EntryState.DAMAGED, "checksum mismatch"
    broken = elf_damage(data)
    if broken is not None:
        return EntryState.DAMAGED, broken
    return EntryState.GOOD, ""


def _read_nofollow(path: Path) -> bytes:
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    with os.fdopen(fd, "rb") as handle:
        return handle.read()


def elf_damage(data: bytes) -> str | None:
    """Why ``data`` is not a whole ELF file (headers, program headers and sections inside
    it), or None. Other formats (a Mach-O library on macOS) are not checked there."""
    if data[:4] != b"\x7fELF":
        return "not an ELF file" if sys.platform.startswith("linux") else None
    if len(data) < 52 or data[4] not in (1, 2) or data[5] not in (1, 2):
        return "truncated ELF header"
    end = "<" if data[5] == 1 else ">"
    wide = data[4] == 2
    try:
        if wide:
            phoff, shoff = struct.unpack_from(end + "QQ", data, 32)
            phentsize, phnum, shentsize, shnum = struct.unpack_from(end + "HHHH", data, 54)
        else:
            phoff, shoff = struct.unpack_from(end + "II", data, 28)
            phentsize, phnum, shentsize, shnum = struct.unpack_from(end + "HHHH", data, 42)
        if phoff + phnum * phentsize > len(data):
            return "program headers beyond the end of the file"
        if shoff + shnum * shentsize > len(data):
            return "section headers beyond the end of the file (truncated)"
        for i in range(phnum):
            at = phoff + i * phentsize
            if wide:
                (kind,) = struct.unpack_from(end + "I", data, at)
                offset, _, _, filesz = struct.unpack_from(end + "QQQQ", data, at + 8)
            else:
                kind, offset, _, _, filesz = struct.unpack_from(end + "IIIII", data, at)
            if kind == 1 and offset + filesz > len(data):  # PT_LOAD
                return f"loadable segment {i} beyond the end of the file (truncated)"
    except struct.error:
        return "truncated ELF headers"
    return None


def mark_used(folder: Path, key: str) -> None:
    with contextlib.suppress(OSError):
        os.utime(meta_path(folder, key))


def remove_entry(folder: Path, key: str) -> None:
    for path in (lib_path(folder, key), meta_path(folder, key)):
        with contextlib.suppress(OSError):
            path.unlink()


def write_entry(folder: Path, key: str, data: bytes, name: str, parts: tuple[object, ...]) -> Path:
    """Store library bytes ``data`` as entry ``key`` (library first, then its record; each
    written to a temporary file, fsynced and renamed); returns the library's path."""
    lib = lib_path(folder, key)
    _write_atomic(lib, data)
    record = {
        "sha256": hashlib.sha256(data).hexdigest(),
        "size": len(data),
        "name": name,
        "parts": repr(parts),
    }
    _write_atomic(meta_path(folder, key), json.dumps(record).encode())
    return lib


def _write_atomic(path: Path, data: bytes) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as out:
            out.write(data)
            out.flush()
            os.fsync(out.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def try_lock(path: Path, wait: bool = False) -> IO[bytes] | None:
    """An open file holding an exclusive ``flock`` on ``path`` (created), or None when
    another process holds it (with ``wait``, blocks until it can take it instead). The lock
    lasts until the file is closed or the process ends."""
    handle = os.fdopen(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o600), "ab")
    try:
        fcntl.flock(handle.fileno(), fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
    except OSError:
        handle.close()
        return None
    return handle


def remove_stale_builds(folder: Path) -> None:
    """Remove the build folders of dead processes (their lock is free), and lockless ones
    older than a minute."""
    for old in folder.glob(".build-*"):
        lock = old / "lock"
        if lock.exists():
            held = try_lock(lock)
            if held is None:
                continue  # a live build
            held.close()
        else:
            with contextlib.suppress(OSError):
                if time.time() - old.stat().st_mtime < _ORPHAN_AGE_S:
                    continue
        shutil.rmtree(old, ignore_errors=True)


def prune(folder: Path, keep: str, now: float | None = None) -> list[str]:
    """Remove entries of other versions of ``keep``'s function and discretisation unused for
    :data:`OTHER_VERSION_AGE_S`, any entry unused for :data:`UNUSED_AGE_S`, records of the
    old format (``.sha256``) and libraries without a record; returns the removed keys."""
    now = time.time() if now is None else now
    mine = _record(meta_path(folder, keep))
    removed = []
    for meta in folder.glob("*" + META_SUFFIX):
        key = meta.name[: -len(META_SUFFIX)]
        if key == keep:
            continue
        try:
            age = now - meta.stat().st_mtime
        except OSError:
            continue
        record = _record(meta)
        same = mine is not None and record is not None
        same = same and all(record.get(f) == mine.get(f) for f in ("name", "parts"))  # type: ignore[union-attr]
        if age > UNUSED_AGE_S or (same and age > OTHER_VERSION_AGE_S):
            remove_entry(folder, key)
            removed.append(key)
    for old in folder.glob("*.sha256"):
        removed.append(old.stem)
        old.unlink(missing_ok=True)
        lib_path(folder, old.stem).unlink(missing_ok=True)
    for lib in folder.glob("*" + LIB_SUFFIX):
        with contextlib.suppress(OSError):
            orphan = not meta_path(folder, lib.stem).exists()
            if orphan and now - lib.stat().st_mtime > _ORPHAN_AGE_S:
                lib.unlink()
                removed.append(lib.stem)
    for key in removed:
        log.debug("pruned cache entry %s", key)
        lock = try_lock(lock_path(folder, key)) if lock_path(folder, key).exists() else None
        if lock is not None:
            lock_path(folder, key).unlink(missing_ok=True)
            lock.close()
    return removed


def _record(meta: Path) -> dict[str, Any] | None:
    try:
        data = json.loads(meta.read_bytes())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None

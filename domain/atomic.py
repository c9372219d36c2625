"""Writing output files atomically: a temporary file beside the target, then a rename.

A failed or interrupted write (disk full, file size limit, a signal) leaves the previous file
as it was and no partial output behind.
"""

from __future__ import annotations

import contextlib
import os
import stat
import tempfile
from pathlib import Path


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically; creates missing parent directories.

    Raises ``OSError`` (with ``filename`` set to ``path``) when the file cannot be written;
    ``path`` is then unchanged.
    """
    write_bytes_atomic(path, text.encode("utf-8"))


def write_bytes_atomic(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically, as :func:`write_text_atomic` does for text.

    The new file gets the mode of the file it replaces, or the umask's default for a new one
    (``mkstemp`` alone would leave it readable by its owner only). An existing target that is
    not a regular file (``/dev/null``, a FIFO) is written in place: a rename would replace
    the device node itself. A symbolic link is followed: its target is replaced.
    """
    target = Path(os.path.realpath(path))
    if target.exists() and not target.is_file() and not target.is_dir():
        with open(target, "wb") as handle:
            handle.write(data)
        return
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        if exc.filename is None:
            exc.filename = str(target)
        raise
    try:
        with os.fdopen(fd, "wb") as handle:
            os.fchmod(handle.fileno(), _mode_for(target))
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and exc.filename is None:
            exc.filename = str(target)
        raise


def _mode_for(target: Path) -> int:
    try:
        return stat.S_IMODE(target.stat().st_mode)
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask

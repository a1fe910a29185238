"""Atomic file writes: a reader sees the old file or the new one, never half of one."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["atomic_write_bytes", "atomic_write_text", "umask_mode"]


def umask_mode(base: int = 0o666) -> int:
    """``base`` with the process umask applied, the mode ``open()`` would give a new file."""
    # os.umask can only be read by setting it; restore it at once.
    mask = os.umask(0)
    os.umask(mask)
    return base & ~mask


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename.

    A ``path`` that exists but is not a regular file (a folder, a device) is refused with
    ``FileExistsError`` before anything is written.

    The new file gets the mode a plain ``open(path, "w")`` would give it (the umask is
    respected, unlike ``mkstemp``'s 0600). On any failure the temporary file is removed and
    an existing ``path`` is left as it was.
    """
    path = Path(path)
    if path.exists() and not path.is_file():
        # os.replace would put a regular file in place of a device such as /dev/null.
        raise FileExistsError(f"{path}: exists and is not a regular file; not replaced")
    folder = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        os.chmod(tmp, umask_mode())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """:func:`atomic_write_bytes` of ``text`` encoded as UTF-8."""
    return atomic_write_bytes(path, text.encode("utf-8"))

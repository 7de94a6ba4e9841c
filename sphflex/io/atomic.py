"""Atomic file writes: write to a temporary name in the same folder, then rename.

A killed process leaves either the old file or the new one, never half a file. A write that
fails because of where it goes (no permission, a read-only file system, a path under a regular
file, a full disk, an exceeded quota) raises :class:`~sphflex.errors.OutputError` with a message
a user can act on, and leaves no temporary file behind.
"""
from __future__ import annotations

import contextlib
import errno
import os
import re
import tempfile

from ..errors import OutputError

#: errors that say something about the output's place, not about sphflex
OUTPUT_ERRNOS = {errno.EACCES, errno.EPERM, errno.EROFS, errno.ENOSPC, errno.EDQUOT, errno.ENOENT,
                 errno.ENOTDIR, errno.EISDIR, errno.EEXIST}
#: errors that only a write gives (a failed read inside a write block is not the output's fault)
WRITE_ERRNOS = {errno.EROFS, errno.ENOSPC, errno.EDQUOT}


def _errno_of(exc: OSError):
    if exc.errno:
        return exc.errno
    # HDF5 and VTK put the system's errno in the text only
    m = re.search(r"errno = (\d+)", str(exc))
    return int(m.group(1)) if m else None


def output_error(exc: OSError, path: str, codes=OUTPUT_ERRNOS) -> OutputError | None:
    """The :class:`OutputError` for ``exc`` raised while writing ``path``, or None when ``exc`` is
    not about the output's place (then it is a bug, reported as such)."""
    code = _errno_of(exc)
    if code not in codes:
        return None
    where = exc.filename if isinstance(exc.filename, str) else path
    if code == errno.ENOSPC:
        return OutputError(f"no space left on device writing {path}")
    if code == errno.EDQUOT:
        return OutputError(f"disk quota exceeded writing {path}")
    return OutputError(f"cannot write to {where}: {os.strerror(code)}")


@contextlib.contextmanager
def output_errors(path: str, codes=OUTPUT_ERRNOS, within: str | None = None):
    """Turn an :class:`OSError` about the output's place, raised in the block, into an
    :class:`OutputError` that names ``path``. ``within``: translate only errors about files
    in that folder (or about no named file), so that a failed read of an input stays what it is."""
    try:
        yield
    except OutputError:
        raise
    except OSError as exc:
        if within is not None and isinstance(exc.filename, str):
            inside = os.path.abspath(exc.filename) + os.sep
            if not inside.startswith(os.path.abspath(within) + os.sep):
                raise
        err = output_error(exc, path, codes)
        if err is None:
            raise
        raise err from exc


def writable_dir(path: str):
    """Check, without writing anything, that the folder ``path`` exists and can be written to or
    can be created: raise :class:`OutputError` if not. (Root passes permission checks; a
    read-only file system or a regular file in the path is still caught.)"""
    p = os.path.abspath(path)
    while not os.path.exists(p):
        parent = os.path.dirname(p)
        if parent == p:
            break
        p = parent
    if not os.path.isdir(p):
        raise OutputError(f"cannot write to {path}: {p} is not a directory")
    if not os.access(p, os.W_OK | os.X_OK):
        raise OutputError(f"cannot write to {path}: {os.strerror(errno.EACCES)}")


@contextlib.contextmanager
def atomic_path(path: str):
    """Yield a temporary path next to ``path``; rename it to ``path`` if the block succeeds."""
    folder = os.path.dirname(os.path.abspath(path))
    base = os.path.basename(path)
    with output_errors(path):
        os.makedirs(folder, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{base}.", suffix=".tmp", dir=folder)
        os.close(fd)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)   # mkstemp makes 0600 files; give the usual permissions
    try:
        with output_errors(path, WRITE_ERRNOS):
            yield tmp
        with output_errors(path):
            os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.remove(tmp)
        raise


def write_text(path: str, text: str):
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)

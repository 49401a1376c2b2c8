"""Write files atomically: into a temporary file beside the target, then rename."""

from __future__ import annotations

import contextlib
import os
import pathlib
import tempfile

__all__ = ["stage_bytes", "write_bytes_atomic"]


def _file_mode():
    # mkstemp creates files readable by the owner only; give outputs the usual
    # umask-governed mode instead (reading the umask means setting it, so set it back).
    umask = os.umask(0o022)
    os.umask(umask)
    return 0o666 & ~umask


def stage_bytes(path, data):
    """Write `data` to a new temporary file in the directory of `path`.

    Parameters
    ----------
    path : pathlib.Path
        The final destination (not touched).
    data : bytes
        The whole content.

    Returns
    -------
    pathlib.Path
        The temporary file, to be renamed onto `path` with :func:`os.replace`. It is
        removed again if writing fails.
    """
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, _file_mode())
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return pathlib.Path(tmp)


def write_bytes_atomic(path, data):
    """Write `data` to `path` so that `path` is either unchanged or complete.

    Parameters
    ----------
    path : str or os.PathLike
        Destination; its directory must exist.
    data : bytes
        The whole content.

    Returns
    -------
    pathlib.Path
        `path`.
    """
    path = pathlib.Path(path)
    tmp = stage_bytes(path, data)
    try:
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return path

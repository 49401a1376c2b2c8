"""Write files atomically: into a temporary file beside the target, then rename.

The temporary file is named ``.NAME.RANDOM.tmp`` (hidden, and recognisable as a leftover of
a killed run); when that would be longer than the file system allows although ``NAME`` is
not, the end of ``NAME``'s stem is cut and marked ``~`` (its last suffix, such as ``.png``,
is kept: ``.STE~.png.RANDOM.tmp``).
"""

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


#: Bytes of the random part of a name from :func:`tempfile.mkstemp`, and of ``.tmp``.
_RANDOM, _SUFFIX = 8, ".tmp"


def _name_max(folder):
    """The longest file name, in bytes, that `folder`'s file system takes (255 if unknown)."""
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError, AttributeError):
        return 255


def _prefix(path):
    """The temporary file's prefix for `path`: ``.NAME.``, or ``.STE~.SUFFIX.`` if too long.

    Raises InputError, naming `path`, when `path`'s own name is too long.
    """
    name_max = _name_max(path.parent if str(path.parent) else ".")
    size = len(os.fsencode(path.name))
    if size > name_max:
        from .errors import InputError

        raise InputError(
            f"{path}: the file name is too long ({size} bytes; its file system takes at "
            f"most {name_max})"
        )
    room = name_max - _RANDOM - len(_SUFFIX)
    prefix = f".{path.name}."
    if len(os.fsencode(prefix)) <= room:
        return prefix
    stem, tail = path.name[: -len(path.suffix)] if path.suffix else path.name, path.suffix
    while stem and len(os.fsencode(f".{stem}~{tail}.")) > room:
        stem = stem[:-1]
    return f".{stem}~{tail}."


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

    Raises
    ------
    InputError
        When `path`'s name is longer than its file system allows (naming `path`, not the
        temporary file).
    OSError
        When the file cannot be written.
    """
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=_prefix(path), suffix=_SUFFIX)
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

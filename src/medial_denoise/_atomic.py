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
import signal
import sys
import tempfile

__all__ = ["remove_staged", "stage_bytes", "write_bytes_atomic", "write_files_atomic"]

#: The temporary files this process has staged and not yet renamed or removed. A stop
#: (Ctrl-C, SIGTERM) can fall between two steps of a write, after a file is staged and before
#: its writer has it in hand to remove; :func:`remove_staged` deletes what is left.
_STAGED = set()
#: The signals the command line turns into KeyboardInterrupt: held back while a temporary
#: file is created and recorded, so that none is made without being recorded.
_STOPS = {
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
}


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
    from .errors import InputError

    name_max = _name_max(path.parent if str(path.parent) else ".")
    try:
        size = len(os.fsencode(path.name))
    except UnicodeEncodeError:  # a name from the input (--id-field) under an ASCII locale
        raise InputError(
            f"{path}: the file name cannot be written in this system's encoding of file names "
            f"({sys.getfilesystemencoding()}); run under a UTF-8 locale (LC_ALL=C.UTF-8)"
        ) from None
    if size > name_max:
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
    prefix = _prefix(path)
    with _stops_held():
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=prefix, suffix=_SUFFIX)
        _STAGED.add(tmp)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, _file_mode())
    except BaseException:
        _remove(tmp)
        raise
    return pathlib.Path(tmp)


@contextlib.contextmanager
def _stops_held():
    """Hold back :data:`_STOPS` in the block (where the platform can): they arrive after it."""
    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover - not on POSIX
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, _STOPS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _remove(tmp):
    with contextlib.suppress(OSError):
        os.unlink(tmp)
    _STAGED.discard(str(tmp))


def _commit(tmp, path):
    os.replace(tmp, path)
    _STAGED.discard(str(tmp))


def remove_staged():
    """Remove the temporary files this process staged and left (a write that was stopped).

    Returns
    -------
    int
        How many were still there.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     staged = stage_bytes(pathlib.Path(tmp) / "a.txt", b"x")  # then a stop
    ...     remove_staged(), staged.exists()
    (1, False)
    """
    left = 0
    for tmp in list(_STAGED):
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
            left += 1
        _STAGED.discard(tmp)
    return left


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
    write_files_atomic({path: data})
    return path


def write_files_atomic(contents):
    """Write several files all or nothing: every one is staged before any is renamed.

    Parameters
    ----------
    contents : dict of pathlib.Path to bytes
        Each destination (its directory must exist) and its whole content.

    Returns
    -------
    list of pathlib.Path
        The destinations, in the order given.

    Raises
    ------
    InputError, OSError
        As :func:`stage_bytes`; no temporary file is left, and no destination is touched
        unless every file could be staged.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     a, b = pathlib.Path(tmp) / "a.txt", pathlib.Path(tmp) / "b.txt"
    ...     written = write_files_atomic({a: b"1", b: b"2"})
    ...     [p.read_bytes() for p in written], sorted(p.name for p in a.parent.iterdir())
    ([b'1', b'2'], ['a.txt', 'b.txt'])
    """
    staged = {}
    try:
        for path, data in contents.items():
            staged[path] = stage_bytes(path, data)
        for path in contents:
            _commit(staged[path], path)
            del staged[path]
    finally:
        for tmp in staged.values():
            _remove(tmp)
    return list(contents)

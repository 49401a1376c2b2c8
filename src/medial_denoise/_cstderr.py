"""Capture what C libraries write straight to file descriptor 2 (libtiff's messages).

libtiff, under Pillow, prints its warnings and errors with ``fprintf(stderr, ...)``: they
bypass Python's ``sys.stderr`` and the command line's one-line messages. Reading through
:func:`captured_c_stderr` collects those lines instead, so the reader can fold them into its
own error or warning. The redirection is process-wide, so captures are serialised by a lock
and kept as short as one decode.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
import threading

__all__ = ["captured_c_stderr"]

_LOCK = threading.RLock()  # re-entrant: a capture may sit inside another


@contextlib.contextmanager
def captured_c_stderr():
    r"""Redirect file descriptor 2 to a temporary file; yield the list its lines land in.

    The list is filled when the block exits (also on an exception). Where descriptor 2 is not
    open, nothing is redirected and the list stays empty.

    Examples
    --------
    >>> with captured_c_stderr() as lines:
    ...     _ = os.write(2, b"TIFFFetchNormalTag: Incorrect count\n")
    >>> lines
    ['TIFFFetchNormalTag: Incorrect count']
    """
    lines = []
    with _LOCK:
        try:
            saved = os.dup(2)
        except OSError:
            yield lines
            return
        with tempfile.TemporaryFile() as tmp:
            with contextlib.suppress(AttributeError, OSError, ValueError):
                sys.stderr.flush()
            os.dup2(tmp.fileno(), 2)
            try:
                yield lines
            finally:
                os.dup2(saved, 2)
                os.close(saved)
                tmp.seek(0)
                text = tmp.read(65536).decode("utf-8", "replace")
                lines.extend(" ".join(s.split()) for s in text.splitlines() if s.strip())

"""``OUT/manifest.csv``: one row per task of a batch, so that a rerun skips what is done.

Columns: ``input``, ``shape`` (the feature id, empty for a one-shape file), ``name`` (the
output stem), ``status`` (``ok``: done by this run; ``skipped``: done by an earlier run with
the same hash, outputs still present; ``failed``), ``error`` (one line), ``seconds``,
``nodes``, ``kept``, ``restored``, ``pruned`` (node counts), ``outputs`` (file names in OUT,
``;``-separated) and ``hash`` (:meth:`BatchOptions.task_hash`: options, name and content).

While a batch runs, each finished task is appended as one line with a single ``write``
(so that a batch killed at any moment leaves at worst one cut last line, which the next run
ignores because its hash is short); when it ends, the file is rewritten atomically with one
row per task, in task order, followed by the rows of earlier tasks this run did not list.
One batch at a time writes into a folder: :meth:`Manifest.start` locks it (``flock`` on the
folder, released when the batch ends or dies) and refuses a second batch.
"""

from __future__ import annotations

import csv
import errno
import io
import os
import pathlib
import re
from dataclasses import astuple, dataclass, fields

from ..errors import MedialDenoiseError

__all__ = ["MANIFEST_NAME", "FolderInUseError", "Manifest", "ManifestRow"]

#: File name of the manifest in the output folder.
MANIFEST_NAME = "manifest.csv"

_HASH = re.compile(r"[0-9a-f]{64}\Z")
_STATUSES = ("ok", "skipped", "failed")


@dataclass(frozen=True)
class ManifestRow:
    """One row of the manifest (see the module docstring for the columns).

    Examples
    --------
    Every field is text, as in the CSV file:

    >>> row = ManifestRow("a.png", "", "a", "done", seconds="0.12", nodes="137")
    >>> row.status, row.nodes, row.error
    ('done', '137', '')
    """

    input: str
    shape: str
    name: str
    status: str
    error: str = ""
    seconds: str = ""
    nodes: str = ""
    kept: str = ""
    restored: str = ""
    pruned: str = ""
    outputs: str = ""
    hash: str = ""

    @property
    def key(self):
        """The key ``(input, shape)`` (tuple of str)."""
        return (self.input, self.shape)

    @property
    def output_names(self):
        """The output file names (list of str)."""
        return [n for n in self.outputs.split(";") if n]

    @classmethod
    def parse(cls, values):
        """Return the row of a list of CSV fields, or None when it is cut or malformed."""
        if len(values) != len(fields(cls)):
            return None
        row = cls(*values)
        if row.status not in _STATUSES or not (_HASH.match(row.hash) or row.status == "failed"):
            return None
        return row


COLUMNS = tuple(f.name for f in fields(ManifestRow))


class FolderInUseError(MedialDenoiseError, BlockingIOError):
    """Another batch holds the output folder (see :meth:`Manifest.start`)."""


def _lock_folder(folder):
    """An open descriptor of `folder` holding its exclusive ``flock`` where it has one."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not on POSIX
        return None
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise FolderInUseError(errno.EWOULDBLOCK, "another batch is writing into it") from None
    except OSError:  # a file system without flock on folders: go on unlocked
        pass
    return fd


def _csv_line(values):
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow(values)
    return buf.getvalue()


class Manifest:
    """The manifest of an output folder: the rows of earlier runs, and this run's log.

    Parameters
    ----------
    out_dir : path-like
        The output folder; the manifest is ``out_dir / MANIFEST_NAME``.

    Examples
    --------
    >>> import tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> m = Manifest(tmp.name)
    >>> m.start()
    >>> m.record(ManifestRow("a.png", "", "a", "failed", error="a.png: no such file"))
    >>> m.finish()
    >>> Manifest(m.out_dir).previous[("a.png", "")].status
    'failed'
    >>> tmp.cleanup()
    """

    def __init__(self, out_dir):
        self.out_dir = pathlib.Path(out_dir)
        self.path = self.out_dir / MANIFEST_NAME
        self.previous = self._load()
        self._rows = {}
        self._fd = None
        self._lock = None

    def _load(self):
        try:
            # surrogateescape: a file name that is not UTF-8 comes back as it was written
            text = self.path.read_bytes().decode("utf-8", errors="surrogateescape")
        except FileNotFoundError:
            return {}
        rows = {}
        for values in csv.reader(io.StringIO(text)):
            if tuple(values) == COLUMNS:
                continue
            row = ManifestRow.parse(values)
            if row is not None:
                rows[row.key] = row  # the last row of a task wins
        return rows

    def is_done(self, key, task_hash):
        """Whether an earlier run did task `key` with this hash and its outputs are there."""
        row = self.previous.get(key)
        return (
            row is not None
            and row.status in ("ok", "skipped")
            and row.hash == task_hash
            and all((self.out_dir / n).is_file() for n in row.output_names)
        )

    def start(self):
        """Lock the folder, rewrite the manifest without cut lines, open it for appending.

        Raises
        ------
        FolderInUseError
            A ``BlockingIOError`` too: another batch holds the folder (its temporary
            files and manifest rows would be lost).
        """
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self._lock = _lock_folder(self.out_dir)
        self.previous = self._load()  # as the batch that held the folder left it
        self._write(list(self.previous.values()))
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)

    def record(self, row):
        """Append `row` to the manifest now (one ``write``), and keep it for :meth:`finish`."""
        self._rows[row.key] = row
        if self._fd is not None:
            os.write(self._fd, _csv_line(astuple(row)).encode("utf-8", "surrogateescape"))

    def finish(self, order=()):
        """Close the log and rewrite the manifest atomically: this run's rows, then the rest.

        Parameters
        ----------
        order : sequence of tuple, optional
            Task keys in the order their rows are written (rows of other keys come first,
            in the order they were recorded); default: as recorded.
        """
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
        try:
            self._finish(order)
        finally:
            if self._lock is not None:
                os.close(self._lock)
                self._lock = None

    def _finish(self, order):
        rank = {key: i for i, key in enumerate(order)}
        mine = sorted(self._rows.values(), key=lambda row: rank.get(row.key, -1))
        rest = [row for key, row in self.previous.items() if key not in self._rows]
        self._write(mine + rest)

    def _write(self, rows):
        from .._atomic import write_bytes_atomic

        text = _csv_line(COLUMNS) + "".join(_csv_line(astuple(r)) for r in rows)
        # a file name that is not UTF-8 is written as its bytes, as ls prints it
        write_bytes_atomic(self.path, text.encode("utf-8", "surrogateescape"))

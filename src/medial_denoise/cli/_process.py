"""Run the library on one shape at a time and report failures and warnings as one line each.

A *data error* is a :class:`~medial_denoise.errors.MedialDenoiseError` or an
:class:`OSError`: the input is at fault, the message is shown as it is. Any other exception
is a bug: the message says so, and ``-v`` shows its traceback (``-vv`` shows the traceback of
data errors too). Either way the command goes on with the next input and exits with status 1.

Python warnings raised while an input is read or processed (the library's own, shapely's
``RuntimeWarning``...) are recorded per input (:func:`captured_warnings`) and shown as
``medial-denoise: warning: INPUT: message``, once each, without Python's source lines; ``-q``
hides them. Ctrl-C ends the command with :class:`Interrupted` (exit status 130).
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
import traceback

import click

from .._recorded import one_line
from .._shape_run import denoise_and_write
from ..errors import MedialDenoiseError

__all__ = [
    "DATA_ERRORS",
    "LEVELS",
    "Failures",
    "Interrupted",
    "captured_warnings",
    "distinct_inputs",
    "check_out_dir",
    "denoise_and_write",
    "progress",
    "set_verbosity",
    "show_progress",
    "spare_input",
    "unique_name",
]

#: Level of the ``medial_denoise`` logger for each verbosity (``-v`` count minus ``-q`` count).
LEVELS = {-1: logging.ERROR, 0: logging.WARNING, 1: logging.INFO, 2: logging.DEBUG}

DATA_ERRORS = (MedialDenoiseError, OSError)

logger = logging.getLogger("medial_denoise.cli")


def set_verbosity(verbosity):
    """Set the ``medial_denoise`` logger's level for a verbosity count (clipped to [-1, 2])."""
    logging.getLogger("medial_denoise").setLevel(LEVELS[max(-1, min(2, verbosity))])


class Interrupted(click.ClickException):
    """Ctrl-C: the command stops; what was written so far stays (exit status 130).

    Parameters
    ----------
    n_files : int
        Files written before the interruption (each input's files are written all or
        nothing, so none is partial).
    """

    exit_code = 130

    def __init__(self, n_files=0):
        self.n_files = n_files
        s = "" if n_files == 1 else "s"
        super().__init__(f"interrupted; {n_files} file{s} written before that")

    def show(self, file=None):
        """Print ``medial-denoise: interrupted; N files written ...`` on stderr."""
        click.echo(f"medial-denoise: {self.message}", err=True)


@contextlib.contextmanager
def captured_warnings(failures, label):
    """Record the Python warnings raised in the block and report them for input `label`.

    Each distinct message is reported once, on one line, after the block (also when it
    raises). Warnings are not shown with ``-q``.
    """
    from .._recorded import recorded_warnings

    texts = []
    try:
        with recorded_warnings(texts):
            yield
    finally:
        for text in texts:
            failures.warn(label, text)


def check_out_dir(out_dir):
    """Exit with one line of error, status 1, if `out_dir` can be neither used nor created.

    Checked once, before any input is read: otherwise each input is computed and then fails
    to be written, one error line per input naming the input instead of the folder. Nothing
    is created here (the writers create the folder when there is something to write).

    Parameters
    ----------
    out_dir : str
        The ``--out-dir`` argument.
    """
    import os
    import pathlib

    folder = pathlib.Path(out_dir)
    existing = next((p for p in (folder, *folder.parents) if os.path.lexists(p)), None)
    existing = pathlib.Path(".") if existing is None else existing
    if not existing.exists():
        problem = f"{existing} is a broken symbolic link"
    elif not existing.is_dir():
        problem = f"{existing} is a file, not a folder"
    elif not os.access(existing, os.W_OK | os.X_OK):
        problem = f"{existing} is not writable"
    else:
        return
    click.echo(
        f"medial-denoise: error: {out_dir}: cannot use it as the output folder ({problem})",
        err=True,
    )
    click.get_current_context().exit(1)


def distinct_inputs(paths, failures):
    """Return `paths` without a second mention of one path, warning for each one dropped.

    ``a.png ./a.png`` names one file: a second read would only write the same outputs again
    under ``STEM-2``. Paths are compared as absolute paths, as ``batch`` compares them; a
    link to a file is another name, with outputs of its own.
    """
    seen, kept = {}, []
    for path in paths:
        key = os.path.abspath(path)
        if key in seen:
            failures.warn(path, f"named twice (first as {seen[key]!r}): read once")
            continue
        seen[key] = path
        kept.append(path)
    return kept


def unique_name(name, used):
    """Return `name`, or `name-2`, `name-3`... if it is in `used`; add the result to `used`."""
    candidate, k = name, 1
    while candidate in used:
        k += 1
        candidate = f"{name}-{k}"
    used.add(candidate)
    return candidate


def spare_input(name, used, source, out_dir, formats):
    """Return `name`, or the next free ``name-2``... when one of its outputs is `source` itself.

    ``denoise icon.svg`` in the folder of ``icon.svg`` would write its drawing over the input.
    """
    from ..io.outputs import output_paths, overwritten_input

    chosen = name
    while formats and overwritten_input(
        output_paths(chosen, out_dir, formats=formats).values(), source
    ):
        chosen = unique_name(name, used)
    return chosen


class Failures:
    """Count failures and print one line on stderr for each.

    Parameters
    ----------
    verbosity : int
        ``-v`` count minus ``-q`` count; 1 shows tracebacks of bugs, 2 of every failure.
    clear_line : bool
        Clear the terminal line first (a progress bar is drawn on it).
    """

    def __init__(self, *, verbosity, clear_line=False):
        self.verbosity = verbosity
        self.clear_line = clear_line
        self.count = 0
        self.warnings = 0

    def warn(self, label, message):
        """Print ``medial-denoise: warning: LABEL: message`` (one line; not with ``-q``)."""
        self.warnings += 1
        if self.verbosity < 0:
            return
        message = one_line(message)
        if not message.startswith(str(label)):
            message = f"{label}: {message}"
        prefix = "\r\x1b[K" if self.clear_line else ""
        click.echo(f"{prefix}medial-denoise: warning: {message}", err=True)

    def report(self, label, exc):
        """Report that input `label` failed with the exception `exc` being handled."""
        self.count += 1
        data_error = isinstance(exc, DATA_ERRORS)
        message = one_line(exc) or type(exc).__name__
        if not data_error:
            message = f"internal error ({type(exc).__name__}: {message})"
            if self.verbosity < 1:
                message += "; rerun with -v for the traceback"
        source = str(label).rsplit(" [", 1)[0]  # batch's "INPUT [NAME]": INPUT named already
        if label not in message and not message.startswith(f"{source}: "):
            message = f"{label}: {message}"
        prefix = "\r\x1b[K" if self.clear_line else ""
        click.echo(f"{prefix}medial-denoise: error: {message}", err=True)
        if self.verbosity >= (2 if data_error else 1):
            click.echo(traceback.format_exc().rstrip(), err=True)


def show_progress(verbosity):
    """Whether to draw a progress bar: stderr is a terminal and ``-q`` was not given."""
    isatty = getattr(sys.stderr, "isatty", None)
    return verbosity >= 0 and isatty is not None and bool(isatty())


@contextlib.contextmanager
def progress(items, *, show, label):
    """Yield `items` wrapped in a click progress bar on stderr if `show`, else as they are.

    The bar's ``current_item`` is shown after the counter; update it with
    ``bar.update(0, current_item=...)``.
    """
    if not show:
        yield _NoBar(items)
        return
    with click.progressbar(
        items,
        label=label,
        file=sys.stderr,
        item_show_func=lambda item: None if item is None else str(item),
    ) as bar:
        yield bar


class _NoBar:
    """The iterable and ``update`` of a progress bar, drawing nothing."""

    def __init__(self, items):
        self._items = items

    def __iter__(self):
        return iter(self._items)

    def update(self, n_steps, current_item=None):
        """Do nothing."""

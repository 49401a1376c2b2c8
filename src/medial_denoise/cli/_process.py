"""Run the library on one shape at a time and report failures as one line on stderr.

A *data error* is a :class:`~medial_denoise.errors.MedialDenoiseError` or an
:class:`OSError`: the input is at fault, the message is shown as it is. Any other exception
is a bug: the message says so, and ``-v`` shows its traceback (``-vv`` shows the traceback of
data errors too). Either way the command goes on with the next input and exits with status 1.
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import sys
import traceback

import click

from ..errors import MedialDenoiseError

__all__ = [
    "DATA_ERRORS",
    "Failures",
    "denoise_and_write",
    "progress",
    "show_progress",
    "unique_name",
]

DATA_ERRORS = (MedialDenoiseError, OSError)

logger = logging.getLogger("medial_denoise.cli")


def _one_line(text):
    return " ".join(str(text).split())


def denoise_and_write(shape, *, denoise_kwargs, out_dir, formats, name=None):
    """Denoise one input shape and write its outputs.

    :func:`~medial_denoise.io.write_outputs` writes all or nothing: a failed shape leaves no
    output behind.

    Parameters
    ----------
    shape : medial_denoise.io.InputShape
        The shape, as returned by :func:`medial_denoise.io.read_inputs`.
    denoise_kwargs : dict
        Keyword arguments of :func:`medial_denoise.denoise`.
    out_dir : path-like
        Output directory (created if missing).
    formats : tuple of str
        Output formats, a subset of :data:`medial_denoise.io.FORMATS`.
    name : str, optional
        Output stem to use instead of ``shape.name``.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    import medial_denoise as md

    from ..io import write_outputs

    if name is not None and name != shape.name:
        shape = dataclasses.replace(shape, name=name)
    result = md.denoise(shape.data, **denoise_kwargs)
    logger.debug("%s: %r", shape.name, result)
    written = write_outputs(result, shape, out_dir, formats=formats)
    return written


def unique_name(name, used):
    """Return `name`, or `name-2`, `name-3`... if it is in `used`; add the result to `used`."""
    candidate, k = name, 1
    while candidate in used:
        k += 1
        candidate = f"{name}-{k}"
    used.add(candidate)
    return candidate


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

    def report(self, label, exc):
        """Report that input `label` failed with the exception `exc` being handled."""
        self.count += 1
        data_error = isinstance(exc, DATA_ERRORS)
        message = _one_line(exc) or type(exc).__name__
        if not data_error:
            message = f"internal error ({type(exc).__name__}: {message})"
            if self.verbosity < 1:
                message += "; rerun with -v for the traceback"
        if label not in message:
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

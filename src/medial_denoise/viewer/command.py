"""The command line that gives a view's result: ``medial-denoise denoise SOURCE [OPTIONS]``.

Only the options whose values differ from :class:`~medial_denoise.DenoiseOptions`'s
defaults (which are the command line's) appear, each number in the shortest text that the
command line reads back as exactly the view's value, so that running the command computes
the same result as the view. With ``--restoration paper`` the options that rule pins
(:data:`.params.PINNED`, from :data:`medial_denoise.options.PAPER_RULE`; the page greys
their controls out) are left out whatever the view holds for them: the rule sets them, so
they change nothing. ``--planar`` is added when the viewer was started with it.
"""

from __future__ import annotations

import shlex

from ..options import DenoiseOptions
from .params import PINNED
from .session import RESTORATION_OPTIONS

__all__ = ["command_line", "number_text", "option_text", "percent_text", "threshold_text"]


def number_text(value):
    """Return the shortest text that ``float()`` reads back as exactly `value`.

    Examples
    --------
    >>> number_text(0.1), number_text(30.0), number_text(1 / 3)
    ('0.1', '30', '0.3333333333333333')
    """
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def percent_text(fraction):
    """Return the shortest ``P%`` that the command line reads back as exactly `fraction`.

    Examples
    --------
    >>> percent_text(0.015), percent_text(0.005), percent_text(0.3)
    ('1.5%', '0.5%', '30%')
    """
    for digits in range(1, 18):
        text = number_text(float(f"{fraction * 100:.{digits}g}"))
        if float(text) / 100 == fraction:
            return f"{text}%"
    return f"{number_text(fraction * 100)}%"  # pragma: no cover - 17 digits always read back


def threshold_text(threshold, threshold_area):
    """The command-line text of a threshold: ``P%``, ``auto`` or an area.

    Examples
    --------
    >>> threshold_text(0.02, None), threshold_text("auto", None), threshold_text(None, 12.0)
    ('2%', 'auto', '12')
    """
    if threshold_area is not None:
        return number_text(threshold_area)
    return "auto" if threshold == "auto" else percent_text(threshold)


def option_text(value):
    """The command-line text of an option's value: a choice, a number or ``none``."""
    if value is None:
        return "none"
    if isinstance(value, str):
        return value
    return number_text(value)


def command_line(view, source, *, planar=False, read_args=()):
    """Return the ``medial-denoise denoise`` command that computes `view` (a shell line).

    Parameters
    ----------
    view : ViewOptions
    source : str or None
        The input's file as named on the command line; ``INPUT`` when None or empty.
    planar : bool, optional
        The viewer computes longitude and latitude as plain degrees (``view --planar``):
        the command says ``--planar`` too.
    read_args : sequence of str, optional
        The options the viewer read its inputs with (``--labels``, ``--layer NAME``,
        ``--foreground black``, ``--level 100``...), repeated after the input.

    Returns
    -------
    str

    Examples
    --------
    >>> from medial_denoise.viewer.session import ViewOptions
    >>> command_line(ViewOptions(), "a b.png")
    "medial-denoise denoise 'a b.png'"
    >>> command_line(ViewOptions(threshold=0.01, chains="all", max_slope=0.8), None)
    'medial-denoise denoise INPUT -t 1% --chains all --max-slope 0.8'
    >>> command_line(ViewOptions(restoration="paper", chains="all", follow="heavy"), "a.png")
    'medial-denoise denoise a.png --restoration paper --follow heavy'
    >>> command_line(ViewOptions(), "cells.tif", read_args=("--labels",))
    'medial-denoise denoise cells.tif --labels'
    """
    defaults = DenoiseOptions()
    args = ["medial-denoise", "denoise", source or "INPUT", *read_args]
    if (view.threshold, view.threshold_area) != (defaults.threshold, defaults.threshold_area):
        args += ["-t", threshold_text(view.threshold, view.threshold_area)]
    if not view.restore:
        args.append("--no-restore")
    pinned = PINNED.get(view.restoration, ())
    for name in RESTORATION_OPTIONS:
        value = getattr(view, name)
        if name in pinned:  # set by the rule, whatever is given
            continue
        if value != getattr(DenoiseOptions, name):  # the raw default ('paper' not expanded)
            args += ["--" + name.replace("_", "-"), option_text(value)]
    if planar:
        args.append("--planar")
    return shlex.join(args)

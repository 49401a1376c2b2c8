"""Option types and options shared by the ``medial-denoise`` subcommands.

The parameter types turn what the user typed into library arguments and reject bad values as
click usage errors (exit status 2) whose message repeats the bad value:

- :class:`ThresholdType`: ``0.5%`` is a fraction of each object's area, ``12`` an absolute
  area in input units squared, ``auto`` a threshold chosen per object (an area between 0
  and 1, such as ``0.005``, is taken as given with a warning: in Python
  ``threshold=0.005`` is a fraction, here it is less than a pixel's area);
- :class:`FormatsType`: a comma list of output format names;
- :class:`PositiveFloatType`: a finite number greater than zero;
- :class:`OptionalPositiveFloatType`: the same, or ``none`` (no value: the option is off);
- :class:`LevelType`: an image's grey-level threshold, a number or ``otsu``;
- :class:`PositiveIntType`: a whole number greater than zero (``2e6`` and ``2_000_000`` too).

:func:`verbosity_options` adds ``-v``/``-q`` to a subcommand, so that they may also follow it
(``medial-denoise denoise x.png -q``); they add to the group's.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import click

from .._validate import check_thresholds
from ..errors import ThresholdError
from ..options import DEFAULT_THRESHOLD as _DEFAULT_FRACTION

__all__ = [
    "DEFAULT_THRESHOLD",
    "FormatsType",
    "LevelType",
    "OptionalPositiveFloatType",
    "PositiveFloatType",
    "PositiveIntType",
    "Threshold",
    "ThresholdType",
    "formats_option",
    "out_dir_option",
    "threshold_option",
    "verbosity",
    "verbosity_options",
]

#: The default pruning threshold of the command line: the library's, as a percentage.
DEFAULT_THRESHOLD = f"{_DEFAULT_FRACTION * 100:g}%"


@dataclass(frozen=True)
class Threshold:
    """A pruning threshold as given on the command line.

    Attributes
    ----------
    value : float or 'auto'
        A fraction of each object's area (``relative``), an absolute area, or ``'auto'``
        (chosen per object; ``relative`` is then True).
    relative : bool
        True when the user gave a percentage or ``auto``.
    """

    value: float | str
    relative: bool

    def as_kwargs(self):
        """Return the keyword argument of :func:`medial_denoise.denoise` for this threshold."""
        return {"threshold": self.value} if self.relative else {"threshold_area": self.value}

    def __str__(self):
        if self.value == "auto":
            return "auto"
        return f"{self.value * 100:g}%" if self.relative else f"{self.value:g}"


def _finite_float(text):
    try:
        value = float(text)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


class ThresholdType(click.ParamType):
    """A threshold: ``P%`` with ``0 <= P < 100``, an area ``A >= 0``, or ``auto``."""

    name = "threshold"

    def convert(self, value, param, ctx):
        """Convert ``'0.5%'``, ``'12'`` or ``'auto'`` to a :class:`Threshold`."""
        if isinstance(value, Threshold):
            return value
        text = str(value).strip()
        if text.lower() == "auto":
            return Threshold("auto", True)
        relative = text.endswith("%")
        number = _finite_float(text[:-1].strip() if relative else text)
        if number is None:
            self.fail(
                f"{value!r} is not a percentage (like 0.5%), an area (like 12) or auto",
                param,
                ctx,
            )
        threshold = Threshold(number / 100 if relative else number, relative)
        try:  # the library decides what is in range; the message speaks the CLI's units
            check_thresholds(*((number / 100, None) if relative else (None, number)))
        except ThresholdError:
            if number < 0:
                self.fail(f"{value!r} is negative; a threshold must be 0 or more", param, ctx)
            self.fail(f"{value!r} is not less than 100% of the object's area", param, ctx)
        return threshold


def warn_small_area(threshold):
    """Warn when `threshold` is an area between 0 and 1: likely meant as a fraction.

    In Python ``threshold=0.005`` is 0.5 % of each object's area; on the command line
    ``-t 0.005`` is an area of 0.005 input units squared, less than a pixel's, which prunes
    next to nothing. Called by the commands once ``-q`` is known.
    """
    if threshold.relative or threshold.value == "auto" or not 0 < threshold.value < 1:
        return
    logging.getLogger("medial_denoise.cli").warning(
        "--threshold %s is an area (input units squared: less than a pixel's), not a fraction "
        "of each object's area; write %s%% for that",
        f"{threshold.value:g}", f"{100 * threshold.value:g}",
    )  # fmt: skip


class PositiveFloatType(click.ParamType):
    """A finite number greater than zero (or at least zero with ``allow_zero=True``)."""

    name = "number"
    #: What else the option takes, for the error message (e.g. ``" or 'none'"``).
    alternatives = ""

    def __init__(self, *, allow_zero=False):
        self.allow_zero = allow_zero

    def convert(self, value, param, ctx):
        """Convert the text to a float, failing unless it is finite and in range."""
        if isinstance(value, float):
            number = value if math.isfinite(value) else None
        else:
            number = _finite_float(str(value).strip())
        if number is None or number < 0 or (number == 0 and not self.allow_zero):
            bound = "of 0 or more" if self.allow_zero else "greater than 0"
            self.fail(f"{value!r} is not a number {bound}{self.alternatives}", param, ctx)
        return number


class OptionalPositiveFloatType(PositiveFloatType):
    """A finite number greater than zero, or ``none`` (the option switched off: None)."""

    name = "number|none"
    alternatives = " or 'none'"

    def convert(self, value, param, ctx):
        """Convert ``'none'`` to None and anything else as :class:`PositiveFloatType` does."""
        if value is None or (isinstance(value, str) and value.strip().lower() == "none"):
            return None
        return super().convert(value, param, ctx)


class LevelType(click.ParamType):
    """An intensity threshold for images: a finite grey level, or ``otsu``."""

    name = "level"

    def convert(self, value, param, ctx):
        """Convert ``'otsu'`` or ``'200'`` to ``'otsu'`` or ``200.0``."""
        if isinstance(value, float) or value == "otsu":
            return value
        text = str(value).strip().lower()
        if text == "otsu":
            return "otsu"
        number = _finite_float(text)
        if number is None:
            self.fail(f"{value!r} is not a grey level (like 128) or 'otsu'", param, ctx)
        return number


class PositiveIntType(click.ParamType):
    """A whole number greater than zero; ``2e6`` and ``2_000_000`` are accepted."""

    name = "count"

    def convert(self, value, param, ctx):
        """Convert the text to an int, failing unless it is a whole number > 0."""
        if isinstance(value, int) and not isinstance(value, bool) and value > 0:
            return value
        number = _finite_float(str(value).strip())
        if number is None or number < 1 or number != int(number):
            self.fail(f"{value!r} is not a whole number greater than 0", param, ctx)
        return int(number)


class FormatsType(click.ParamType):
    """A comma-separated list of output formats, or ``all``."""

    name = "formats"

    def __init__(self, choices):
        self.choices = tuple(choices)

    def get_metavar(self, param, ctx=None):
        """Return the metavar shown in the usage line."""
        return "[" + ",".join(self.choices) + "]"

    def convert(self, value, param, ctx):
        """Convert ``'mask,svg'`` to ``('mask', 'svg')`` in the order given, without repeats."""
        if isinstance(value, tuple):
            return value
        names = [part.strip().lower() for part in str(value).split(",") if part.strip()]
        if names == ["all"]:
            return self.choices
        unknown = [name for name in names if name not in self.choices]
        if unknown or not names:
            what = f"unknown format {unknown[0]!r}" if unknown else "no format given"
            self.fail(f"{what} in {value!r}; valid formats: {', '.join(self.choices)}", param, ctx)
        return tuple(dict.fromkeys(names))


def out_dir_option(default):
    """Return the ``--out-dir`` option with the given default directory.

    The path is not checked here: `check_out_dir` refuses a file, a broken link or a folder
    that cannot be written in the same one line (exit status 1) whether the folder exists
    or not, where click's own check would answer a usage error (exit status 2) for an
    existing file only.
    """
    return click.option(
        "--out-dir",
        "-o",
        type=click.Path(path_type=str),
        default=default,
        show_default=True,
        help="Directory the outputs are written to (created if missing).",
    )


def threshold_option():
    """Return the ``--threshold`` option."""
    return click.option(
        "--threshold",
        "-t",
        type=ThresholdType(),
        default=DEFAULT_THRESHOLD,
        show_default=True,
        help=(
            "Pruning threshold: 'P%' prunes branches whose area is below P percent of their "
            "object's area; a bare number is an absolute area in input units squared; "
            "'auto' chooses it per object from its axis. 0 keeps the whole axis."
        ),
    )


def verbosity_options(func):
    """Add ``-v``/``-q`` to a subcommand (they add to those given before the subcommand)."""
    func = click.option(
        "-q", "--quiet", "sub_quiet", count=True, help="Errors only; no progress bar."
    )(func)
    return click.option(
        "-v",
        "--verbose",
        "sub_verbose",
        count=True,
        help="More messages (-vv: debugging, tracebacks).",
    )(func)


def verbosity(obj, sub_verbose, sub_quiet):
    """The verbosity count of a subcommand: the group's ``-v``/``-q`` plus its own.

    Sets the level of the ``medial_denoise`` logger to match.
    """
    from ._process import set_verbosity

    value = (obj or {}).get("verbosity", 0) + sub_verbose - sub_quiet
    set_verbosity(value)
    return value


def formats_option():
    """Return the ``--formats`` option; its choices come from :data:`medial_denoise.io.FORMATS`.

    It may be repeated; the formats of all its values are written.
    """
    from ..io.outputs import DEFAULT_FORMATS, FORMATS

    return click.option(
        "--formats",
        "-f",
        type=FormatsType(FORMATS),
        multiple=True,
        default=[",".join(DEFAULT_FORMATS)],
        show_default=True,
        callback=_all_formats,
        help=(
            "Comma list of the outputs to write, or 'all' (gpkg needs the geo extra); "
            "repeatable: -f mask -f axis is -f mask,axis."
        ),
    )


def _all_formats(ctx, param, value):
    """Join the values of a repeated ``--formats`` (``-f mask -f axis``), without repeats."""
    return tuple(dict.fromkeys(name for names in value for name in names))

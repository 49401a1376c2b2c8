"""Checking the query of the viewer's ``/api/result`` endpoint.

Query members (each at most once; anything else is an error). Every member but ``input``
may be left out, and then takes :class:`~medial_denoise.DenoiseOptions`'s default
(:func:`defaults_document` lists them, as the page's controls show them):

- ``input``: the index of an input named on the command line (required);
- ``threshold``: as on the command line, ``0.5%`` (of each object's area), an area such as
  ``12`` (input units squared) or ``auto``;
- ``restore``: ``1`` or ``0``;
- ``tolerance``: restoration tolerance, a number in ``[0, 10]``;
- ``restoration``: ``average``, ``segment`` or ``paper``;
- ``chains``: one of :data:`medial_denoise.options.CHAINS`;
- ``follow``: one of :data:`medial_denoise.options.FOLLOWS`;
- ``spread_at``: one of :data:`medial_denoise.options.SPREAD_AT`;
- ``min_gain``: a number in ``[0, 100]`` (sample spacings);
- ``ligature``, ``max_slope``: a number in ``(0, 10]``, or ``none`` (the test is off);
- ``min_turn``, ``min_spread``: degrees in ``[0, 360]`` (0 is off);
- ``limb_length``: a number in ``(0, 10]`` (times ``sqrt`` of the threshold area), or
  ``none`` (off);
- ``limb_ratio``: a number in ``[0, 10]`` (times the anchor's radius; 0 is off);
- ``compact``: ``1`` to answer only the statuses (:func:`.session.compact_document`).

A bad query raises :class:`ViewerRequestError`, whose message is shown to the client.
"""

from __future__ import annotations

import math
from urllib.parse import parse_qs, parse_qsl, urlencode

from ..errors import MedialDenoiseError
from ..options import CHAINS, FOLLOWS, PAPER_RULE, RESTORATIONS, SPREAD_AT, DenoiseOptions
from .session import RESTORATION_OPTIONS, ViewOptions

__all__ = [
    "MAX_DEGREES",
    "MAX_MIN_GAIN",
    "MAX_QUERY",
    "MAX_SLOPE",
    "MAX_TOLERANCE",
    "PINNED",
    "ViewerRequestError",
    "defaults_document",
    "download_formats",
    "parse_download_query",
    "parse_result_query",
]

#: Longest query string accepted, in characters.
MAX_QUERY = 512
#: Largest ``min_gain`` accepted, in sample spacings.
MAX_MIN_GAIN = 100.0
#: Largest tolerance accepted.
MAX_TOLERANCE = 10.0
#: Largest ``ligature`` and ``max_slope`` accepted (circles never shrink faster than 1).
MAX_SLOPE = 10.0
#: Largest ``min_turn`` and ``min_spread`` accepted, in degrees.
MAX_DEGREES = 360.0
#: The numbers of a view, with their bounds: ``(name, largest, may be none)``.
_NUMBERS = (
    ("tolerance", MAX_TOLERANCE, False),
    ("min_gain", MAX_MIN_GAIN, False),
    ("ligature", MAX_SLOPE, True),
    ("max_slope", MAX_SLOPE, True),
    ("min_turn", MAX_DEGREES, False),
    ("min_spread", MAX_DEGREES, False),
    ("limb_length", MAX_SLOPE, True),
    ("limb_ratio", MAX_SLOPE, False),
)
#: The choices of a view, with their valid values.
_CHOICES = (
    ("restoration", RESTORATIONS),
    ("chains", CHAINS),
    ("follow", FOLLOWS),
    ("spread_at", SPREAD_AT),
)
_KEYS = ("input", "threshold", "restore", *RESTORATION_OPTIONS, "compact")
#: The options each restoration rule pins, whatever they are given as: ``'paper'`` fixes
#: those of the library's paper rule (the page greys their controls out).
PINNED = {"paper": tuple(name for name in PAPER_RULE if name != "restoration")}


class ViewerRequestError(MedialDenoiseError, ValueError):
    """A request the viewer cannot answer; `status` is its HTTP status code."""

    def __init__(self, message, status=400):
        super().__init__(message)
        self.status = status


def _flag(name, text):
    if text not in ("0", "1"):
        raise ViewerRequestError(f"{name}={text!r} must be 0 or 1")
    return text == "1"


def _threshold(text):
    """Parse a threshold like the command line (:class:`~..cli.options.ThresholdType`)."""
    import click

    from ..cli.options import ThresholdType

    try:
        return ThresholdType().convert(text, None, None)
    except click.BadParameter as exc:
        raise ViewerRequestError(f"threshold: {exc.message}") from None


def _number(name, text, limit, optional):
    """`text` as a number in [0, limit] (in (0, limit] or ``none`` when `optional`)."""
    if optional and text.lower() == "none":
        return None
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if optional and not 0 < value <= limit:
        raise ViewerRequestError(
            f"{name}={text[:40]!r} is neither a number in (0, {limit:g}] nor none"
        )
    if not 0 <= value <= limit:
        raise ViewerRequestError(f"{name}={text[:40]!r} is not a number in [0, {limit:g}]")
    return value


def defaults_document():
    """The defaults of a view's options, as the texts of the page's controls, and their choices.

    Every default is :class:`~medial_denoise.DenoiseOptions`'s; a query member set to its
    text here means the same as the member left out.

    Returns
    -------
    dict
        ``{"defaults": {name: text or bool}, "choices": {name: [values]},
        "pinned": {restoration: [names]}, "formats": [names]}``: `pinned` lists, for a
        restoration rule that fixes some options (``'paper'``), the options it fixes
        (:data:`PINNED`); `formats` the download formats this server can write
        (:func:`download_formats`).

    Examples
    --------
    >>> doc = defaults_document()
    >>> doc["defaults"]["threshold"], doc["defaults"]["restore"]
    ('0.5%', True)
    >>> doc["choices"]["chains"] == list(CHAINS)
    True
    >>> "chains" in doc["pinned"]["paper"]
    True
    """
    from .command import option_text, threshold_text

    options = DenoiseOptions()
    defaults = {
        "threshold": threshold_text(options.threshold, options.threshold_area),
        "restore": options.restore,
    }
    for name, _ in _CHOICES:
        defaults[name] = getattr(DenoiseOptions, name)
    for name, _, _ in _NUMBERS:
        defaults[name] = option_text(getattr(DenoiseOptions, name))
    return {
        "defaults": defaults,
        "choices": {name: list(valid) for name, valid in _CHOICES},
        "pinned": {rule: list(names) for rule, names in PINNED.items()},
        "formats": download_formats(),
    }


def download_formats():
    """The formats ``/api/download`` can write here: all, but ``gpkg`` only with the extra.

    Whether GeoPandas and pyogrio are installed is looked up without importing them.

    Returns
    -------
    list of str
        In :data:`medial_denoise.io.FORMATS` order.

    Examples
    --------
    >>> formats = download_formats()
    >>> formats[:2], "gpkg" not in formats or formats[-1] == "gpkg"
    (['mask', 'axis'], True)
    """
    from importlib.util import find_spec

    from ..io import FORMATS

    geo = all(find_spec(name) is not None for name in ("geopandas", "pyogrio"))
    return [f for f in FORMATS if f != "gpkg" or geo]


def parse_result_query(query, n_inputs):
    """Check the query string of ``/api/result``.

    Parameters
    ----------
    query : str
        The raw query string (without ``?``).
    n_inputs : int
        Number of inputs served.

    Returns
    -------
    index : int
        The input's index.
    view : ViewOptions
    compact : bool

    Raises
    ------
    ViewerRequestError
        If the query is too long, repeats or misses a member, or a value is bad.
    """
    if len(query) > MAX_QUERY:
        raise ViewerRequestError(f"query longer than {MAX_QUERY} characters", 414)
    try:
        fields = parse_qs(query, keep_blank_values=True, strict_parsing=bool(query))
    except ValueError:
        raise ViewerRequestError("malformed query string") from None
    unknown = sorted(set(fields) - set(_KEYS))
    if unknown:
        raise ViewerRequestError(
            f"unknown parameter {unknown[0][:40]!r}; valid: {', '.join(_KEYS)}"
        )
    repeated = [k for k, v in fields.items() if len(v) > 1]
    if repeated:
        raise ViewerRequestError(f"parameter {repeated[0]!r} given more than once")
    get = {k: v[0].strip() for k, v in fields.items()}
    if "input" not in get:
        raise ViewerRequestError("missing parameter 'input' (the index of an input)")
    text = get["input"]
    if not (text.isascii() and text.isdigit()) or int(text) >= n_inputs:
        raise ViewerRequestError(
            f"input={text[:40]!r} is not an input index (0 to {n_inputs - 1})", 404
        )
    if "threshold" in get:
        kwargs = _threshold(get["threshold"]).as_kwargs()
    else:
        options = DenoiseOptions()
        kwargs = {"threshold": options.threshold, "threshold_area": options.threshold_area}
    values = {}
    for name, valid in _CHOICES:
        values[name] = get.get(name, getattr(DenoiseOptions, name))
        if values[name] not in valid:
            raise ViewerRequestError(
                f"{name}={values[name][:40]!r} is not one of {', '.join(valid)}"
            )
    for name, limit, optional in _NUMBERS:
        values[name] = getattr(DenoiseOptions, name)
        if name in get:
            values[name] = _number(name, get[name], limit, optional)
    restore = DenoiseOptions.restore
    if "restore" in get:
        restore = _flag("restore", get["restore"])
    view = ViewOptions(
        threshold=kwargs.get("threshold"),
        threshold_area=kwargs.get("threshold_area"),
        restore=restore,
        **values,
    )
    return int(text), view, _flag("compact", get.get("compact", "0"))


def parse_download_query(query, n_inputs):
    """Check the query string of ``/api/download``: a view's query plus ``format=F``.

    Returns
    -------
    index : int
    view : ViewOptions
    fmt : str
        One of :data:`medial_denoise.io.FORMATS`.
    """
    from ..io import FORMATS

    if len(query) > MAX_QUERY:
        raise ViewerRequestError(f"query longer than {MAX_QUERY} characters", 414)
    try:
        pairs = parse_qsl(query, keep_blank_values=True, strict_parsing=bool(query))
    except ValueError:
        raise ViewerRequestError("malformed query string") from None
    formats = [v.strip() for k, v in pairs if k == "format"]
    if len(formats) != 1:
        raise ViewerRequestError("give the parameter 'format' exactly once")
    if formats[0] not in FORMATS:
        raise ViewerRequestError(f"format={formats[0][:40]!r} is not one of {', '.join(FORMATS)}")
    rest = urlencode([(k, v) for k, v in pairs if k not in ("format", "compact")])
    index, view, _ = parse_result_query(rest, n_inputs)
    return index, view, formats[0]

"""Checking the query of the viewer's ``/api/result`` endpoint.

Query members (each at most once; anything else is an error):

- ``input``: the index of an input named on the command line (required);
- ``threshold``: as on the command line, ``0.5%`` (of each object's area), an area such as
  ``12`` (input units squared) or ``auto``; default the library's 0.5 %;
- ``restore``: ``1`` or ``0`` (default 1);
- ``tolerance``: restoration tolerance, a number in ``[0, 10]`` (default the library's);
- ``restoration``: ``average``, ``segment`` or ``paper``;
- ``compact``: ``1`` to answer only the statuses (:func:`.session.compact_document`).

A bad query raises :class:`ViewerRequestError`, whose message is shown to the client.
"""

from __future__ import annotations

import math
from urllib.parse import parse_qs, parse_qsl, urlencode

from ..errors import MedialDenoiseError
from ..options import CHAINS, DEFAULT_THRESHOLD, FOLLOWS, RESTORATIONS, DenoiseOptions
from .session import ViewOptions

__all__ = ["MAX_QUERY", "ViewerRequestError", "parse_download_query", "parse_result_query"]

#: Longest query string accepted, in characters.
MAX_QUERY = 512
#: Largest ``min_gain`` accepted, in sample spacings.
MAX_MIN_GAIN = 100.0
#: Largest tolerance accepted.
MAX_TOLERANCE = 10.0
_KEYS = (
    "input",
    "threshold",
    "restore",
    "tolerance",
    "restoration",
    "chains",
    "follow",
    "min_gain",
    "compact",
)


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


def _number(name, text, default, limit):
    """`text` as a number in [0, limit], `default` when absent."""
    if text is None:
        return default
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0 <= value <= limit:
        raise ViewerRequestError(f"{name}={text[:40]!r} is not a number in [0, {limit:g}]")
    return value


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
    threshold = _threshold(get.get("threshold", f"{DEFAULT_THRESHOLD * 100:g}%"))
    tolerance = DenoiseOptions.tolerance
    if "tolerance" in get:
        try:
            tolerance = float(get["tolerance"])
        except ValueError:
            tolerance = math.nan
        if not 0 <= tolerance <= MAX_TOLERANCE:
            raise ViewerRequestError(
                f"tolerance={get['tolerance'][:40]!r} is not a number in [0, {MAX_TOLERANCE:g}]"
            )
    restoration = get.get("restoration", DenoiseOptions.restoration)
    if restoration not in RESTORATIONS:
        raise ViewerRequestError(
            f"restoration={restoration[:40]!r} is not one of {', '.join(RESTORATIONS)}"
        )
    choices = {}
    for name, valid in (("chains", CHAINS), ("follow", FOLLOWS)):
        choices[name] = get.get(name, getattr(DenoiseOptions, name))
        if choices[name] not in valid:
            raise ViewerRequestError(
                f"{name}={choices[name][:40]!r} is not one of {', '.join(valid)}"
            )
    min_gain = _number("min_gain", get.get("min_gain"), DenoiseOptions.min_gain, MAX_MIN_GAIN)
    kwargs = threshold.as_kwargs()
    view = ViewOptions(
        threshold=kwargs.get("threshold"),
        threshold_area=kwargs.get("threshold_area"),
        restore=_flag("restore", get.get("restore", "1")),
        tolerance=tolerance,
        restoration=restoration,
        min_gain=min_gain,
        **choices,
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

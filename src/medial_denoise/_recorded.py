"""Python warnings recorded as one-line texts, for the command line to report per input.

A warning raised while one input is processed (a repaired geometry, dropped parts, a
thresholded grey image) belongs to that input: the command line prints it as
``medial-denoise: warning: INPUT: text``, and ``batch`` workers send the texts back with the
task's result, as they may run in other processes.
"""

from __future__ import annotations

import contextlib
import warnings

__all__ = ["one_line", "recorded_warnings", "warning_texts"]


@contextlib.contextmanager
def recorded_warnings(texts):
    r"""Record the warnings raised in the block and append their texts to the list `texts`.

    The texts are appended when the block ends, also when it raises. Recording swaps the
    process-wide warning state (:class:`warnings.catch_warnings`): blocks running at once in
    several threads may see each other's warnings.

    Examples
    --------
    >>> texts = []
    >>> with recorded_warnings(texts):
    ...     warnings.warn("a  first\nline")
    ...     warnings.warn("a  first\nline")
    >>> texts
    ['a first line']
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            yield texts
        finally:
            texts.extend(warning_texts(caught))


def warning_texts(caught):
    """Each distinct message of the recorded warnings `caught`, on one line, in order.

    A numpy or shapely ``RuntimeWarning`` about invalid values says where it came from.

    Examples
    --------
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     warnings.warn("x", UserWarning)
    >>> warning_texts(caught)
    ['x']
    """
    texts = []
    for w in caught:
        text = one_line(w.message) or w.category.__name__
        if isinstance(w.message, RuntimeWarning) and "invalid value" in text:
            text = f"{text} (in a {w.category.__name__} from {_origin(w.filename)})"
        if text not in texts:
            texts.append(text)
    return texts


def one_line(text):
    r"""`text` (or any object's ``str``) on one line, runs of white space made one space.

    Examples
    --------
    >>> one_line("a\n  b ")
    'a b'
    """
    return " ".join(str(text).split())


def _origin(filename):
    """The package a warning came from (shapely, numpy...), from its file name."""
    parts = str(filename).replace("\\", "/").split("/")
    for pkg in ("shapely", "numpy", "scipy", "skimage", "medial_denoise"):
        if pkg in parts:
            return pkg
    return parts[-1] if parts else "python"

"""Exceptions raised by medial-denoise.

Every error the library raises on purpose derives from :class:`MedialDenoiseError`, so callers
can catch the library's complaints without catching programming errors. Errors about what the
caller passed in also derive from :class:`ValueError` (or :class:`TypeError`), as Python users
expect.
"""

__all__ = [
    "MedialDenoiseError",
    "InputError",
    "InputTypeError",
    "EmptyInputError",
    "GeometryError",
    "ThresholdError",
    "ReadError",
    "MissingDependencyError",
    "InternalError",
    "GeometryRepairWarning",
    "DroppedPartsWarning",
    "SampleLimitError",
]


class MedialDenoiseError(Exception):
    """Base class of every error raised by medial-denoise."""


class InputError(MedialDenoiseError, ValueError):
    """An argument has a bad value (wrong shape, NaN, out of range, unknown option)."""


class InputTypeError(MedialDenoiseError, TypeError):
    """An argument has a type medial-denoise cannot work with."""


class EmptyInputError(InputError):
    """The input holds no object to process (an empty mask, an empty geometry)."""


class GeometryError(InputError):
    """A geometry or boundary loop is unusable (too few points, invalid and not repairable)."""


class SampleLimitError(InputError):
    """An input needs more boundary samples than the cap (``max_samples``) allows."""


class ThresholdError(InputError):
    """The pruning threshold is missing, given twice, negative or out of range."""


class ReadError(MedialDenoiseError):
    """A file could not be read or does not hold a shape in a supported format."""


class MissingDependencyError(MedialDenoiseError, ImportError):
    """An optional dependency needed by the function called is not installed."""


class InternalError(MedialDenoiseError, RuntimeError):
    """An internal consistency check failed: a bug in medial-denoise or in a dependency."""


class GeometryRepairWarning(UserWarning):
    """An invalid input geometry was repaired with ``shapely.make_valid`` before sampling."""


class DroppedPartsWarning(UserWarning):
    """Parts of an input geometry were left out: non-polygonal parts or slivers."""

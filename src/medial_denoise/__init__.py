"""Feature-preserving medial axis noise removal for 2D shapes.

An implementation of R. Tam and W. Heidrich, *Feature-Preserving Medial Axis Noise Removal*,
ECCV 2002: the medial axis of a shape is approximated by the circumcircles of the interior
Delaunay triangles of its boundary samples (the *union of circles*), noise branches are pruned
by subtree area, and sharp features are restored by an axial-gradient rule.

>>> import numpy as np
>>> import medial_denoise as md
>>> mask = np.zeros((40, 60), dtype=bool)
>>> mask[10:30, 5:55] = True
>>> result = md.denoise(mask, threshold=0.005)
>>> bool(result.mask[20, 30]), bool(result.mask[0, 0])
(True, False)
"""

from .axis import Axis, build_axis
from .boundary import Boundary, sample_boundary
from .denoise import denoise
from .errors import (
    EmptyInputError,
    GeometryError,
    GeometryRepairWarning,
    InputError,
    InputTypeError,
    InternalError,
    MedialDenoiseError,
    MissingDependencyError,
    ReadError,
    ThresholdError,
)
from .options import DEFAULT_THRESHOLD, DenoiseOptions
from .pruning import prune
from .reconstruction import reconstruct_geometry, reconstruct_mask
from .restoration import restore_features
from .result import KEPT, PRUNED, RESTORED, STATUS_NAMES, DenoiseResult


def __getattr__(name):
    # The version is read from the installed package's metadata (pyproject.toml is its one
    # source), on first use: importlib.metadata is not light enough to load on import.
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            value = version("medial-denoise")
        except PackageNotFoundError:  # running from a source tree that was never installed
            value = "0+unknown"
        globals()["__version__"] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "Axis",
    "Boundary",
    "DEFAULT_THRESHOLD",
    "DenoiseOptions",
    "DenoiseResult",
    "EmptyInputError",
    "GeometryError",
    "GeometryRepairWarning",
    "InputError",
    "InputTypeError",
    "InternalError",
    "KEPT",
    "MedialDenoiseError",
    "MissingDependencyError",
    "PRUNED",
    "RESTORED",
    "ReadError",
    "STATUS_NAMES",
    "ThresholdError",
    "build_axis",
    "denoise",
    "prune",
    "reconstruct_geometry",
    "reconstruct_mask",
    "restore_features",
    "sample_boundary",
    "__version__",
]

"""Import the optional GIS libraries of the ``geo`` extra, with a one-line error if absent."""

from __future__ import annotations

import importlib

from ..errors import MissingDependencyError

__all__ = ["require"]


def require(module, purpose):
    """Import and return `module`, or raise MissingDependencyError naming `purpose`.

    Parameters
    ----------
    module : str
        The module to import, e.g. ``'geopandas'``.
    purpose : str
        What needs it, for the message (``'GeoPackage output'``).

    Returns
    -------
    module

    Raises
    ------
    MissingDependencyError
        When the module is not installed.
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependencyError(
            f"{purpose} needs {module}: pip install 'medial-denoise[geo]'"
        ) from exc

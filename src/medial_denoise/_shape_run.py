"""Denoise one input shape and write its outputs, as every command does.

``denoise``, ``demo`` and ``batch``'s workers share this step, so that they write the same
files and warn alike.

The shape is put in its computing frame first (lon/lat features in a local metric projection,
:func:`medial_denoise.geo.localize.localize`), and a warning is raised when the threshold
reduced an object to its root circle.
"""

from __future__ import annotations

import dataclasses
import logging
import warnings

__all__ = ["denoise_and_write"]

logger = logging.getLogger("medial_denoise.cli")


#: An object pruned down to its root is worth a warning when the root's disc covers less than
#: this share of the object's area (an input that is a disc itself stays quiet).
_DISC_SHARE = 0.9


def _root_only_warning(result):
    """The message for objects the threshold reduced to their root circle, or None."""
    import numpy as np

    summary = result.object_summary()
    shrunk = [
        s
        for s in summary
        if s["nodes"] > 1
        and s["kept"] == 1
        and s["root"] >= 0
        and np.pi * float(result.radii[s["root"]]) ** 2 < _DISC_SHARE * s["area"]
    ]
    if not shrunk:
        return None
    if len(summary) == 1:
        what = "the object is reduced to its root circle (a disc)"
    else:
        what = f"{len(shrunk)} of {len(summary)} objects are reduced to their root circle (a disc)"
    return (
        f"{what} by the threshold (area {shrunk[0]['threshold_area']:g}); "
        "use a smaller --threshold to keep the shape"
    )


def denoise_and_write(
    shape,
    *,
    denoise_kwargs,
    out_dir,
    formats,
    name=None,
    max_samples=None,
    on_result=None,
    planar=False,
):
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
    max_samples : int, optional
        Cap on the boundary samples of a geometry (:func:`medial_denoise.sample_boundary`);
        default the library's.
    on_result : callable, optional
        Called as ``on_result(shape, result)`` once the files are written (the shape as
        computed: in its local projection for longitude and latitude).
    planar : bool, optional
        Use longitude and latitude as they are (``--planar``) instead of computing in a
        local metric projection (:func:`medial_denoise.geo.localize.localize`; a GeoTIFF
        in longitude and latitude is outlined into polygons first).

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    import medial_denoise as md

    from .io import write_outputs

    if shape.error is not None:
        raise shape.error
    from .geo.localize import localize

    if name is not None and name != shape.name:
        shape = dataclasses.replace(shape, name=name)
    shape = localize(shape, planar=planar, connectivity=denoise_kwargs.get("connectivity", 2))
    data = shape.data
    if max_samples is not None:
        data = md.sample_boundary(
            data,
            spacing=denoise_kwargs.get("spacing"),
            connectivity=denoise_kwargs.get("connectivity", 2),
            max_samples=max_samples,
        )
    result = md.denoise(data, **denoise_kwargs)
    logger.debug("%s: %r", shape.name, result)
    message = _root_only_warning(result)
    if message is not None:
        warnings.warn(message, UserWarning, stacklevel=2)
    if denoise_kwargs.get("threshold") == "auto":
        chosen = ", ".join(f"{a:.4g}" for a in result.object_thresholds)
        logger.info("%s: automatic threshold area per object: %s", shape.name, chosen)
    written = write_outputs(result, shape, out_dir, formats=formats) if formats else []
    if on_result is not None:
        on_result(shape, result)
    return written

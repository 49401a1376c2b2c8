"""The branch table of a result as CSV text: the ``STEM.branches.csv`` file.

One header line with the columns of :mod:`medial_denoise.branch_table` (``branch``,
``object``, ``node_src``, ``node_dst``, ``type``, ``nodes``, ``length``, ``euclidean``,
``width_mean``, ``width_min``, ``width_max``, ``restored``), then one line per branch of the
kept axis (for a longitude and latitude input computed in metres, the lengths and widths
are named with their unit: ``length_m``, ``euclidean_m``, ``width_mean_m``...; for a
GeoTIFF in a projected CRS they are in the CRS's unit, as in ``STEM.axis.geojson``). Floats are
written in Python's shortest round-trip form (``repr``), so the file
reads back to the same numbers; lines end with a newline. When the input carries a ``label``
(a label image, ``--labels``), a first column ``label`` repeats it on every row.
"""

from __future__ import annotations

import csv
import io

__all__ = ["branches_csv"]


def branches_csv(result, *, label=None, unit="", scale=1.0):
    """Return the branch table of `result` as CSV text.

    Parameters
    ----------
    result : DenoiseResult
    label : int, optional
        A label value to write as a first column ``label``.
    unit : str, optional
        A unit suffix for the length and width columns (``'m'``: ``length_m``...; see
        :func:`medial_denoise.geo.rows.measure_names`); default none.
    scale : float, optional
        Factor from the result's units to the file's (a GeoTIFF's pixel size: the result is
        in pixels, the file in map units); applied to the length and width columns.

    Returns
    -------
    str

    Examples
    --------
    >>> import numpy as np, medial_denoise as md
    >>> mask = np.zeros((30, 80), dtype=bool)
    >>> mask[5:25, 5:75] = True
    >>> text = branches_csv(md.denoise(mask))
    >>> text.splitlines()[0].split(",")[:5], len(text.splitlines())
    (['branch', 'object', 'node_src', 'node_dst', 'type'], 6)
    """
    from ..geo.rows import branch_measures

    columns = branch_measures(result, unit=unit, scale=scale)
    names, values = list(columns), list(columns.values())
    if label is not None:
        names.insert(0, "label")
        values.insert(0, [label] * len(values[0]))
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(names)
    writer.writerows(zip(*values, strict=True))
    return out.getvalue()

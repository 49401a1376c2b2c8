"""Read label images: each distinct non-zero value of a PNG, TIFF or ``.npy`` is one object.

A *label image* holds integer labels, 0 for the background (a segmentation, as
``skimage.measure.label`` makes). Grey-level PNG and TIFF images (8, 16 or 32 bit) and
palette PNGs (their palette indices are the labels) are read; colour images are refused,
since a colour is not a label. A ``.npy`` file holds a 2D integer or boolean array.

Each label value becomes its own input, so that labels that touch stay apart (in one binary
mask they would merge into one object), and every output of it carries the label: the name
``STEM.label-N``, ``label`` in the properties of ``STEM.axis.json`` and of the shape feature
of ``STEM.axis.geojson``, and a ``label`` column in ``STEM.branches.csv``.

A GeoTIFF's labels are band 1 (nodata is background) and keep its georeferencing
(:func:`read_labels`, :func:`~.read_geotiff.read_geotiff_labels`): each label is then in map
coordinates, or computed in metres for a GeoTIFF in longitude and latitude, as a GeoTIFF
mask is.
"""

from __future__ import annotations

import numpy as np

from ..errors import EmptyInputError, ReadError

__all__ = ["label_shape", "read_label_array", "read_labels", "split_labels"]

_MODES = ("L", "P", "I;16", "I;16B", "I;16L", "I", "1")


def read_labels(path, kind):
    """Read the labels of `path` and, for a GeoTIFF, its georeferencing.

    Parameters
    ----------
    path : pathlib.Path
    kind : str
        The detected file format (``'tiff'`` is read as a GeoTIFF when it has GeoTIFF tags).

    Returns
    -------
    labels : (H, W) ndarray of int64
    georef : Georef or None
        The GeoTIFF's CRS and transform; None for other files.

    Raises
    ------
    ReadError, EmptyInputError
        As :func:`read_label_array` or :func:`~.read_geotiff.read_geotiff_labels`.

    Examples
    --------
    A PNG of labels has no georeferencing:

    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> from PIL import Image
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "labels.png"
    ...     Image.fromarray(np.array([[0, 3, 3], [7, 7, 0]], dtype=np.uint8)).save(path)
    ...     labels, georef = read_labels(path, "png")
    >>> np.unique(labels).tolist(), georef
    ([0, 3, 7], None)
    """
    from .read_geotiff import is_geotiff

    if kind == "tiff" and is_geotiff(path):
        from .read_geotiff import read_geotiff_labels

        return read_geotiff_labels(path)
    return read_label_array(path, kind), None


def label_shape(path, kind, value, mask, georef=None):
    """The :class:`~.inputs.InputShape` of label `value` of the label image at `path`.

    Named ``STEM.label-N``, with ``label`` in its properties (module docstring); the one
    place that makes it, for :func:`~.inputs.read_inputs` and ``batch``.

    Parameters
    ----------
    path : pathlib.Path
        The label image.
    kind : str
        Its detected format (``'png'``, ``'tiff'``, ``'npy'``).
    value : int
        The label ``N``.
    mask : (H, W) ndarray of bool
        The pixels of label `value`.
    georef : Georef, optional
        A label GeoTIFF's CRS and transform.

    Returns
    -------
    InputShape

    Examples
    --------
    >>> import pathlib
    >>> import numpy as np
    >>> labels = np.array([[0, 3, 3], [7, 7, 0]])
    >>> shape = label_shape(pathlib.Path("in/cells.png"), "png", 7, labels == 7)
    >>> shape.name, shape.properties, shape.kind, shape.reader, shape.format
    ('cells.label-7', {'label': 7}, 'mask', 'labels', 'png')
    >>> shape.data.astype(int).tolist()
    [[0, 0, 0], [1, 1, 0]]
    """
    import pathlib

    from .inputs import InputShape

    path = pathlib.Path(path)
    name = f"{path.stem}.label-{value}"
    return InputShape(
        name, mask, "mask", {"label": value}, "labels", str(path), kind, georef=georef
    )


def read_label_array(path, kind):
    """Read the integer labels of a PNG, TIFF or ``.npy`` file.

    Parameters
    ----------
    path : pathlib.Path
    kind : {'png', 'tiff', 'npy'}
        The detected file format.

    Returns
    -------
    (H, W) ndarray of int64

    Raises
    ------
    ReadError
        When the file is of another format, cannot be decoded, is not 2D, or holds colours,
        fractions or negative values.
    EmptyInputError
        When every value is 0.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "labels.npy"
    ...     np.save(path, np.array([[0, 3, 3], [7, 7, 0]], dtype=np.uint8))
    ...     labels = read_label_array(path, "npy")
    >>> labels.dtype, labels.tolist()
    (dtype('int64'), [[0, 3, 3], [7, 7, 0]])
    """
    if kind == "npy":
        try:
            arr = np.load(path, allow_pickle=False)
        except (ValueError, OSError, EOFError) as exc:
            raise ReadError(f"{path}: cannot read the NumPy array ({exc})") from exc
        if arr.dtype != bool and not np.issubdtype(arr.dtype, np.integer):
            raise ReadError(f"{path}: labels must be integers, got dtype {arr.dtype}")
    elif kind in ("png", "tiff"):
        from PIL import Image, UnidentifiedImageError

        try:
            with Image.open(path) as im:
                if getattr(im, "n_frames", 1) > 1:
                    raise ReadError(f"{path}: the image has several frames; one is read")
                if im.mode not in _MODES:
                    raise ReadError(
                        f"{path}: a {im.mode} image holds colours, not labels; save the labels "
                        "as a grey-level (8/16/32-bit) or palette image"
                    )
                im.load()
                arr = np.asarray(im)
        except (UnidentifiedImageError, Image.DecompressionBombError, OSError) as exc:
            raise ReadError(f"{path}: cannot decode the image ({exc})") from exc
    else:
        raise ReadError(
            f"{path}: --labels reads PNG, TIFF or NumPy .npy label images, not {kind.upper()}"
        )
    if arr.ndim != 2 or arr.size == 0:
        raise ReadError(f"{path}: expected a non-empty 2D label image, got shape {arr.shape}")
    arr = arr.astype(np.int64)
    if arr.min() < 0:
        raise ReadError(f"{path}: labels must be 0 or more, found {int(arr.min())}")
    if not arr.any():
        raise EmptyInputError(f"{path}: no object (every label is 0)")
    return arr


def split_labels(labels):
    """Yield ``(value, mask)`` for each distinct non-zero label, by increasing value.

    Parameters
    ----------
    labels : (H, W) ndarray of int

    Yields
    ------
    value : int
    mask : (H, W) ndarray of bool
        Read-only.

    Examples
    --------
    >>> lab = np.array([[0, 2, 2], [5, 5, 0]])
    >>> [(v, int(m.sum())) for v, m in split_labels(lab)]
    [(2, 2), (5, 2)]
    """
    for value in np.unique(labels[labels != 0]).tolist():
        mask = labels == value
        mask.flags.writeable = False
        yield int(value), mask

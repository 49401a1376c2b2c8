"""Name the shapes of a multi-feature input by one of their properties (``--id-field``).

By default the features of a FeatureCollection or an OGR layer are written under
``STEM.ID`` (the feature's id, or its index). With an *id field* they are written under
``STEM.VALUE``, the feature's value of that property made file-name safe (characters other
than letters, digits, ``_``, ``.`` and ``-`` become ``_``; at most :data:`MAX_NAME_BYTES`
bytes, see :func:`safe_name`). A feature whose value is missing,
null or blank keeps its default name, with a warning; repeated names are made unique by the
command line (``-2``, ``-3``...).
"""

from __future__ import annotations

import dataclasses
import hashlib
import logging
import re

from ..errors import ReadError

__all__ = ["MAX_NAME_BYTES", "for_content", "name_by_field", "safe_name"]

logger = logging.getLogger("medial_denoise.io")


#: Longest name :func:`safe_name` returns, in UTF-8 bytes, so that with the input's stem and
#: the longest output suffix the file name stays far below the usual 255-byte limit.
MAX_NAME_BYTES = 100


def safe_name(value):
    """Return `value` as a file-name safe string (possibly empty).

    A name longer than :data:`MAX_NAME_BYTES` is cut there and ends in ``-`` and ten hex
    digits of the SHA-256 of the whole value, so long names that differ only at the end
    stay apart.

    Examples
    --------
    >>> safe_name("Lake Victoria / Nalubaale")
    'Lake_Victoria_Nalubaale'
    >>> len(safe_name("x" * 300)), safe_name("x" * 300)[-11:]
    (100, '-0d4e2ca9e9')
    """
    name = re.sub(r"[^\w.-]+", "_", str(value)).strip("._")
    raw = name.encode("utf-8")
    if len(raw) <= MAX_NAME_BYTES:
        return name
    digest = hashlib.sha256(str(value).encode("utf-8")).hexdigest()[:10]
    head = raw[: MAX_NAME_BYTES - 11].decode("utf-8", "ignore").rstrip("._")
    return f"{head}-{digest}"


def name_by_field(shapes, field, *, stem, source):
    """Return `shapes` renamed ``f"{stem}.{value}"`` by their property `field`.

    Parameters
    ----------
    shapes : list of InputShape
        The features of one input.
    field : str or None
        The property; None returns `shapes` unchanged.
    stem : str
        The input's file stem.
    source : str
        The input's path, for messages.

    Returns
    -------
    list of InputShape

    Raises
    ------
    ReadError
        When no feature has the property (the message lists the properties there are).

    Examples
    --------
    >>> import shapely
    >>> from medial_denoise.io import InputShape
    >>> lakes = [InputShape(f"lakes.{i}", shapely.box(0, 0, 1, 1), "geometry", {"id": name})
    ...          for i, name in enumerate(["north", "south"])]
    >>> [s.name for s in name_by_field(lakes, "id", stem="lakes", source="lakes.geojson")]
    ['lakes.north', 'lakes.south']
    >>> name_by_field(lakes, "name", stem="lakes", source="lakes.geojson")
    Traceback (most recent call last):
        ...
    medial_denoise.errors.ReadError: lakes.geojson: no feature has the property 'name' ...
    """
    if field is None:
        return shapes
    if not any(field in shape.properties for shape in shapes):
        names = sorted({key for shape in shapes for key in shape.properties})
        listed = ", ".join(names[:20]) + (", ..." if len(names) > 20 else "")
        raise ReadError(
            f"{source}: no feature has the property {field!r} (--id-field); "
            f"the properties are: {listed or 'none'}"
        )
    out = []
    for shape in shapes:
        value = shape.properties.get(field)
        suffix = "" if value is None else safe_name(value)
        if not suffix:
            logger.warning(
                "%s [%s]: property %r is missing or blank; keeping the name %r",
                source,
                shape.name,
                field,
                shape.name,
            )
            out.append(shape)
            continue
        out.append(dataclasses.replace(shape, name=f"{stem}.{suffix}"))
    return out


def for_content(shape):
    r"""`shape` with its name and source fit to be written inside a file (UTF-8 text).

    A file name that is not UTF-8 (Latin-1 bytes on Linux) reaches Python with its bad bytes
    as lone surrogates, which keep the output files' names right but cannot be encoded into
    their JSON, SVG or GeoPackage text; inside the files each such byte is written as U+FFFD.
    Names that are UTF-8 come back unchanged (and `shape` itself).

    Parameters
    ----------
    shape : InputShape

    Returns
    -------
    InputShape

    Examples
    --------
    >>> import os
    >>> import numpy as np
    >>> from medial_denoise.io import InputShape
    >>> shape = InputShape(os.fsdecode(b"caf\xe9"), np.ones((3, 3), bool), "mask")
    >>> for_content(shape).name
    'caf�'
    >>> for_content(InputShape("café", shape.data, "mask")).name
    'café'
    """
    import dataclasses

    name, source = content_text(shape.name), content_text(shape.source)
    if name == shape.name and source == shape.source:
        return shape
    return dataclasses.replace(shape, name=name, source=source)


def content_text(value):
    """`value` with the lone surrogates of undecodable file-name bytes as U+FFFD (or as is)."""
    if not isinstance(value, str):
        return value
    return value.encode("utf-8", "surrogateescape").decode("utf-8", "replace")

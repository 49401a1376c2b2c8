"""Decide which reader a file needs, from its first bytes and its extension.

A *kind* is the format a file holds: ``'png'``, ``'gif'``, ``'tiff'``, ``'bmp'``, ``'jpeg'``
(images), ``'npy'`` (a NumPy array), ``'geojson'`` or ``'wkt'`` (vector text), ``'svg'``
(XML text: the SVG reader checks that the root element is ``<svg>``),
``'gpkg'``, ``'shapefile'`` or ``'flatgeobuf'`` (read through pyogrio). The content
decides the kind; a known extension must agree with it, and an unknown or missing extension
defers to the content.
"""

from __future__ import annotations

import re

from ..errors import ReadError

__all__ = [
    "IMAGE_KINDS",
    "OGR_KINDS",
    "EXTENSIONS",
    "sniff_content",
    "decide_kind",
    "read_bytes",
    "read_head",
]

#: Kinds read by the image reader.
IMAGE_KINDS = frozenset({"png", "gif", "tiff", "bmp", "jpeg"})

#: Extension (lower case, with the dot) -> the kinds a file with that extension may hold.
EXTENSIONS = {
    ".png": ("png",),
    ".gif": ("gif",),
    ".tif": ("tiff",),
    ".tiff": ("tiff",),
    ".bmp": ("bmp",),
    ".dib": ("bmp",),
    ".jpg": ("jpeg",),
    ".jpeg": ("jpeg",),
    ".jpe": ("jpeg",),
    ".jfif": ("jpeg",),
    ".npy": ("npy",),
    ".geojson": ("geojson",),
    ".json": ("geojson",),
    ".wkt": ("wkt",),
    ".txt": ("wkt", "geojson"),
    ".gpkg": ("gpkg",),
    ".shp": ("shapefile",),
    ".fgb": ("flatgeobuf",),
    ".svg": ("svg",),
}

#: Kinds read by the pyogrio reader (:mod:`.read_ogr`).
OGR_KINDS = frozenset({"gpkg", "shapefile", "flatgeobuf"})

_MAGIC = (
    (b"\x89PNG\r\n\x1a\n", "png"),
    (b"GIF87a", "gif"),
    (b"GIF89a", "gif"),
    (b"II*\x00", "tiff"),
    (b"MM\x00*", "tiff"),
    (b"II+\x00", "tiff"),
    (b"MM\x00+", "tiff"),
    (b"\xff\xd8\xff", "jpeg"),
    (b"\x93NUMPY", "npy"),
    (b"BM", "bmp"),
    (b"SQLite format 3\x00", "gpkg"),
    (b"\x00\x00\x27\x0a", "shapefile"),
    (b"fgb\x03", "flatgeobuf"),
)

_WKT_KEYWORD = re.compile(
    r"(?:SRID\b[^;\n]*;?\s*)?(?:MULTI)?(?:POLYGON|POINT|LINESTRING|CURVEPOLYGON|SURFACE)"
    r"|GEOMETRYCOLLECTION|TRIANGLE|TIN|POLYHEDRALSURFACE|CIRCULARSTRING|COMPOUNDCURVE",
    re.IGNORECASE,
)


_XML_START = re.compile(r"<(?:\?xml[\s?]|svg[\s>/:]|!DOCTYPE\s|!--)")


def sniff_content(head):
    """Return the kind of a file from its first bytes, or None when unrecognised.

    Parameters
    ----------
    head : bytes
        The first bytes of the file (512 are plenty).

    Returns
    -------
    str or None
        One of the kinds listed in the module docstring.
    """
    for magic, kind in _MAGIC:
        if head.startswith(magic):
            return kind
    encoding = "utf-16" if head[:2] in (b"\xff\xfe", b"\xfe\xff") else "utf-8"
    text = head.decode(encoding, errors="ignore").lstrip("\ufeff \t\r\n")
    if _XML_START.match(text):
        return "svg"
    if text.startswith("{"):
        return "geojson"
    if _WKT_KEYWORD.match(text):
        return "wkt"
    return None


def decide_kind(path, head):
    """Return the kind of the file at `path`, checking its content against its extension.

    Parameters
    ----------
    path : pathlib.Path
        The file (only its suffix is used here).
    head : bytes
        Its first bytes.

    Returns
    -------
    str
        The kind.

    Raises
    ------
    ReadError
        When the content is unrecognised, or disagrees with a known extension.
    """
    content = sniff_content(head)
    suffix = path.suffix.lower()
    allowed = EXTENSIONS.get(suffix)
    if content is None:
        if allowed:
            raise ReadError(
                f"{path}: not a {'/'.join(a.upper() for a in allowed)} file "
                "(its content is not recognised)"
            )
        raise ReadError(
            f"{path}: unrecognised file format; supported are PNG, GIF, TIFF, BMP, JPEG, "
            "NumPy .npy, GeoJSON, WKT, GeoPackage, Shapefile, FlatGeobuf and SVG"
        )
    if allowed is not None and content not in allowed:
        raise ReadError(
            f"{path}: the content is {content.upper()} but the extension {suffix!r} "
            f"says {'/'.join(a.upper() for a in allowed)}; rename the file"
        )
    return content


def read_bytes(path, size=-1):
    """The first `size` bytes (all with -1) of the file at `path`.

    Raises
    ------
    ReadError
        When the file is missing, a directory or unreadable (one line naming it).
    """
    try:
        with path.open("rb") as fh:
            return fh.read(size)
    except FileNotFoundError:
        raise ReadError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise ReadError(f"{path}: is a directory, not a file") from None
    except OSError as exc:
        raise ReadError(f"{path}: cannot read the file ({exc.strerror or exc})") from exc


def read_head(path, size=512):
    """The first `size` bytes of the file at `path`, for :func:`decide_kind`.

    Raises
    ------
    ReadError
        When the file is missing, a directory, unreadable or empty (one line naming it).
    """
    head = read_bytes(path, size)
    if not head:
        raise ReadError(f"{path}: the file is empty")
    return head

"""Read binary masks from raster images and NumPy ``.npy`` files.

Terms
-----
Grey level
    What is thresholded. Colour images are converted to luma (ITU-R 601), palette images
    through their palette. An image with a varying alpha channel (a transparent background)
    uses its opacity as the grey level instead, so an opaque shape on a transparent
    background is bright whatever its colour; a constant alpha channel is ignored.
Mid-grey
    The threshold: a pixel is *bright* when its grey level is at least half of the full
    scale (128 of 255 for 8-bit, 32768 of 65535 for 16-bit, 0.5 for float images, which
    must lie in [0, 1]). An image whose only grey levels are 0 and 1 (a label mask saved
    without scaling) reads 1 as bright. ``level=`` sets another threshold: a grey level
    (a pixel is bright when its level is at least that), or ``'otsu'`` (Otsu's threshold of
    the image's histogram, ``skimage.filters.threshold_otsu``: bright above it). When an image
    with levels other than black and white is thresholded at mid-grey, an info message is
    logged on the ``medial_denoise.io`` logger (shown by the command line with ``-v``).
Foreground
    Which pixels are the object: ``'white'`` (bright pixels), ``'black'`` (dark pixels) or
    ``'auto'``: the colour held by the majority of the pixels on the image border is the
    background, the other one the object; a tie makes black the background (white shapes
    on black, as in the MPEG-7 set).

A ``.npy`` file holds a 2D boolean or numeric array; every non-zero element is object. It is
taken as it is (no foreground choice), so an array that is non-zero everywhere is accepted.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import re
import struct
import tokenize
import warnings

import numpy as np

from .._cstderr import captured_c_stderr
from ..errors import EmptyInputError, InputError, ReadError

__all__ = ["FOREGROUNDS", "read_image_mask", "read_npy_mask", "threshold_image"]

#: Valid values of the `foreground` option.
FOREGROUNDS = ("auto", "white", "black")

# What Pillow raises on damaged data: the classes its own format identification catches
# (SyntaxError, IndexError, TypeError, struct.error) and what decoders raise while loading
# (OSError for truncated data, ValueError, EOFError; a TIFF without dimensions: TypeError).
# MemoryError too: images are capped at MAX_IMAGE_PIXELS, so it comes from a damaged length
# field (a PNG chunk claiming 4 GiB makes Pillow read that much at once).
_PILLOW_DECODE_ERRORS = (
    MemoryError,
    OSError,
    SyntaxError,
    ValueError,
    TypeError,
    IndexError,
    KeyError,
    EOFError,
    ZeroDivisionError,
    struct.error,
)

logger = logging.getLogger("medial_denoise.io")


def _check_level(level):
    if level is None or level == "otsu":
        return level
    if isinstance(level, bool) or not isinstance(level, (int, float, np.number)):
        raise InputError(f"level must be a number or 'otsu', got {level!r}")
    if not math.isfinite(float(level)):
        raise InputError(f"level must be finite, got {level!r}")
    return float(level)


def _bright(levels, full_scale, level, name):
    """Which pixels are bright, and the threshold used (for messages)."""
    if level == "otsu":
        from skimage.filters import threshold_otsu

        lo, hi = levels.min(), levels.max()
        t = float(lo) if lo == hi else float(threshold_otsu(levels))
        return levels > t, f"level 'otsu' ({t:g})"
    if level is not None:
        return levels >= level, f"level {level:g}"
    if full_scale > 1 and np.issubdtype(levels.dtype, np.integer) and levels.max() <= 1:
        full_scale = 1
    grey = np.any((levels != 0) & (levels != full_scale))
    if grey:
        logger.info(
            "%s: grey levels other than black and white thresholded at mid-grey (%g of %g); "
            "--level VALUE|otsu sets another threshold",
            name,
            full_scale / 2,
            full_scale,
            extra={"once": "mid-grey"},
        )
    return levels >= full_scale / 2, "mid-grey"


def _check_foreground(foreground):
    if foreground not in FOREGROUNDS:
        raise InputError(
            f"foreground must be one of {', '.join(map(repr, FOREGROUNDS))}, got {foreground!r}"
        )


def _grey_levels(im):
    """Return ``(levels, full_scale)`` of a loaded Pillow image."""
    if im.mode == "1":
        return np.asarray(im, dtype=np.uint8), 1
    if "A" in im.getbands() or im.info.get("transparency") is not None:
        alpha = np.asarray(im.convert("RGBA").getchannel("A"))
        if alpha.min() != alpha.max():
            return alpha, 255
    if im.mode.startswith("I;16"):
        return np.asarray(im), 65535
    if im.mode == "I":
        a = np.asarray(im)
        if a.min() < 0 or a.max() > 65535:
            raise ReadError("32-bit integer image with values outside 0..65535")
        return a, 65535
    if im.mode == "F":
        a = np.asarray(im)
        if not np.isfinite(a).all() or a.min() < 0 or a.max() > 1:
            raise ReadError("float image with values outside [0, 1] (or NaN)")
        return a, 1.0
    return np.asarray(im.convert("L")), 255


def threshold_image(levels, *, full_scale=255, foreground="auto", name="image", level=None):
    """Turn grey levels into an object mask.

    Parameters
    ----------
    levels : (H, W) ndarray of int or float
        Grey levels from 0 to `full_scale`.
    full_scale : int or float, optional
        The brightest level (255 for 8-bit images).
    foreground : {'auto', 'white', 'black'}, optional
        Which pixels are object; see the module docstring.
    name : str, optional
        How to name the input in error messages (a path).
    level : float or 'otsu', optional
        The threshold: default mid-grey (``full_scale / 2``), else a grey level (bright when
        at least that) or ``'otsu'`` (bright above Otsu's threshold).

    Returns
    -------
    (H, W) ndarray of bool
        True on object pixels.

    Raises
    ------
    EmptyInputError
        When no pixel, or every pixel, is object.

    Examples
    --------
    >>> import numpy as np
    >>> levels = np.zeros((5, 5), dtype=np.uint8)
    >>> levels[1:4, 1:4] = 255
    >>> int(threshold_image(levels).sum())
    9
    """
    _check_foreground(foreground)
    level = _check_level(level)
    levels = np.asarray(levels)
    if levels.ndim != 2 or levels.size == 0:
        raise InputError(f"{name}: expected a non-empty 2D image, got shape {levels.shape}")
    bright, at = _bright(levels, full_scale, level, name)
    if foreground == "auto":
        border = np.concatenate([bright[0], bright[-1], bright[1:-1, 0], bright[1:-1, -1]])
        foreground = "black" if 2 * np.count_nonzero(border) > border.size else "white"
        how = f"foreground='auto' chose {foreground} (the border majority is the background)"
    else:
        how = f"foreground={foreground!r}"
    if level is not None:
        how += f", {at}"
    mask = bright if foreground == "white" else ~bright
    n = np.count_nonzero(mask)
    if n == 0:
        # n == 0: every pixel is on the background's side of the level (a level above the
        # image's largest value makes every pixel dark, not the image black)
        side = "bright" if bright.all() else "dark"
        raise EmptyInputError(f"{name}: no object pixels ({how}; every pixel is {side})")
    if n == mask.size:
        raise EmptyInputError(
            f"{name}: every pixel is object ({how}); choose the other foreground colour"
        )
    return mask


def _is_tiff(path):
    """Whether `path` starts with a TIFF or BigTIFF signature (False when unreadable)."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(4)
    except (OSError, TypeError, ValueError):
        return False
    return head in (b"II*\0", b"MM\0*", b"II+\0", b"MM\0+")


# libtiff prefixes every message with its module: TIFFFetchNormalTag, ZIPDecode, LZWDecode,
# JPEGLib, OJPEGReadHeader, Fax3Decode2D, PredictorSetup, _TIFFVSetField, ... or the name of
# the file it decodes (Pillow names it "tempfile.tif").
_LIBTIFF_LINE = re.compile(
    r"^(_?TIFF\w*|\w*(Decode|Encode|Setup|Predictor)\w*|JPEGLib|OJPEG\w*|Fax\w*|LZW\w*|ZIP\w*"
    r"|LZMA\w*|ZSTD\w*|PixarLog\w*|LERC\w*|WEBP\w*|JBIG\w*|SGILog\w*|NeXT\w*|ThunderScan\w*|[^\s:/]+\.tiff?)"
    r":( |$)"
)


def _c_note(lines):
    """The lines of libtiff among `lines` as ``"; libtiff: FIRST (and N more)"``, or ``""``.

    Other lines (another thread's output while descriptor 2 was captured) go back to it.
    """
    ours = [line for line in lines if _LIBTIFF_LINE.match(line)]
    others = [line for line in lines if not _LIBTIFF_LINE.match(line)]
    if others:
        with contextlib.suppress(OSError):
            os.write(2, ("\n".join(others) + "\n").encode("utf-8", "replace"))
    lines[:] = ours
    if not ours:
        return ""
    more = f" (and {len(ours) - 1} more)" if len(ours) > 1 else ""
    return f"; libtiff: {ours[0][:200]}{more}"


def read_image_mask(path, *, foreground="auto", level=None):
    """Read a PNG, GIF, TIFF, BMP or JPEG file as an object mask.

    Parameters
    ----------
    path : str or os.PathLike
        The image file. Only single-frame images are read.
    foreground : {'auto', 'white', 'black'}, optional
        Which pixels are object; see the module docstring.
    level : float or 'otsu', optional
        The grey-level threshold (default mid-grey); see the module docstring.

    Returns
    -------
    (H, W) ndarray of bool
        True on object pixels.

    Raises
    ------
    ReadError
        When the file cannot be decoded, has several frames, or has an unsupported mode.
    EmptyInputError
        When no pixel, or every pixel, is object.

    Examples
    --------
    A black 10 x 20 rectangle on white: with ``foreground='auto'`` the rectangle is the object
    (the border's colour is background); ``'white'`` takes the white pixels instead.

    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> from PIL import Image
    >>> grey = np.full((20, 30), 255, dtype=np.uint8)
    >>> grey[5:15, 5:25] = 0
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "rect.png"
    ...     Image.fromarray(grey).save(path)
    ...     mask = read_image_mask(path)
    ...     white = read_image_mask(path, foreground="white")
    >>> mask.shape, mask.dtype, int(mask.sum()), int(white.sum())
    ((20, 30), dtype('bool'), 200, 400)
    """
    from PIL import Image, UnidentifiedImageError

    _check_foreground(foreground)
    level = _check_level(level)
    # libtiff prints to file descriptor 2 itself: catch it, to fold it into our one line.
    capture = captured_c_stderr() if _is_tiff(path) else contextlib.nullcontext([])
    try:
        with capture as c_lines, warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            # Pillow only warns between MAX_IMAGE_PIXELS and twice that: refuse it all.
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(path) as im:
                frames = getattr(im, "n_frames", 1)
                if frames > 1:
                    raise ReadError(
                        f"{path}: the image has {frames} frames; only single-frame images are read"
                    )
                im.load()
                # Pillow warns while decoding when it skips damaged data (a TIFF tag larger
                # than the file, corrupt EXIF): what it decoded may not be the image.
                if caught:
                    damage = " ".join(str(caught[0].message).split())
                    raise ReadError(f"{path}: damaged image file ({damage})")
                try:
                    levels, full_scale = _grey_levels(im)
                except ReadError as exc:
                    raise ReadError(f"{path}: {exc}") from None
    except (Image.DecompressionBombWarning, Image.DecompressionBombError) as exc:
        raise ReadError(
            f"{path}: refused as a possible decompression bomb ({exc}); save a larger mask "
            "as a .npy file"
        ) from exc
    except ReadError:
        _c_note(c_lines)  # give other threads' lines back to descriptor 2
        raise
    except UnidentifiedImageError as exc:
        raise ReadError(f"{path}: cannot decode the image ({exc}{_c_note(c_lines)})") from exc
    except _PILLOW_DECODE_ERRORS as exc:
        why = f"{exc or type(exc).__name__}{_c_note(c_lines)}"
        raise ReadError(f"{path}: cannot decode the image ({why})") from exc
    note = _c_note(c_lines)
    if note:
        # libtiff printed something although the decode returned an image: with Pillow's
        # wheels (tested: a TIFF with unknown tags prints nothing) that is an error, e.g. a
        # JPEG strip it gave up on, so the pixels may not be the image's.
        raise ReadError(f"{path}: damaged image file ({note[2:]})")
    if levels.ndim != 2:
        raise ReadError(f"{path}: unsupported image layout {levels.shape}")
    return threshold_image(
        levels, full_scale=full_scale, foreground=foreground, name=str(path), level=level
    )


def read_npy_mask(path):
    """Read a 2D NumPy array from a ``.npy`` file; non-zero elements are object.

    Parameters
    ----------
    path : str or os.PathLike
        The ``.npy`` file (pickled object arrays are refused).

    Returns
    -------
    (H, W) ndarray of bool

    Raises
    ------
    ReadError
        When the file is not a readable array, not 2D, not boolean or numeric, or has NaN.
    EmptyInputError
        When the array is empty or all zero.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "labels.npy"
    ...     np.save(path, np.array([[0, 2, 2, 0], [0, 7, 0, 0], [0, 0, 0, 0]]))
    ...     mask = read_npy_mask(path)
    >>> mask.dtype, mask.astype(int).tolist()
    (dtype('bool'), [[0, 1, 1, 0], [0, 1, 0, 0], [0, 0, 0, 0]])
    """
    arr = _load_npy(path)
    if arr.ndim != 2:
        raise ReadError(f"{path}: expected a 2D array, got shape {arr.shape}")
    if arr.dtype != bool and not (
        np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)
    ):
        raise ReadError(f"{path}: expected a boolean or numeric array, got dtype {arr.dtype}")
    if np.issubdtype(arr.dtype, np.floating) and not np.isfinite(arr).all():
        raise ReadError(f"{path}: the array holds NaN or infinite values")
    mask = arr != 0
    if not mask.any():
        raise EmptyInputError(f"{path}: no object (the array is empty or all zero)")
    return mask


# What numpy's header parser raises on damaged bytes: a bad literal fails in ast
# (SyntaxError, ValueError), in its Python 2 fallback in tokenize (TokenError), or on a
# nesting too deep for the parser (RecursionError, MemoryError on a 10 kB header).
_NPY_HEADER_ERRORS = (
    ValueError,
    TypeError,
    SyntaxError,
    tokenize.TokenError,
    EOFError,
    OSError,
    RecursionError,
    MemoryError,
)


def _load_npy(path):
    """Load a ``.npy`` array after checking that its header agrees with the file size.

    The header is checked before any data is allocated, so a small file whose header claims
    a huge shape is refused instead of allocating that shape.
    """
    fmt = np.lib.format
    try:
        size = os.path.getsize(path)
        with open(path, "rb") as fh, warnings.catch_warnings():
            # Headers numpy can only parse with its Python 2 fallback load all the same.
            warnings.filterwarnings("ignore", message="Reading `.npy`", category=UserWarning)
            version = fmt.read_magic(fh)
            if version == (1, 0):
                shape, _, dtype = fmt.read_array_header_1_0(fh)
            elif version in ((2, 0), (3, 0)):
                shape, _, dtype = fmt.read_array_header_2_0(fh)
            else:
                raise ReadError(f"{path}: unsupported .npy format version {version}")
            _check_npy_header(path, shape, dtype, size - fh.tell())
            fh.seek(0)
            arr = fmt.read_array(fh, allow_pickle=False)
    except _NPY_HEADER_ERRORS as exc:
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise ReadError(f"{path}: cannot read the NumPy array ({reason})") from None
    if not isinstance(arr, np.ndarray):  # pragma: no cover - read_array returns arrays
        raise ReadError(f"{path}: does not hold a single array")
    return arr


def _check_npy_header(path, shape, dtype, available):
    if len(shape) != 2 or min(shape) < 0:
        raise ReadError(f"{path}: expected a 2D array, got shape {shape}")
    if dtype.hasobject:
        raise ReadError(f"{path}: holds Python objects (pickled data is not read)")
    if dtype.kind not in "biuf" or dtype.shape:
        raise ReadError(f"{path}: expected a boolean or numeric array, got dtype {dtype}")
    needed = math.prod(shape) * dtype.itemsize
    if needed > available:
        raise ReadError(
            f"{path}: the header claims a {shape[0]} x {shape[1]} {dtype} array "
            f"({needed} bytes) but the file holds {max(available, 0)} bytes of data"
        )

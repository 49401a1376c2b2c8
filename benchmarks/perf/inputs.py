"""Seeded noisy inputs: blob masks (plain, with holes, many objects) and noisy polygons.

A *noisy blob* is a star-shaped region ``rho < r(theta)`` around a centre, where ``r`` is a
smooth low-frequency outline (Fourier modes 2..5) plus boundary noise: a correlated radial
jitter of about one sample spacing and narrow bumps and notches (spikes) of 3 to 12 spacings,
one every ~150 spacings of perimeter. The spikes are what pruning must remove. For masks the
spacing is one pixel, whatever the image size, as for scanner or segmentation noise; for
polygons it is the vertex spacing, so a polygon with ``n`` vertices has ``n`` boundary samples at
``spacing = perimeter / n``.

Masks are rasterised in row blocks inside each blob's bounding box (no full-size float
temporaries), so a 16384 x 16384 mask needs little more than its own 268 MB.
"""

from __future__ import annotations

import numpy as np
from scipy.ndimage import gaussian_filter1d

__all__ = [
    "MASK_KINDS",
    "NOISE_KINDS",
    "blob_mask",
    "make_mask",
    "noise_mask",
    "noisy_polygon",
    "radius_table",
]

#: The mask variants: one plain blob, one blob with five holes, an 8 x 8 grid of blobs.
MASK_KINDS = ("plain", "holes", "many")
#: Pure-noise masks: a one-pixel checkerboard (one object, a hole at every other pixel at
#: connectivity 2) and 50 % salt-and-pepper (a noisy threshold: many objects and holes).
NOISE_KINDS = ("checker", "salt")

_BLOCK_PIXELS = 1 << 22


def radius_table(m, r0, spacing, rng, *, low=0.12, spikes_per=150.0):
    """Return a noisy outline ``r(theta)`` sampled at ``m`` angles ``2 pi i / m - pi``.

    Parameters
    ----------
    m : int
        Number of angles.
    r0 : float
        Mean radius.
    spacing : float
        The noise unit (one pixel, or one polygon vertex spacing).
    rng : numpy.random.Generator
        Source of randomness.
    low : float, optional
        Relative amplitude of each low-frequency mode (2..5).
    spikes_per : float, optional
        Perimeter length (in spacings) per spike.

    Returns
    -------
    (m,) ndarray of float
    """
    theta = np.linspace(-np.pi, np.pi, m, endpoint=False)
    r = np.ones(m)
    for k in range(2, 6):
        r += rng.uniform(0.3, 1.0) * low / (k - 1) * np.cos(k * theta + rng.uniform(0, 2 * np.pi))
    r *= r0
    step = 2 * np.pi * r0 / m  # arc length between table entries
    jitter = gaussian_filter1d(rng.standard_normal(m), 2.0 * spacing / step, mode="wrap")
    jitter *= 0.8 * spacing / max(jitter.std(), 1e-12)
    r += jitter
    n_spikes = max(1, int(2 * np.pi * r0 / spacing / spikes_per))
    for phi in rng.uniform(-np.pi, np.pi, n_spikes):
        height = rng.uniform(3.0, 12.0) * spacing * rng.choice((-1.0, 1.0))
        width = rng.uniform(1.0, 3.0) * spacing / r0  # in radians
        half = int(np.ceil(4 * width / (2 * np.pi) * m)) + 1
        i0 = int((phi + np.pi) / (2 * np.pi) * m)
        idx = np.arange(i0 - half, i0 + half + 1)
        d = (theta[idx % m] - phi + np.pi) % (2 * np.pi) - np.pi
        r[idx % m] += height * np.exp(-0.5 * (d / width) ** 2)
    return np.maximum(r, 0.2 * r0)


def _paint(mask, cx, cy, table, value):
    """Set ``mask`` to ``value`` where ``rho < table[theta]`` around ``(cx, cy)``, by rows."""
    h, w = mask.shape
    m = len(table)
    rmax = float(table.max()) + 1.0
    x0, x1 = max(0, int(cx - rmax)), min(w, int(cx + rmax) + 2)
    y0, y1 = max(0, int(cy - rmax)), min(h, int(cy + rmax) + 2)
    dx = (np.arange(x0, x1) - cx).astype(np.float32)[None, :]
    rows = max(1, _BLOCK_PIXELS // max(1, x1 - x0))
    tab = table.astype(np.float32)
    scale = np.float32(m / (2 * np.pi))
    for r in range(y0, y1, rows):
        dy = (np.arange(r, min(r + rows, y1)) - cy).astype(np.float32)[:, None]
        idx = ((np.arctan2(dy, dx) + np.float32(np.pi)) * scale).astype(np.int32)
        idx %= m
        inside = np.hypot(dy, dx) < tab[idx]
        block = mask[r : r + len(dy), x0:x1]
        if value:
            block |= inside
        else:
            block &= ~inside


def _table_size(r):
    return int(2 ** np.ceil(np.log2(max(1024.0, 8 * np.pi * r))))


def blob_mask(size, *, kind="plain", rng=0):
    """Return a seeded ``size`` x ``size`` boolean mask of noisy blobs.

    Parameters
    ----------
    size : int
        Side of the square mask in pixels (at least 64).
    kind : {'plain', 'holes', 'many'}, optional
        One blob; one blob with five noisy holes; an 8 x 8 grid of separate blobs.
    rng : int or numpy.random.Generator, optional
        Seed or generator.

    Returns
    -------
    (size, size) ndarray of bool
        Objects never touch the image border (margin of at least 2 pixels).
    """
    if kind not in MASK_KINDS:
        raise ValueError(f"kind must be one of {MASK_KINDS}, got {kind!r}")
    if size < 64:
        raise ValueError(f"size must be at least 64, got {size}")
    rng = np.random.default_rng(rng)
    mask = np.zeros((size, size), dtype=bool)
    c = (size - 1) / 2.0
    if kind == "many":
        g = 8
        cell = size / g
        for i in range(g):
            for j in range(g):
                r0 = 0.30 * cell
                t = np.minimum(radius_table(_table_size(r0), r0, 1.0, rng), 0.5 * cell - 2.5)
                _paint(mask, (j + 0.5) * cell - 0.5, (i + 0.5) * cell - 0.5, t, True)
        return mask
    r0 = 0.36 * size
    t = np.minimum(radius_table(_table_size(r0), r0, 1.0, rng), 0.5 * size - 3.0)
    _paint(mask, c, c, t, True)
    if kind == "holes":
        for k in range(5):
            a = 2 * np.pi * k / 5 + 0.3
            rh = 0.045 * size
            th = np.minimum(radius_table(_table_size(rh), rh, 1.0, rng), 0.055 * size)
            _paint(mask, c + 0.17 * size * np.cos(a), c + 0.17 * size * np.sin(a), th, False)
    return mask


def noise_mask(size, *, kind="salt", rng=0):
    """Return a ``size`` x ``size`` noise mask: a checkerboard or seeded salt-and-pepper.

    Parameters
    ----------
    size : int
        Side of the square mask in pixels.
    kind : {'checker', 'salt'}, optional
        ``'checker'``: pixel ``(r, c)`` is set when ``r + c`` is even; ``'salt'``: each pixel
        is set with probability 0.5.
    rng : int or numpy.random.Generator, optional
        Seed or generator (salt only).

    Returns
    -------
    (size, size) ndarray of bool
    """
    if kind not in NOISE_KINDS:
        raise ValueError(f"kind must be one of {NOISE_KINDS}, got {kind!r}")
    if kind == "checker":
        r = np.arange(size)
        return (r[:, None] + r[None, :]) % 2 == 0
    return np.random.default_rng(rng).random((size, size)) < 0.5


def make_mask(size, kind, *, rng=0):
    """Return the mask of any kind of :data:`MASK_KINDS` or :data:`NOISE_KINDS`."""
    if kind in NOISE_KINDS:
        return noise_mask(size, kind=kind, rng=rng)
    return blob_mask(size, kind=kind, rng=rng)


def noisy_polygon(n, *, rng=0, radius=1000.0):
    """Return a seeded noisy star-shaped polygon with ``n`` vertices and its vertex spacing.

    Parameters
    ----------
    n : int
        Number of vertices (= boundary samples at the returned spacing), at least 100.
    rng : int or numpy.random.Generator, optional
        Seed or generator.
    radius : float, optional
        Mean radius in polygon units.

    Returns
    -------
    polygon : shapely.Polygon
        A valid polygon (star-shaped around the origin, so never self-intersecting).
    spacing : float
        Its perimeter divided by ``n``: resampling at this spacing gives about ``n`` samples.
    """
    import shapely

    if n < 100:
        raise ValueError(f"n must be at least 100, got {n}")
    rng = np.random.default_rng(rng)
    step = 2 * np.pi * radius / n
    r = radius_table(n, radius, step, rng)
    theta = np.linspace(-np.pi, np.pi, n, endpoint=False)
    xy = np.column_stack([r * np.cos(theta), r * np.sin(theta)])
    poly = shapely.Polygon(xy)
    return poly, poly.length / n

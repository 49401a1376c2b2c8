"""Sample shapes shipped with the package, for the demo, examples and tests.

Each sample is a noisy binary mask made by this project with :mod:`medial_denoise.synthetic`
(a clean polygon with known sharp corners, small protrusions glued to its boundary by a seeded
noise model, rasterised with the pixel-centre rule). The samples are built when asked for, from
fixed seeds, so they are the same on every machine and need no data files.

========================  ================================================================
name                      what
========================  ================================================================
``pencil``                a thin pencil with a 23 degree tip, noise all around
``noisy-rectangle``       a rotated rectangle, noise on one long side only (paper, Fig. 15)
``leaf``                  a pointed leaf (70 degree tip) on a thin stem, noise all around
``holes``                 a rectangle with two round holes, noise on every loop
========================  ================================================================

Examples
--------
>>> from medial_denoise.samples import SAMPLE_NAMES, load_sample
>>> SAMPLE_NAMES
('pencil', 'noisy-rectangle', 'leaf', 'holes')
>>> mask = load_sample("holes")
>>> mask.shape, mask.dtype
((256, 256), dtype('bool'))
"""

from __future__ import annotations

import functools

from .errors import InputError

__all__ = ["SAMPLE_NAMES", "load_sample", "sample_synthetic"]

#: Sample side in pixels (each sample is a square mask).
_RESOLUTION = 256

# name -> arguments of medial_denoise.synthetic.make_synthetic (seeds fixed).
_RECIPES = {
    "pencil": {"name": "pencil", "count": 10, "size": (2.5, 5.0), "rng": 3},
    "noisy-rectangle": {
        "name": "rectangle",
        "count": 8,
        "size": (3.0, 7.0),
        "region": (0.18, 0.5),  # the long side at the bottom of the image
        "rng": 5,
    },
    "leaf": {"name": "leaf", "count": 12, "size": (3.0, 6.0), "rng": 2},
    "holes": {"name": "holes", "count": 16, "size": (3.0, 6.0), "rng": 2},
}

#: Names accepted by :func:`load_sample`, in the order the demo shows them.
SAMPLE_NAMES = tuple(_RECIPES)


@functools.cache
def sample_synthetic(name):
    """Return a sample with its ground truth (clean shape, noise pixels, true corners).

    Parameters
    ----------
    name : str
        One of :data:`SAMPLE_NAMES`.

    Returns
    -------
    medial_denoise.synthetic.SyntheticShape
        Its ``noisy_mask`` is the sample; ``clean_mask``, ``noise_mask`` and ``corners``
        the truth. Its arrays are read-only.

    Raises
    ------
    InputError
        When `name` is not a sample name.

    Examples
    --------
    The pencil sample is its clean shape plus 65 pixels of noise in 10 protrusions; its three
    sharp corners include the 22.6 degree tip:

    >>> import numpy as np
    >>> from medial_denoise.samples import load_sample, sample_synthetic
    >>> truth = sample_synthetic("pencil")
    >>> bool((truth.noisy_mask == load_sample("pencil")).all())
    True
    >>> int(truth.clean_mask.sum()), int(truth.noise_mask.sum()), len(truth.protrusions)
    (2935, 65, 10)
    >>> truth.corners.shape, np.round(truth.corner_angles, 1).tolist()
    ((3, 2), [90.0, 22.6, 90.0])
    """
    from .synthetic import make_synthetic

    if name not in _RECIPES:
        raise InputError(f"name: unknown sample {name!r}; choose one of {', '.join(SAMPLE_NAMES)}")
    return make_synthetic(resolution=_RESOLUTION, **_RECIPES[name])


def load_sample(name):
    """Return a sample shape as a binary mask.

    Parameters
    ----------
    name : str
        One of :data:`SAMPLE_NAMES`.

    Returns
    -------
    (256, 256) ndarray of bool
        True on the object (a fresh, writable array).

    Raises
    ------
    InputError
        When `name` is not a sample name.

    Examples
    --------
    >>> from medial_denoise.samples import SAMPLE_NAMES, load_sample
    >>> SAMPLE_NAMES
    ('pencil', 'noisy-rectangle', 'leaf', 'holes')
    >>> mask = load_sample("pencil")
    >>> mask.shape, mask.dtype, int(mask.sum()), mask.flags.writeable
    ((256, 256), dtype('bool'), 3000, True)
    """
    return sample_synthetic(name).noisy_mask.copy()

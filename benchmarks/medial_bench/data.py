"""The real data sets beside the repository, and a reader for the MPEG-7 silhouettes.

The data live in ``../shared/data`` relative to the repository root: MPEG-7 CE-Shape-1 GIFs
in ``mpeg7/`` and the Natural Earth lakes in ``gis/ne_50m_lakes.geojson``. Tests skip and
benchmarks stop when they are absent.
"""

from pathlib import Path

import numpy as np

__all__ = ["LAKES", "MPEG7", "SHARED_DATA", "load_gif"]

#: ``../shared/data`` beside the repository.
SHARED_DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
#: Folder of the MPEG-7 silhouettes (``*.gif``).
MPEG7 = SHARED_DATA / "mpeg7"
#: The Natural Earth 1:50m lakes, a GeoJSON FeatureCollection.
LAKES = SHARED_DATA / "gis" / "ne_50m_lakes.geojson"


def load_gif(path):
    """Read a silhouette as a mask: grey level above 127 is the object.

    Parameters
    ----------
    path : str or pathlib.Path
        An image file Pillow can read (the MPEG-7 GIFs).

    Returns
    -------
    (H, W) ndarray of bool
    """
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("L")) > 127

"""GIS workflows: GeoDataFrames in and out, CRS-aware measures (the ``geo`` extra).

:func:`denoise_geodataframe` denoises the polygons of a GeoDataFrame and returns the kept
axis as one row per branch and the reconstructed shapes, with the input's columns and CRS;
for longitude and latitude data everything is computed in metres in a local projection of
each feature (:mod:`.crs`). geopandas, pyogrio, pyproj and rasterio are imported only when a
function needs them: ``pip install 'medial-denoise[geo]'``.
"""

from .frame import GeoResult, denoise_geodataframe

__all__ = ["GeoResult", "denoise_geodataframe"]

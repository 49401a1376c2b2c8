"""Lon/lat shapes come back valid: GIS tools refuse self-intersecting polygons in overlays.

A union of circles is valid in the local projection's metres, but its rings come within
rounding of themselves where circles meet; mapped back to longitude and latitude, many
Natural Earth lakes' shapes self-intersected by a few 1e-14 degrees (171 of the 412, found
with ``geopandas``' ``is_valid``). They were made valid again, moving the area by rounding;
since session 7 the cause (caps touching the outline only at a point) is gone and the repair
is a safety net.
"""

import json
import warnings

import numpy as np
import pytest
import shapely

from medial_denoise.cli import main

pyproj = pytest.importorskip("pyproj")
gpd = pytest.importorskip("geopandas")

#: Lakes whose shapes were invalid in lon/lat before the fix (the quickest of the 171).
NAMES = ("Malheur Lake", "Ozero Bustakh", "Ozero Tenis", "Big Trout Lake", "Mille Lacs Lake",
         "Bodensee", "Lake Kivu", "Lake Taupo")  # fmt: skip


@pytest.fixture(scope="module")
def lakes(lakes_path):
    frame = gpd.read_file(lakes_path)
    return frame[frame["name"].isin(NAMES)].reset_index(drop=True)


def raw_inverse(shape):
    """The denoised shape mapped back with the projection's inverse alone (no repair)."""
    import medial_denoise as md
    from medial_denoise.geo.localize import _projection, localize

    local = localize(shape)
    result = md.denoise(local.data)
    projection = _projection(local.georef.crs, tuple(local.georef.center))
    return projection.inverse(result.geometry)


def test_the_lakes_chosen_are_valid_even_without_the_repair(lakes, lakes_path):
    """They crossed themselves because stray caps touched the outline at a point (fixed in
    the reconstruction, session 7): now the projection's inverse alone keeps them valid."""
    from medial_denoise.io import read_inputs

    shapes = {s.properties.get("name"): s for s in read_inputs(lakes_path)}
    raw = [raw_inverse(shapes[name]) for name in lakes["name"]]
    assert len(raw) == len(NAMES)
    assert all(g.is_valid for g in raw)


@pytest.mark.parametrize("formats", ["geojson", "gpkg"])
def test_command_line_lon_lat_shapes_are_valid(lakes, tmp_path, formats):
    from click.testing import CliRunner

    src = tmp_path / "lakes.geojson"
    src.write_text(lakes.to_json())
    out = tmp_path / "out"
    run = CliRunner().invoke(main, ["denoise", str(src), "-o", str(out), "-f", formats, "-q"])
    assert run.exit_code == 0, run.output
    if formats == "geojson":
        shapes = gpd.read_file(out / "lakes.shapes.geojson")
        lines = gpd.read_file(out / "lakes.centerlines.geojson")
    else:
        shapes = gpd.read_file(out / "lakes.gpkg", layer="shapes")
        lines = gpd.read_file(out / "lakes.gpkg", layer="centerlines")
    assert len(shapes) == len(NAMES) and shapes.is_valid.all()
    assert set(shapes.geom_type) <= {"Polygon", "MultiPolygon"}
    assert len(lines) > 0 and lines.is_valid.all()


def test_geodataframe_shapes_are_valid_and_only_rounding_moved(lakes, lakes_path):
    from medial_denoise.geo.frame import denoise_geodataframe
    from medial_denoise.io import read_inputs

    result = denoise_geodataframe(lakes)
    assert result.shapes.is_valid.all()
    shapes = {s.properties.get("name"): s for s in read_inputs(lakes_path)}
    for name, repaired in zip(lakes["name"], result.shapes.geometry, strict=True):
        raw = raw_inverse(shapes[name])
        with warnings.catch_warnings():  # GEOS may warn on the invalid raw geometry
            warnings.simplefilter("ignore")
            moved = shapely.symmetric_difference(shapely.make_valid(raw), repaired).area
        assert moved <= 1e-9 * repaired.area, name
        assert np.isclose(repaired.area, shapely.make_valid(raw).area, rtol=1e-9)


def test_the_geojson_output_parses_as_valid_shapely_geometry(lakes, tmp_path):
    from click.testing import CliRunner

    src = tmp_path / "lakes.geojson"
    src.write_text(lakes.to_json())
    out = tmp_path / "out"
    run = CliRunner().invoke(main, ["denoise", str(src), "-o", str(out), "-f", "geojson", "-q"])
    assert run.exit_code == 0, run.output
    doc = json.loads((out / "lakes.shapes.geojson").read_text())
    geoms = [shapely.geometry.shape(f["geometry"]) for f in doc["features"]]
    assert len(geoms) == len(NAMES) and all(g.is_valid for g in geoms)

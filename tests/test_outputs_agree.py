"""Each output file, opened as its user opens it, against the result it was written from."""

import json

import numpy as np
import pytest
import shapely

import medial_denoise as md
from medial_denoise.io import InputShape, write_outputs


def annulus_mask(r_in, r_out):
    n = 2 * r_out + 20
    yy, xx = np.mgrid[:n, :n]
    d = np.hypot(yy - n / 2, xx - n / 2)
    return (d < r_out) & (d >= r_in)


def annulus_polygon(r_in, r_out):
    return shapely.Point(0, 0).buffer(r_out, 64).difference(shapely.Point(0, 0).buffer(r_in, 64))


RINGS = {
    "mask 30-40": lambda: InputShape("ring", annulus_mask(30, 40), "mask"),
    "mask 50-80": lambda: InputShape("ring", annulus_mask(50, 80), "mask"),
    "polygon 20-35": lambda: InputShape("ring", annulus_polygon(20, 35), "geometry"),
}


@pytest.mark.parametrize("case", sorted(RINGS))
def test_axis_geojson_widths_are_the_branch_tables(tmp_path, case):
    # A loop around a hole is a closed LineString whose first node is repeated at its end;
    # its width_mean counted that node twice, so joining STEM.axis.geojson to
    # STEM.branches.csv on `branch` gave another width than the CSV's.
    shape = RINGS[case]()
    res = md.denoise(shape.data)
    (path,) = write_outputs(res, shape, tmp_path, formats="geojson")
    lines = [
        f for f in json.loads(path.read_text())["features"] if f["properties"]["kind"] == "axis"
    ]
    table = res.branch_table()
    assert len(lines) == len(table) and "cycle" in set(table["type"])
    for f, (_, row) in zip(lines, table.iterrows(), strict=True):
        p = f["properties"]
        distinct = list(dict.fromkeys(p["nodes"]))  # a ring's first node once
        assert p["branch"] == row["branch"] and len(distinct) == row["nodes"]
        widths = 2 * res.radii[distinct]
        assert p["width_mean"] == pytest.approx(widths.mean(), rel=1e-12)
        assert p["width_mean"] == pytest.approx(row["width_mean"], rel=1e-12)
        assert (p["width_min"], p["width_max"]) == (row["width_min"], row["width_max"])

"""GeoTIFFs in longitude and latitude on the command line: computed in metres, like a lake.

A lon/lat raster's pixels are square in degrees but not on the ground (at 60° a pixel is
half as wide as it is tall), so its mask is outlined into lon/lat polygons and goes the
vector path (local projection, metres, results back in lon/lat). Projected GeoTIFFs and
``--planar`` keep the pixel path, byte for byte.
"""

import csv
import json

import numpy as np
import pytest
import shapely
from PIL import Image

pyproj = pytest.importorskip("pyproj")
rasterio = pytest.importorskip("rasterio")
gpd = pytest.importorskip("geopandas")

from rasterio.transform import Affine  # noqa: E402

from medial_denoise.geo import localize as localize_module  # noqa: E402
from test_cli import files, invoke  # noqa: E402

GEOD = pyproj.Geod(ellps="WGS84")
L, W = 10_000.0, 2_000.0  # the lake on the ground, metres
PIXEL = 50.0  # metres: a pixel's height (north-south) on the ground
PAD = 6  # background pixels around the lake


def metres_per_degree(lat):
    """Metres per degree of latitude and of longitude at `lat` (WGS 84, from pyproj)."""
    _, _, north = GEOD.inv(0.0, lat - 0.5, 0.0, lat + 0.5)
    _, _, east = GEOD.inv(0.0, lat, 1.0, lat)
    return north, east


def write_geotiff(path, mask, transform, crs="EPSG:4326"):
    h, w = mask.shape
    with rasterio.open(
        path, "w", driver="GTiff", width=w, height=h, count=1, dtype="uint8",
        crs=crs, transform=transform,
    ) as dst:  # fmt: skip
        dst.write(mask.astype(np.uint8), 1)
    return path


def lake_raster(lat, lon=10.0, *, ground_square=False):
    """A mask of the L x W lake (east-west) at `lat`.

    Pixels are square in degrees, PIXEL m tall (as the JRC rasters: at 60° half as wide),
    or with `ground_square` PIXEL m on the ground each way (twice as wide in degrees at 60°).
    Returns the mask, its affine, and the lake's footprint in lon/lat (its pixels' outline).
    """
    north, east = metres_per_degree(lat)
    dy = PIXEL / north
    dx = PIXEL / east if ground_square else dy
    nx, ny = round(L / (dx * east)), round(W / PIXEL)
    mask = np.zeros((ny + 2 * PAD, nx + 2 * PAD), dtype=bool)
    mask[PAD:-PAD, PAD:-PAD] = True
    x0 = lon - (nx / 2 + PAD) * dx
    y0 = lat + (ny / 2 + PAD) * dy
    footprint = shapely.box(
        x0 + PAD * dx, y0 - (PAD + ny) * dy, x0 + (PAD + nx) * dx, y0 - PAD * dy
    )
    return mask, Affine(dx, 0.0, x0, 0.0, -dy, y0), footprint


def ground_size(footprint):
    """Length (east-west, along its middle) and width (north-south) of a lon/lat box, m."""
    xmin, ymin, xmax, ymax = footprint.bounds
    mid = (ymin + ymax) / 2
    _, _, length = GEOD.inv(xmin, mid, xmax, mid)
    _, _, width = GEOD.inv((xmin + xmax) / 2, ymin, (xmin + xmax) / 2, ymax)
    return length, width


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main_branch(rows, key="width_mean_m"):
    """The widest branch of a branch table (the lake's middle, between the two junctions)."""
    return max(rows, key=lambda r: float(r[key]))


# --- the measures are metres on the ground, at any latitude -------------------------------


@pytest.mark.parametrize(
    ("lat", "ground_square"), [(0.0, False), (60.0, False), (-45.0, False), (60.0, True)]
)
def test_lake_width_and_length_are_metres_on_the_ground(tmp_path, lat, ground_square):
    mask, transform, footprint = lake_raster(lat, ground_square=ground_square)
    path = write_geotiff(tmp_path / "lake.tif", mask, transform)
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "geojson,branches,gpkg,axis", "-t", "1%")
    assert res.exit_code == 0, res.stderr
    length, width = ground_size(footprint)  # the pixels' extent: L x W within a pixel
    assert length == pytest.approx(L, abs=PIXEL) and width == pytest.approx(W, abs=PIXEL)
    middle = main_branch(read_csv(out / "lake.branches.csv"))
    # The middle branch spans the lake less its two caps (half a width each), as wide as
    # the lake, within a couple of pixels; the pixel's width is half its height at 60°.
    assert float(middle["width_mean_m"]) == pytest.approx(width, abs=2 * PIXEL)
    assert float(middle["length_m"]) == pytest.approx(length - width, abs=2 * PIXEL)
    # Per vertex along it (the GeoJSON's radius_m): the median width too.
    doc = json.loads((out / "lake.axis.geojson").read_text())
    assert doc["coordinate_system"] == "map" and "local_projection" in doc
    lines = [f for f in doc["features"] if f["properties"].get("kind") != "shape"]
    widest = max(lines, key=lambda f: f["properties"]["width_mean_m"])
    radii = [r for r in widest["properties"]["radius_m"] if r is not None]
    assert 2 * np.median(radii) == pytest.approx(width, abs=2 * PIXEL)
    # Geometry is back in lon/lat, on the lake.
    geom = shapely.geometry.shape(widest["geometry"])
    assert geom.within(footprint.buffer(1e-9))
    assert geom.length == pytest.approx((length - width) / metres_per_degree(lat)[1], rel=0.02)
    table = gpd.read_file(out / "lake.gpkg", layer="centerlines")
    assert table.crs.to_epsg() == 4326 and "width_mean_m" in table
    axis = json.loads((out / "lake.axis.json").read_text())
    assert axis["local_projection"]["crs"] == "EPSG:4326"
    assert axis["local_projection"]["center"][1] == pytest.approx(lat, abs=0.01)


def test_the_pixel_grid_at_60_degrees_would_be_wrong(tmp_path):
    """The reason for all this: --planar measures pixels, which are 2:1 on the ground."""
    mask, transform, footprint = lake_raster(60.0)
    path = write_geotiff(tmp_path / "lake.tif", mask, transform)
    out = tmp_path / "out"
    assert (
        invoke("denoise", path, "-o", out, "-f", "branches", "--planar", "-t", "1%").exit_code == 0
    )
    middle = main_branch(read_csv(out / "lake.branches.csv"), "width_mean")
    length, width = ground_size(footprint)
    # In pixels: 40 tall, 400 wide; the axis length over the width is 9, not 4 (8 km / 2 km).
    ratio = float(middle["length"]) / float(middle["width_mean"])
    assert ratio == pytest.approx(
        (mask.shape[1] - 2 * PAD) / (mask.shape[0] - 2 * PAD) - 1, rel=0.05
    )
    assert ratio > 1.8 * (length - width) / width


@pytest.mark.parametrize("lat", [0.0, 60.0])
def test_same_widths_as_the_lake_as_a_geojson_polygon(tmp_path, lat):
    mask, transform, footprint = lake_raster(lat)
    tif = write_geotiff(tmp_path / "lake.tif", mask, transform)
    vec = tmp_path / "vec.geojson"
    feature = {
        "type": "Feature",
        "properties": {},
        "geometry": shapely.geometry.mapping(footprint),
    }
    vec.write_text(json.dumps({"type": "FeatureCollection", "features": [feature]}))
    out = tmp_path / "out"
    for path in (tif, vec):
        res = invoke("denoise", path, "-o", out, "-f", "branches", "-t", "1%", "--split")
        assert res.exit_code == 0, res.stderr
    raster = main_branch(read_csv(out / "lake.branches.csv"))
    vector = main_branch(read_csv(out / "vec.0.branches.csv"))
    # The raster's outline cuts the corners of the pixel staircase by half a pixel.
    for key in ("width_mean_m", "width_min_m", "width_max_m"):
        assert float(raster[key]) == pytest.approx(float(vector[key]), abs=PIXEL), key
    assert float(raster["length_m"]) == pytest.approx(float(vector["length_m"]), abs=2 * PIXEL)


def test_several_objects_and_holes_and_connectivity(tmp_path):
    # A ring lake (one hole) and two squares touching at a corner, at 60° north.
    d = 0.001
    mask = np.zeros((60, 120), dtype=bool)
    mask[5:55, 5:55] = True
    mask[20:40, 20:40] = False  # the hole
    mask[10:30, 70:90] = True
    mask[30:50, 90:110] = True  # touches the previous square at one corner only
    path = write_geotiff(tmp_path / "w.tif", mask, Affine(d, 0, 10.0, 0, -d, 60.0))
    counts = {}
    for connectivity in ("1", "2"):
        out = tmp_path / connectivity
        res = invoke("denoise", path, "-o", out, "-f", "axis,branches", "-t", "0.5%",
                     "--connectivity", connectivity)  # fmt: skip
        assert res.exit_code == 0, res.stderr
        axis = json.loads((out / "w.axis.json").read_text())
        assert axis["coordinates"] == "geometry" and "local_projection" in axis
        counts[connectivity] = len(axis["objects"])
        types = [r["type"] for r in read_csv(out / "w.branches.csv")]
        assert "cycle" in types or "junction-junction" in types  # the hole is kept
    assert counts == {"1": 3, "2": 2}


# --- what stays as it was: projected GeoTIFFs, --planar -----------------------------------

FORMATS = "mask,axis,geojson,svg,figure,branches,skeleton,gpkg"


def disabled(monkeypatch):
    """Turn the lon/lat GeoTIFF path off: every GeoTIFF takes the pixel path, as before."""
    monkeypatch.setattr(localize_module, "_is_raster", lambda shape: False)


@pytest.mark.parametrize(
    ("crs", "planar"), [("EPSG:32633", False), ("EPSG:3857", False), ("EPSG:4326", True)]
)
def test_pixel_path_is_unchanged(tmp_path, monkeypatch, crs, planar):
    rng = np.random.default_rng(5)
    mask = np.zeros((50, 90), dtype=bool)
    mask[8:42, 6:84] = True
    mask[rng.integers(0, 50, 40), rng.integers(0, 90, 40)] ^= True  # noise
    size, origin = (10.0, (500000.0, 5600000.0)) if crs != "EPSG:4326" else (1e-4, (10.0, 60.0))
    transform = Affine(size, 0, origin[0], 0, -size, origin[1])
    path = write_geotiff(tmp_path / "w.tif", mask, transform, crs=crs)
    extra = ["--planar"] if planar else []
    now, before = tmp_path / "now", tmp_path / "before"
    assert invoke("denoise", path, "-o", now, "-f", FORMATS, *extra).exit_code == 0
    with monkeypatch.context() as m:
        disabled(m)
        assert invoke("denoise", path, "-o", before, "-f", FORMATS, *extra).exit_code == 0
    assert files(now) == files(before) and len(files(now)) == 8
    for name in files(now):
        assert (now / name).read_bytes() == (before / name).read_bytes(), name
    # The drawings on the pixel grid are those of the same mask as a plain image.
    Image.fromarray(mask.astype(np.uint8) * 255).save(tmp_path / "w.png")
    plain = tmp_path / "plain"
    assert invoke("denoise", tmp_path / "w.png", "-o", plain, "-f", FORMATS).exit_code == 0
    for fmt in ("mask.png", "skeleton.png", "svg", "figure.png"):
        assert (now / f"w.{fmt}").read_bytes() == (plain / f"w.{fmt}").read_bytes(), fmt
    axis = json.loads((now / "w.axis.json").read_text())
    assert axis["coordinates"] == "image" and "local_projection" not in axis


def test_pixels_not_square_in_degrees_need_metres(tmp_path):
    """1 x 2 degree-pixels (50 m x 50 m at 60°) have no single unit in degrees: --planar fails."""
    mask, transform, _ = lake_raster(60.0, ground_square=True)
    path = write_geotiff(tmp_path / "lake.tif", mask, transform)
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "axis,geojson", "--planar")
    assert res.exit_code == 1 and res.stderr.count("\n") == 1
    assert str(path) in res.stderr and "not square" in res.stderr and "--planar" in res.stderr
    assert files(out) == []
    # A projected raster with such pixels still fails as it did, metres or not.
    utm = write_geotiff(tmp_path / "utm.tif", mask, Affine(20, 0, 5e5, 0, -10, 6e6), "EPSG:32633")
    res = invoke("denoise", utm, "-o", out, "-f", "axis")
    assert res.exit_code == 1 and res.stderr.count("\n") == 1
    assert "not square and axis-aligned" in res.stderr and str(utm) in res.stderr
    assert files(out) == []


def test_rotated_lonlat_grid_is_computed_in_metres(tmp_path):
    """Any affine of a lon/lat raster goes through the outline: a grid turned by 30°."""
    d = PIXEL / metres_per_degree(0.0)[0]
    mask = np.zeros((40 + 2 * PAD, 200 + 2 * PAD), dtype=bool)
    mask[PAD:-PAD, PAD:-PAD] = True  # 200 x 40 pixels: 10 km x 2 km
    c, s = np.cos(np.radians(30)), np.sin(np.radians(30))
    transform = Affine(d * c, d * s, 10.0, d * s, -d * c, 0.1)
    path = write_geotiff(tmp_path / "rot.tif", mask, transform)
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "branches", "-t", "1%")
    assert res.exit_code == 0, res.stderr
    middle = main_branch(read_csv(out / "rot.branches.csv"))
    # Metres per degree differ by 0.7 % east and north at the equator: within a pixel.
    assert float(middle["width_mean_m"]) == pytest.approx(W, abs=2 * PIXEL)
    assert float(middle["length_m"]) == pytest.approx(L - W, abs=2 * PIXEL)


def test_lonlat_path_differs_from_the_pixel_path(tmp_path, monkeypatch):
    """The comparison above can fail: for a lon/lat GeoTIFF the two runs differ."""
    mask, transform, _ = lake_raster(60.0)
    path = write_geotiff(tmp_path / "lake.tif", mask, transform)
    now, before = tmp_path / "now", tmp_path / "before"
    assert invoke("denoise", path, "-o", now, "-f", "axis,branches").exit_code == 0
    with monkeypatch.context() as m:
        disabled(m)
        assert invoke("denoise", path, "-o", before, "-f", "axis,branches").exit_code == 0
    assert "length_m" in read_csv(now / "lake.branches.csv")[0]
    assert "length" in read_csv(before / "lake.branches.csv")[0]


# --- mask and skeleton on the GeoTIFF's own pixel grid ------------------------------------


def ground_shape(lat, kind, lon=10.0, *, size=(80, 160)):
    """A clean rectangle or disc drawn on the ground at `lat`, on a grid of degree-square pixels.

    Pixels are PIXEL m tall; at 60° they are half as wide on the ground, so the disc is
    twice as wide as tall in pixels. Returns the mask and its affine.
    """
    north, east = metres_per_degree(lat)
    d = PIXEL / north
    h, w = size
    cols, rows = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    x, y = (cols - w / 2) * d * east, (h / 2 - rows) * d * north  # metres from the middle
    if kind == "rect":
        mask = (np.abs(x) < 3000) & (np.abs(y) < 1200)
    else:
        mask = np.hypot(x, y) < 1500
    return mask, Affine(d, 0.0, lon - w / 2 * d, 0.0, -d, lat + h / 2 * d)


def iou(a, b):
    return (a & b).sum() / (a | b).sum()


def near_boundary(mask):
    """Pixels at most one pixel (8-neighbourhood) from the boundary of `mask`."""
    from scipy import ndimage

    box = np.ones((3, 3), dtype=bool)
    return ndimage.binary_dilation(mask, box) & ~ndimage.binary_erosion(mask, box)


def read_png(path):
    with Image.open(path) as im:
        return np.asarray(im) > 0


def run_drawings(tmp_path, mask, transform, *extra, name="x"):
    path = write_geotiff(tmp_path / f"{name}.tif", mask, transform)
    out = tmp_path / ("planar" if "--planar" in extra else "metres")
    res = invoke("denoise", path, "-o", out, "-f", "mask,axis,skeleton", *extra)
    assert res.exit_code == 0, res.stderr
    axis = json.loads((out / f"{name}.axis.json").read_text())
    return read_png(out / f"{name}.mask.png"), read_png(out / f"{name}.skeleton.png"), axis


@pytest.mark.parametrize("kind", ["rect", "disc"])
@pytest.mark.parametrize("lat", [0.0, 60.0])
def test_mask_is_on_the_geotiff_grid(tmp_path, lat, kind):
    mask, transform = ground_shape(lat, kind)
    drawn, skel, axis = run_drawings(tmp_path, mask, transform)
    assert drawn.shape == skel.shape == mask.shape
    grid = axis["raster_transform"]
    assert grid == {
        "shape": list(mask.shape),
        "affine": list(transform)[:6],
        "crs": "EPSG:4326",
        "center": axis["local_projection"]["center"],
    }
    # Pixel for pixel the input: only pixels on its boundary may differ (the denoised
    # outline goes through the boundary pixels' edge midpoints, then is rasterised back by
    # pixel centres), and about as many as on the pixel path (--planar). The 0.02 is not
    # the mapping's error (test_vertex_mapping_is_exact_on_the_pixels: none) but the
    # denoising's in metres: the disc at 60° is one circle on the ground and an ellipse of
    # many circles on the 2:1 pixels (measured IoU 0.980 against 0.989 with --planar;
    # 0.972 and 0.972 at the equator; 1 for the rectangles).
    planar, _, _ = run_drawings(tmp_path, mask, transform, "--planar")
    assert not ((drawn ^ mask) & ~near_boundary(mask)).any()
    assert iou(drawn, mask) >= iou(planar, mask) - 0.02
    assert iou(drawn, mask) >= (0.999 if kind == "rect" else 0.97)


@pytest.mark.parametrize("case", ["rect-0", "disc-60", "lake-60", "antimeridian", "rotated"])
def test_vertex_mapping_is_exact_on_the_pixels(case):
    """Mapping the shape's vertices to pixels and joining them straight there gives the
    pixels whose centres, projected to metres one by one, are inside the shape."""
    import medial_denoise as md
    from medial_denoise.io import InputShape
    from medial_denoise.io.georef import Georef
    from medial_denoise.io.outputs import _grid
    from medial_denoise.io.raster import rasterize_geometry

    if case == "rect-0":
        mask, transform = ground_shape(0.0, "rect")
    elif case == "disc-60":
        mask, transform = ground_shape(60.0, "disc")
    elif case == "lake-60":
        mask, transform, _ = lake_raster(60.0)
    elif case == "antimeridian":
        mask, transform, _ = lake_raster(10.0, lon=180.0)
    else:
        d = 0.0005
        mask, _ = several_objects()
        c, s = np.cos(np.radians(20)), np.sin(np.radians(20))
        transform = Affine(d * c, d * s, 10.0, d * s, -d * c, 45.0)
    tif = InputShape("x", mask, "mask", reader="geotiff",
                     georef=Georef("EPSG:4326", tuple(transform)[:6], square=False))  # fmt: skip
    local = localize_module.localize(tif)
    res = md.denoise(local.data)
    grid = _grid(res, local)
    fast = rasterize_geometry(res.geometry, grid)
    h, w = mask.shape
    cols, rows = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    a, b, c, d, e, f = tuple(transform)[:6]
    lon, lat = (a * cols + b * rows + c).ravel(), (d * cols + e * rows + f).ravel()
    proj = localize_module._projection("EPSG:4326", tuple(local.georef.center))
    forward = proj.forward(shapely.points(lon, lat))
    exact = shapely.contains(res.geometry, forward).reshape(h, w)
    assert fast.any() and np.array_equal(fast, exact)


@pytest.mark.parametrize("case", ["rotated", "antimeridian", "ground-square", "south-up"])
def test_mask_is_on_any_lonlat_grid(tmp_path, case):
    """The inverse of the whole affine, longitudes past 180°, rows running north."""
    if case == "rotated":  # the 200 x 40 px lake on a grid turned by 30°
        d = PIXEL / metres_per_degree(0.0)[0]
        mask = np.zeros((40 + 2 * PAD, 200 + 2 * PAD), dtype=bool)
        mask[PAD:-PAD, PAD:-PAD] = True
        c, s = np.cos(np.radians(30)), np.sin(np.radians(30))
        transform = Affine(d * c, d * s, 10.0, d * s, -d * c, 0.1)
    elif case == "antimeridian":  # columns run on past 180°
        mask, transform, _ = lake_raster(10.0, lon=180.0)
    elif case == "ground-square":  # pixels 2:1 in degrees at 60°
        mask, transform, _ = lake_raster(60.0, ground_square=True)
    else:  # row 0 at the southern edge: affine e > 0, still drawn y up in metres
        mask, transform = ground_shape(45.0, "disc")
        transform = transform @ Affine.translation(0, mask.shape[0]) @ Affine.scale(1, -1)
        mask = mask[::-1]
    drawn, skel, axis = run_drawings(tmp_path, mask, transform)
    assert drawn.shape == skel.shape == mask.shape
    assert axis["raster_transform"]["affine"] == list(transform)[:6]
    assert not ((drawn ^ mask) & ~near_boundary(mask)).any()
    assert iou(drawn, mask) >= 0.97
    assert not (skel & ~drawn).any()


def several_objects():
    """A ring lake (one hole), a square, and a C around a bay (no hole), at 60° north."""
    mask = np.zeros((70, 140), dtype=bool)
    mask[5:55, 5:55] = True
    mask[20:40, 20:40] = False  # the hole
    mask[10:30, 70:90] = True
    mask[35:65, 100:135] = True
    mask[42:58, 100:125] = False  # a bay open to the west
    return mask, Affine(0.001, 0, 10.0, 0, -0.001, 60.0)


@pytest.mark.parametrize("case", ["lake", "disc-60", "several"])
def test_skeleton_on_the_geotiff_grid_is_thin_connected_with_the_axis_topology(tmp_path, case):
    from skimage.measure import euler_number, label
    from skimage.morphology import skeletonize

    if case == "lake":
        mask, transform, _ = lake_raster(60.0)
    elif case == "disc-60":
        mask, transform = ground_shape(60.0, "disc")
    else:
        mask, transform = several_objects()
    drawn, skel, axis = run_drawings(tmp_path, mask, transform)
    assert skel.shape == mask.shape and skel.any()
    assert not (skel & ~drawn).any()  # inside the mask
    assert np.array_equal(skeletonize(skel.copy()), skel)  # one pixel wide
    components = label(skel, connectivity=2).max()
    assert components == len(axis["objects"]) == label(mask, connectivity=2).max()
    holes = components - euler_number(skel, connectivity=2)
    assert holes == len(axis["cycle_edges"]) == (1 if case == "several" else 0)


# --- batch, no pyproj ---------------------------------------------------------------------


def test_batch_writes_the_bytes_of_denoise(tmp_path):
    mask, transform, _ = lake_raster(60.0)
    mask[PAD + 5 : PAD + 9, PAD + 50 : PAD + 54] = False  # a hole, and with
    mask[PAD + 20, PAD + 100] = False  # connectivity 1 a pixel that splits nothing
    path = write_geotiff(tmp_path / "lake.tif", mask, transform)
    fmt = "axis,geojson,branches,gpkg,mask,skeleton"
    for connectivity in ("1", "2"):
        a, b = tmp_path / f"a{connectivity}", tmp_path / f"b{connectivity}"
        opts = ("-f", fmt, "--connectivity", connectivity)
        assert invoke("denoise", path, "-o", a, *opts).exit_code == 0
        res = invoke("batch", path, "-o", b, "-j", "1", *opts)
        assert res.exit_code == 0, res.stderr
        assert files(a) and set(files(a)) <= set(files(b))
        for name in files(a):
            assert (a / name).read_bytes() == (b / name).read_bytes(), name
    assert "length_m" in read_csv(tmp_path / "b2" / "lake.branches.csv")[0]
    for name in ("lake.mask.png", "lake.skeleton.png"):  # on the GeoTIFF's grid, as denoise
        assert read_png(tmp_path / "b2" / name).shape == mask.shape


def test_batch_reruns_a_lonlat_geotiff_with_planar(tmp_path):
    mask, transform, _ = lake_raster(60.0)
    ll = write_geotiff(tmp_path / "ll.tif", mask, transform)
    utm = write_geotiff(tmp_path / "utm.tif", mask, Affine(10, 0, 5e5, 0, -10, 6e6), "EPSG:32633")
    out = tmp_path / "out"
    assert invoke("batch", ll, utm, "-o", out, "-j", "1", "-f", "branches").exit_code == 0
    res = invoke("batch", ll, utm, "-o", out, "-j", "1", "-f", "branches", "--planar")
    assert res.exit_code == 0, res.stderr
    assert "1 ok, 1 skipped" in res.stdout  # the lon/lat one is redone, in degrees
    assert "length" in read_csv(out / "ll.branches.csv")[0]


@pytest.mark.parametrize("command", ["denoise", "batch"])
def test_without_pyproj_fails_in_one_line_naming_the_fix(tmp_path, monkeypatch, command):
    from test_cli_lonlat import check_fails_without_pyproj

    mask, transform, _ = lake_raster(60.0)
    path = write_geotiff(tmp_path / "lake.tif", mask, transform)
    check_fails_without_pyproj(command, path, tmp_path / "out", monkeypatch)
    doc = json.loads((tmp_path / "out" / "lake.axis.json").read_text())
    assert doc["coordinates"] == "image"


# --- the outline is as noisy as the pixel path's boundary, no more ------------------------


@pytest.mark.parametrize(
    "name", ["star", "pencil", "leaf", "animal", "rectangle", "holes", "neck"]
)
@pytest.mark.parametrize("noisy", [False, True])
def test_outline_gives_the_branches_of_the_pixel_path(name, noisy):
    import medial_denoise as md
    from medial_denoise.io import InputShape
    from medial_denoise.io.georef import Georef
    from medial_denoise.synthetic import make_synthetic

    s = make_synthetic(name, resolution=256, rng=3)
    mask = s.noisy_mask if noisy else s.clean_mask
    d = PIXEL / metres_per_degree(0.0)[0]  # at the equator pixels are square within 0.7 %
    tif = InputShape("x", mask, "mask", reader="geotiff",
                     georef=Georef("EPSG:4326", (d, 0.0, 10.0, 0.0, -d, 0.05)))  # fmt: skip
    local = localize_module.localize(tif)
    assert local.kind == "geometry" and local.georef.local

    def branch_types(result):
        return sorted(result.branch_table()["type"])

    pixels, metres = md.denoise(mask), md.denoise(local.data)
    assert branch_types(metres) == branch_types(pixels)
    assert metres.axis.boundary.polygons[0].area == pytest.approx(
        pixels.axis.boundary.polygons[0].area * PIXEL**2, rel=0.02
    )


def test_raster_across_the_antimeridian_is_one_lake_cut_there(tmp_path):
    mask, transform, footprint = lake_raster(10.0, lon=180.0)  # columns run on past 180°
    path = write_geotiff(tmp_path / "am.tif", mask, transform)
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "geojson,branches", "-t", "1%")
    assert res.exit_code == 0, res.stderr
    length, width = ground_size(footprint)
    middle = main_branch(read_csv(out / "am.branches.csv"))
    assert float(middle["width_mean_m"]) == pytest.approx(width, abs=2 * PIXEL)
    assert float(middle["length_m"]) == pytest.approx(length - width, abs=2 * PIXEL)
    doc = json.loads((out / "am.axis.geojson").read_text())
    geoms = [shapely.geometry.shape(f["geometry"]) for f in doc["features"]]
    assert all(-180 <= g.bounds[0] and g.bounds[2] <= 180 for g in geoms)
    widest = max(doc["features"][:-1], key=lambda f: f["properties"]["width_mean_m"])
    assert widest["geometry"]["type"] == "MultiLineString"  # cut at 180°
    assert doc["features"][-1]["geometry"]["type"] == "MultiPolygon"


@pytest.mark.parametrize("pass_grid", [True, False])
def test_axis_json_round_trip_gives_the_same_bytes(tmp_path, pass_grid):
    """Reloaded, the result is drawn on the GeoTIFF's grid again, passed its grid or not."""
    from medial_denoise.io import read_axis_json, write_outputs

    mask, transform, _ = lake_raster(60.0)
    path = write_geotiff(tmp_path / "lake.tif", mask, transform)
    out, again = tmp_path / "out", tmp_path / "again"
    fmt = "axis,geojson,mask,skeleton"
    assert invoke("denoise", path, "-o", out, "-f", fmt).exit_code == 0
    saved = read_axis_json(out / "lake.axis.json")
    assert saved.shape.georef.pixel_grid == (mask.shape, tuple(transform)[:6])
    grid = saved.raster_transform if pass_grid else None
    write_outputs(saved.result, saved.shape, again, formats=fmt, raster_transform=grid)
    for name in ("lake.axis.json", "lake.axis.geojson", "lake.mask.png", "lake.skeleton.png"):
        assert (again / name).read_bytes() == (out / name).read_bytes(), name
    assert read_png(again / "lake.mask.png").shape == mask.shape


def test_axis_json_with_a_malformed_geotiff_grid_fails_in_one_line(tmp_path):
    from medial_denoise.errors import ReadError
    from medial_denoise.io import read_axis_json

    mask, transform, _ = lake_raster(60.0)
    path = write_geotiff(tmp_path / "lake.tif", mask, transform)
    assert invoke("denoise", path, "-o", tmp_path, "-f", "axis").exit_code == 0
    doc = json.loads((tmp_path / "lake.axis.json").read_text())
    doc["raster_transform"]["affine"] = [1.0, 0.0]
    bad = tmp_path / "bad.axis.json"
    bad.write_text(json.dumps(doc))
    with pytest.raises(ReadError, match="raster_transform") as info:
        read_axis_json(bad)
    assert str(bad) in str(info.value) and "\n" not in str(info.value)

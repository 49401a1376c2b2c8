"""The command line on longitude and latitude: metres per feature, units named, --planar."""

import csv
import json
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely

pyproj = pytest.importorskip("pyproj")

from medial_denoise.io import read_axis_json, write_outputs  # noqa: E402
from test_cli import files, invoke  # noqa: E402

L, W = 2000.0, 200.0  # a strip of L x W metres: its axis is L - W long, W wide


def strip_lonlat(lon0, lat0):
    """The L x W strip centred on (lon0, lat0), drawn in metres and projected to lon/lat.

    Longitudes are those PROJ gives, in [-180, 180]: a strip on the antimeridian has a
    ring that jumps from about 180 to about -180.
    """
    local = shapely.segmentize(shapely.box(-L / 2, -W / 2, L / 2, W / 2), 10.0)
    to_lonlat = pyproj.Transformer.from_crs(
        pyproj.CRS.from_proj4(f"+proj=aeqd +lon_0={lon0} +lat_0={lat0} +datum=WGS84"),
        "EPSG:4326",
        always_xy=True,
    )
    return shapely.transform(local, lambda xy: np.column_stack(to_lonlat.transform(*xy.T)))


def split_at_antimeridian(ring_polygon):
    """The RFC 7946 form of a polygon with a jump: two parts, one on each side of 180."""
    xy = shapely.get_coordinates(ring_polygon)
    xy[:, 0] = np.where(xy[:, 0] < 0, xy[:, 0] + 360, xy[:, 0])
    whole = shapely.Polygon(xy)
    east = shapely.intersection(whole, shapely.box(0, -90, 180, 90))
    west = shapely.affinity.translate(
        shapely.intersection(whole, shapely.box(180, -90, 360, 90)), -360
    )
    return shapely.MultiPolygon([east, west])


def write_collection(path, geometries, **extra):
    features = [
        {
            "type": "Feature",
            "id": f"f{i}",
            "properties": {"name": f"n{i}"},
            "geometry": shapely.geometry.mapping(g),
        }
        for i, g in enumerate(geometries)
    ]
    doc = {"type": "FeatureCollection", **extra, "features": features}
    path.write_text(json.dumps(doc))
    return path


def middle_rows(rows, width_key):
    return [r for r in rows if float(r[width_key]) > 0.9 * W]


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


# --- metres per feature -------------------------------------------------------------------


@pytest.mark.parametrize(("lon0", "lat0"), [(10.0, 50.0), (-70.0, -33.0), (25.0, 68.0)])
def test_lonlat_strip_has_its_length_and_width_in_metres(tmp_path, lon0, lat0):
    path = write_collection(tmp_path / "s.geojson", [strip_lonlat(lon0, lat0)])
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "axis,geojson,branches", "-t", "1%")
    assert res.exit_code == 0, res.stderr
    rows = read_csv(out / "s.f0.branches.csv")
    assert "length_m" in rows[0] and "length" not in rows[0]
    mid = middle_rows(rows, "width_mean_m")
    assert sum(float(r["length_m"]) for r in mid) == pytest.approx(L - W, rel=0.01)
    assert all(float(r["width_mean_m"]) == pytest.approx(W, rel=0.01) for r in mid)
    axis = json.loads((out / "s.f0.axis.json").read_text())
    member = axis["local_projection"]
    assert member["unit"] == "m" and member["crs"] == "OGC:CRS84"
    assert member["center"] == pytest.approx([lon0, lat0], abs=1e-6)
    assert axis["objects"][0]["area"] == pytest.approx(L * W, rel=0.01)
    # the GeoJSON collections: lon/lat geometry on the input, metre columns
    lines = json.loads((out / "s.centerlines.geojson").read_text())
    shapes = json.loads((out / "s.shapes.geojson").read_text())
    assert "crs" not in lines and lines["coordinate_system"] == "map"
    outline = strip_lonlat(lon0, lat0).buffer(1e-6)
    for f in lines["features"]:
        assert shapely.geometry.shape(f["geometry"]).within(outline)
        assert "length_m" in f["properties"] and "length_deg" not in f["properties"]
    assert shapes["features"][0]["properties"]["area_m2"] == pytest.approx(L * W, rel=0.01)


def test_axis_geojson_per_feature_names_its_units(tmp_path):
    path = write_collection(tmp_path / "s.geojson", [strip_lonlat(10.0, 50.0)])
    out = tmp_path / "out"
    assert invoke("denoise", path, "-o", out, "-f", "geojson", "--split").exit_code == 0
    doc = json.loads((out / "s.f0.axis.geojson").read_text())
    assert doc["coordinate_system"] == "map" and "metres" in doc["coordinate_note"]
    assert doc["local_projection"]["unit"] == "m"
    axes = [f for f in doc["features"] if f["properties"]["kind"] == "axis"]
    (shape,) = [f for f in doc["features"] if f["properties"]["kind"] == "shape"]
    assert {"radius_m", "width_mean_m", "width_min_m", "width_max_m"} <= set(axes[0]["properties"])
    assert not {"radius", "width_mean", "area"} & set(axes[0]["properties"])
    assert shape["properties"]["area_m2"] == pytest.approx(L * W, rel=0.01)
    assert max(max(f["properties"]["width_max_m"] for f in axes), 0) == pytest.approx(W, rel=0.02)
    xy = np.concatenate(
        [shapely.get_coordinates(shapely.geometry.shape(f["geometry"])) for f in axes]
    )
    assert np.abs(xy[:, 0] - 10.0).max() < 0.02 and np.abs(xy[:, 1] - 50.0).max() < 0.01


def test_absolute_threshold_and_spacing_are_in_metres(tmp_path):
    path = write_collection(tmp_path / "s.geojson", [strip_lonlat(10.0, 50.0)])
    out = tmp_path / "out"
    # 5 m spacing on a 4400 m outline of 10 m segments: 2 or 3 samples per segment (in
    # degrees, one: 440)
    args = ("denoise", path, "-o", out, "-f", "axis", "--spacing", "5", "-t", "1000")
    assert invoke(*args).exit_code == 0
    obj = json.loads((out / "s.f0.axis.json").read_text())["objects"][0]
    assert obj["spacing"] == 5.0 and obj["threshold_area"] == 1000.0
    loops = json.loads((out / "s.f0.axis.json").read_text())["boundary"]["loops"][0]
    assert 880 <= sum(len(r) for r in loops) <= 1320


@pytest.mark.parametrize(
    ("crs", "local"),
    [
        ("urn:ogc:def:crs:EPSG::3857", False),
        ("EPSG:32633", False),
        ("urn:ogc:def:crs:OGC:1.3:CRS84", True),
        ("EPSG:4258", True),  # ETRS89: geographic, known only to pyproj
    ],
)
def test_legacy_crs_member_decides(tmp_path, crs, local):
    geom = strip_lonlat(10.0, 50.0) if local else shapely.box(500000, 5e6, 502000, 5e6 + 200)
    member = {"type": "name", "properties": {"name": crs}}
    path = write_collection(tmp_path / "c.geojson", [geom], crs=member)
    out = tmp_path / "out"
    assert invoke("denoise", path, "-o", out, "-f", "axis,branches").exit_code == 0
    axis = json.loads((out / "c.f0.axis.json").read_text())
    assert axis["crs"] == member
    assert ("local_projection" in axis) is local
    header = (out / "c.f0.branches.csv").read_text().splitlines()[0].split(",")
    assert ("length_m" in header) is local and ("length" in header) is not local
    mid = middle_rows(read_csv(out / "c.f0.branches.csv"), header[8])  # width_mean
    assert sum(float(r[header[6]]) for r in mid) == pytest.approx(L - W, rel=0.02)


# --- bad coordinates, --planar, no pyproj -------------------------------------------------


def test_projected_coordinates_without_crs_member_fail_in_one_line(tmp_path):
    path = write_collection(tmp_path / "m.geojson", [shapely.box(500000, 5e6, 502000, 5e6 + 200)])
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "axis")
    assert res.exit_code == 1
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and str(path) in lines[0]
    assert "outside the longitude/latitude range" in lines[0] and "--planar" in lines[0]
    assert files(out) == []
    assert invoke("denoise", path, "-o", out, "-f", "axis", "--planar").exit_code == 0
    assert files(out) == ["m.f0.axis.json"]


def test_planar_gives_degrees(tmp_path):
    path = write_collection(tmp_path / "s.geojson", [strip_lonlat(10.0, 50.0)])
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "axis,branches,gpkg", "--planar")
    assert res.exit_code == 0, res.stderr
    axis = json.loads((out / "s.f0.axis.json").read_text())
    assert "local_projection" not in axis and axis["objects"][0]["area"] < 1e-3
    assert "length" in read_csv(out / "s.f0.branches.csv")[0]


def check_fails_without_pyproj(command, path, out, monkeypatch):
    """Without pyproj, a lon/lat `path` fails in one line naming it and the two ways out,
    writing no axis JSON; with ``--planar`` the same command then succeeds."""
    monkeypatch.setitem(sys.modules, "pyproj", None)  # import pyproj raises ImportError
    extra = ("-j", "1") if command == "batch" else ()
    res = invoke(command, path, "-o", out, "-f", "axis", *extra)
    assert res.exit_code == 1
    errors = [line for line in res.stderr.splitlines() if line]
    assert len(errors) == 1
    assert str(path) in errors[0] and "pyproj" in errors[0]
    assert "medial-denoise[geo]" in errors[0] and "--planar" in errors[0]
    assert [f for f in files(out) if f.endswith(".json")] == []
    res = invoke(command, path, "-o", out, "-f", "axis", "--planar", *extra)
    assert res.exit_code == 0, res.stderr


@pytest.mark.parametrize("command", ["denoise", "batch"])
def test_without_pyproj_lonlat_fails_in_one_line_naming_the_fix(tmp_path, monkeypatch, command):
    path = write_collection(tmp_path / "s.geojson", [strip_lonlat(10.0, 50.0)] * 2)
    check_fails_without_pyproj(command, path, tmp_path / "out", monkeypatch)
    assert "s.f0.axis.json" in files(tmp_path / "out")


def test_without_pyproj_images_and_wkt_still_work(tmp_path, monkeypatch):
    wkt = tmp_path / "sq.wkt"
    wkt.write_text("POLYGON ((0 0, 10 0, 10 10, 0 10, 0 0))")
    monkeypatch.setitem(sys.modules, "pyproj", None)
    out = tmp_path / "out"
    assert invoke("denoise", wkt, "-o", out, "-f", "axis").exit_code == 0


# --- batch, round trip --------------------------------------------------------------------


def test_batch_writes_the_bytes_of_denoise(tmp_path):
    path = write_collection(
        tmp_path / "s.geojson", [strip_lonlat(10.0, 50.0), strip_lonlat(179.99, 10.0)]
    )
    a, b = tmp_path / "a", tmp_path / "b"
    fmt = "axis,geojson,branches,gpkg"
    assert invoke("denoise", path, "-o", a, "-f", fmt, "--split").exit_code == 0
    assert invoke("batch", path, "-o", b, "-f", fmt, "-j", "1").exit_code == 0
    names = [n for n in files(a)]
    assert names and set(names) <= set(files(b))
    for n in names:
        assert (a / n).read_bytes() == (b / n).read_bytes(), n


def test_batch_hash_changes_with_planar_only_for_lonlat(tmp_path):
    from medial_denoise.batch import BatchOptions, collect_tasks

    ll = write_collection(tmp_path / "s.geojson", [strip_lonlat(10.0, 50.0)])
    wkt = tmp_path / "sq.wkt"
    wkt.write_text("POLYGON ((0 0, 10 0, 10 10, 0 10, 0 0))")
    t_ll, t_wkt = collect_tasks([str(ll), str(wkt)])
    metres, planar = BatchOptions("o"), BatchOptions("o", planar=True)
    assert metres.task_hash(t_ll) != planar.task_hash(t_ll)
    assert metres.task_hash(t_wkt) == planar.task_hash(t_wkt)


def test_lonlat_axis_json_round_trip_gives_the_same_bytes(tmp_path):
    path = write_collection(tmp_path / "s.geojson", [strip_lonlat(179.99, 10.0)])
    out = tmp_path / "out"
    assert invoke("denoise", path, "-o", out, "-f", "axis,geojson", "--split").exit_code == 0
    saved = read_axis_json(out / "s.f0.axis.json")
    again = tmp_path / "again"
    write_outputs(
        saved.result,
        saved.shape,
        again,
        formats="axis,geojson",
        raster_transform=saved.raster_transform,
    )
    for n in ("s.f0.axis.json", "s.f0.axis.geojson"):
        assert (again / n).read_bytes() == (out / n).read_bytes(), n


# --- antimeridian -------------------------------------------------------------------------


def _segments_lon_steps(geojson_geometry):
    geom = shapely.geometry.shape(geojson_geometry)
    steps = []
    for part in shapely.get_parts(geom):
        for ring in [part] if part.geom_type == "LineString" else shapely.get_rings(part):
            lon = shapely.get_coordinates(ring)[:, 0]
            steps.append(np.abs(np.diff(lon)).max(initial=0.0))
    return max(steps)


@pytest.mark.parametrize("form", ["split", "jump"])
def test_antimeridian_strip_is_one_lake_with_its_centreline(tmp_path, form):
    jump = strip_lonlat(180.0, 10.0)
    assert shapely.get_coordinates(jump)[:, 0].min() < -179  # the ring does jump
    geom = split_at_antimeridian(jump) if form == "split" else jump
    reference = strip_lonlat(0.0, 10.0)
    path = write_collection(tmp_path / "am.geojson", [geom, reference])
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "axis,geojson,branches", "-t", "1%")
    assert res.exit_code == 0, res.stderr
    axis = json.loads((out / "am.f0.axis.json").read_text())
    assert len(axis["objects"]) == 1  # one lake, not two halves
    assert abs(abs(axis["local_projection"]["center"][0]) - 180.0) < 1e-6
    rows = {k: read_csv(out / f"am.f{k}.branches.csv") for k in (0, 1)}
    mid = {k: middle_rows(r, "width_mean_m") for k, r in rows.items()}
    length = {k: sum(float(r["length_m"]) for r in m) for k, m in mid.items()}
    assert length[0] == pytest.approx(L - W, rel=0.01)
    assert length[0] == pytest.approx(length[1], rel=1e-3)  # as on the Greenwich meridian
    lines = json.loads((out / "am.centerlines.geojson").read_text())
    shapes = json.loads((out / "am.shapes.geojson").read_text())
    crossing = [f for f in lines["features"] if f["properties"]["feature"] == "am.f0"]
    for f in crossing + [shapes["features"][0]]:
        xy = shapely.get_coordinates(shapely.geometry.shape(f["geometry"]))
        assert (np.abs(xy[:, 0]) <= 180.0).all()
        assert _segments_lon_steps(f["geometry"]) < 0.05  # no line round the globe
    kinds = {f["geometry"]["type"] for f in crossing}
    assert "MultiLineString" in kinds  # the middle branch is cut at 180
    assert shapes["features"][0]["geometry"]["type"] == "MultiPolygon"
    lons = shapely.get_coordinates(shapely.geometry.shape(shapes["features"][0]["geometry"]))
    assert lons[:, 0].max() == pytest.approx(180.0) and lons[:, 0].min() == pytest.approx(-180.0)


def test_ring_round_a_pole_fails_in_one_line(tmp_path):
    lon = np.linspace(-180, 180, 73)
    ring = np.column_stack([lon, np.full_like(lon, 80.0)])
    cap = shapely.Polygon(np.vstack([ring, [[180, 90], [-180, 90]]]))  # the polar cap
    good = strip_lonlat(10.0, 50.0)
    path = write_collection(tmp_path / "p.geojson", [cap, good])
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "axis")
    assert res.exit_code == 1
    errors = res.stderr.splitlines()
    assert len(errors) == 1 and "[p.f0]" in errors[0] and "pole" in errors[0]
    assert files(out) == ["p.f1.axis.json"]


def test_repair_warning_is_in_degrees(tmp_path):
    bowtie = shapely.Polygon([(10, 50), (10.01, 50.01), (10.01, 50), (10, 50.01), (10, 50)])
    path = write_collection(tmp_path / "b.geojson", [bowtie])
    res = invoke("denoise", path, "-o", tmp_path / "out", "-f", "axis")
    assert res.exit_code == 0
    (line,) = res.stderr.splitlines()
    assert "Self-intersection[10.005 50.005]" in line and "make_valid" in line


def test_lonlat_outputs_are_deterministic(tmp_path):
    path = write_collection(tmp_path / "s.geojson", [strip_lonlat(179.99, -40.0)])
    a, b = tmp_path / "a", tmp_path / "b"
    for d in (a, b):
        assert invoke("denoise", path, "-o", d, "-f", "all").exit_code == 0
    for n in files(a):
        assert Path(a / n).read_bytes() == Path(b / n).read_bytes(), n


# --- the viewer reads lon/lat as denoise computes it ----------------------------------------


def test_view_computes_lonlat_in_metres_like_denoise(tmp_path, monkeypatch, capsys):
    from medial_denoise.cli.view import _read

    path = write_collection(tmp_path / "s.geojson", [strip_lonlat(10.0, 50.0)])
    (shape,) = _read([str(path)], "auto", None)
    assert shape.georef.local and shape.data.area == pytest.approx(L * W, rel=0.01)
    monkeypatch.setitem(sys.modules, "pyproj", None)
    assert _read([str(path)], "auto", None) == []
    (line,) = capsys.readouterr().err.splitlines()
    # view takes --planar too now, so the message offers both ways out, as for denoise
    assert str(path) in line and "medial-denoise[geo]" in line and "--planar" in line


def test_local_projection_member_maps_axis_json_onto_the_geojson(tmp_path):
    path = write_collection(tmp_path / "s.geojson", [strip_lonlat(-120.0, 37.0)])
    out = tmp_path / "out"
    assert invoke("denoise", path, "-o", out, "-f", "axis,geojson", "--split").exit_code == 0
    axis = json.loads((out / "s.f0.axis.json").read_text())
    doc = json.loads((out / "s.f0.axis.geojson").read_text())
    assert doc["local_projection"] == axis["local_projection"]
    member = axis["local_projection"]
    back = pyproj.Transformer.from_crs(
        pyproj.CRS.from_proj4(member["proj"]), member["crs"], always_xy=True
    )
    for f in doc["features"]:
        if f["properties"]["kind"] != "axis" or f["geometry"]["type"] != "LineString":
            continue
        nodes = [axis["nodes"][i] for i in f["properties"]["nodes"]]
        lon, lat = back.transform([n["x"] for n in nodes], [n["y"] for n in nodes])
        assert np.column_stack([lon, lat]) == pytest.approx(
            np.asarray(f["geometry"]["coordinates"]), abs=1e-9
        )
        assert f["properties"]["radius_m"] == [n["radius"] for n in nodes]


@pytest.mark.parametrize(("length_km", "warned"), [(400, False), (2500, False), (4000, True)])
def test_a_feature_too_large_for_its_local_projection_is_warned_about(tmp_path, length_km, warned):
    # a strip along the equator: its farthest vertex is about length / 2 from the centre
    half = length_km / 2 / 111.32
    strip = shapely.segmentize(shapely.box(30 - half, -0.05, 30 + half, 0.05), 0.05)
    path = write_collection(tmp_path / "big.geojson", [strip])
    res = invoke("denoise", path, "-o", tmp_path / "out", "-f", "branches")
    assert res.exit_code == 0
    lines = res.stderr.splitlines()
    assert len(lines) == int(warned)
    if warned:
        assert "warning:" in lines[0] and "2,000 km from its centre" in lines[0]
        assert "off by up to 1.7 %" in lines[0]  # c = 2000 / 6371: c / sin(c) = 1.0166

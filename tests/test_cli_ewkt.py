"""EWKT ``SRID=N;`` prefixes: kept as the CRS ``EPSG:N``, like a GeoJSON legacy ``crs`` member.

``SRID=4326`` is computed in metres in a local projection (as a GeoJSON in lon/lat), a
projected SRID is used as it is with its unit in the table columns, ``SRID=0`` (PostGIS's
unknown) and a plain WKT have no CRS, and a bad or unknown SRID fails in one line.
"""

import csv
import json
import sys

import numpy as np
import pytest
import shapely

from medial_denoise.errors import ReadError
from medial_denoise.io import read_inputs
from medial_denoise.io.read_vector import read_ewkt, read_wkt, srid_crs
from test_cli import files, invoke

L, W = 2000.0, 200.0  # a strip of L x W metres: its axis is L - W long, W wide
PROJECTED = (
    "POLYGON ((500000 5000000, 502000 5000000, 502000 5000200, 500000 5000200, 500000 5000000))"
)


def lonlat_strip(lon0=10.0, lat0=50.0):
    """The L x W strip (with a notch, so the area is not just L * W) drawn in metres at
    (lon0, lat0) and projected to WGS 84 lon/lat."""
    pyproj = pytest.importorskip("pyproj")
    local = shapely.box(-L / 2, -W / 2, L / 2, W / 2).difference(shapely.box(-100, 40, 100, 200))
    to_lonlat = pyproj.Transformer.from_crs(
        pyproj.CRS.from_proj4(f"+proj=aeqd +lon_0={lon0} +lat_0={lat0} +datum=WGS84"),
        "EPSG:4326",
        always_xy=True,
    )
    local = shapely.segmentize(local, 10.0)
    return shapely.transform(local, lambda xy: np.column_stack(to_lonlat.transform(*xy.T)))


def write_wkt(path, geom, prefix=""):
    path.write_text(prefix + shapely.to_wkt(geom, rounding_precision=-1))
    return path


def read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def gpkg_layer(path, layer):
    pyogrio = pytest.importorskip("pyogrio")
    info = pyogrio.read_info(path, layer=layer)
    return info["crs"], list(info["fields"]), pyogrio.read_dataframe(path, layer=layer)


# --- the reader -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("prefix", "srid"),
    [
        ("", None),
        ("SRID=4326;", 4326),
        ("srid=32633;", 32633),
        ("  SRID = 2263 ;\n", 2263),
        ("SRID=0;", 0),
        ("SRID=000031;", 31),
        ("SRID=2147483647;", 2**31 - 1),
    ],
)
def test_read_ewkt_keeps_the_srid(tmp_path, prefix, srid):
    path = write_wkt(tmp_path / "a.wkt", shapely.box(0, 0, 4, 3), prefix)
    geom, got = read_ewkt(path)
    assert got == srid and geom.area == 12.0 and read_wkt(path).equals(geom)
    (shape,) = read_inputs(path)
    assert shape.reader == "wkt"
    expected = None if not srid else {"type": "name", "properties": {"name": f"EPSG:{srid}"}}
    assert shape.crs == expected == srid_crs(srid)


@pytest.mark.parametrize(
    "prefix", ["SRID=abc;", "SRID=-1;", "SRID=;", "SRID=2147483648;", "SRID=4.5;", "SRID 4326 "]
)
def test_read_ewkt_refuses_a_malformed_srid(tmp_path, prefix):
    path = write_wkt(tmp_path / "a.wkt", shapely.box(0, 0, 4, 3), prefix)
    with pytest.raises(ReadError, match="SRID") as info:
        read_ewkt(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


@pytest.mark.parametrize("prefix", ["SRID=abc;", "SRID=-1;", "SRID=99999999999;", "SRID 4326 "])
def test_malformed_srid_fails_in_one_line(tmp_path, prefix):
    path = write_wkt(tmp_path / "a.wkt", shapely.box(0, 0, 40, 30), prefix)
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "axis")
    assert res.exit_code == 1
    (line,) = res.stderr.splitlines()
    assert str(path) in line and "SRID" in line and "Traceback" not in res.output
    assert files(out) == []


# --- no SRID, SRID=0: as before ---------------------------------------------------------------


@pytest.mark.parametrize("fmt", ["axis", "geojson", "branches", "gpkg", "svg"])
def test_srid_zero_gives_the_bytes_of_a_plain_wkt(tmp_path, fmt):
    geom = shapely.box(0, 0, 100, 20).union(shapely.box(40, 0, 50, 60))
    path = tmp_path / "p.wkt"
    outs = []
    for prefix in ("", "SRID=0;"):
        write_wkt(path, geom, prefix)
        out = tmp_path / f"out{len(outs)}"
        res = invoke("denoise", path, "-o", out, "-f", fmt)
        assert res.exit_code == 0, res.stderr
        outs.append({n: (out / n).read_bytes() for n in files(out)})
    assert outs[0] == outs[1] and outs[0]


def test_plain_wkt_has_no_crs_and_no_unit(tmp_path):
    path = write_wkt(tmp_path / "p.wkt", shapely.box(0, 0, 100, 20))
    out = tmp_path / "out"
    assert invoke("denoise", path, "-o", out, "-f", "axis,branches,gpkg").exit_code == 0
    axis = json.loads((out / "p.axis.json").read_text())
    assert "crs" not in axis and "local_projection" not in axis
    assert "length" in read_csv(out / "p.branches.csv")[0]
    crs, fields, _ = gpkg_layer(out / "p.gpkg", "centerlines")
    assert crs is None and "length" in fields


# --- SRID=4326: metres ------------------------------------------------------------------------


def test_srid_4326_is_computed_in_metres(tmp_path):
    pyproj = pytest.importorskip("pyproj")
    geom = lonlat_strip()
    path = write_wkt(tmp_path / "lake.wkt", geom, "SRID=4326;")
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "axis,geojson,branches,gpkg", "-t", "1%")
    assert res.exit_code == 0, res.stderr
    axis = json.loads((out / "lake.axis.json").read_text())
    assert axis["crs"] == {"type": "name", "properties": {"name": "EPSG:4326"}}
    member = axis["local_projection"]
    assert member["unit"] == "m" and member["crs"] == "EPSG:4326"
    geod_area = abs(pyproj.Geod(ellps="WGS84").geometry_area_perimeter(geom)[0])
    assert axis["objects"][0]["area"] == pytest.approx(geod_area, rel=1e-3)
    assert geod_area == pytest.approx(L * W - 200 * 60, rel=1e-3)  # the strip was drawn so
    rows = read_csv(out / "lake.branches.csv")
    assert "length_m" in rows[0] and "length" not in rows[0]
    assert max(float(r["length_m"]) for r in rows) > 500  # metres, not 0.005 degrees
    # geometry back in lon/lat, measures in metres, the CRS on the tables
    crs, fields, lines = gpkg_layer(out / "lake.gpkg", "centerlines")
    assert crs == "EPSG:4326" and "length_m" in fields
    assert all(g.within(geom.buffer(1e-6)) for g in lines.geometry)
    doc = json.loads((out / "lake.axis.geojson").read_text())
    assert doc["coordinate_system"] == "map" and doc["local_projection"] == member
    xy = np.concatenate(
        [shapely.get_coordinates(shapely.geometry.shape(f["geometry"])) for f in doc["features"]]
    )
    assert np.abs(xy[:, 0] - 10.0).max() < 0.02 and np.abs(xy[:, 1] - 50.0).max() < 0.01


def test_srid_4326_planar_keeps_degrees(tmp_path):
    path = write_wkt(tmp_path / "lake.wkt", lonlat_strip(), "SRID=4326;")
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "axis,branches,gpkg", "--planar")
    assert res.exit_code == 0, res.stderr
    axis = json.loads((out / "lake.axis.json").read_text())
    assert "local_projection" not in axis and axis["objects"][0]["area"] < 1e-4
    assert "length" in read_csv(out / "lake.branches.csv")[0]
    crs, fields, _ = gpkg_layer(out / "lake.gpkg", "centerlines")
    assert crs == "EPSG:4326" and "length_deg" in fields


def test_srid_4326_outputs_are_deterministic(tmp_path):
    path = write_wkt(tmp_path / "lake.wkt", lonlat_strip(-70.0, -33.0), "SRID=4326;")
    a, b = tmp_path / "a", tmp_path / "b"
    for d in (a, b):
        assert invoke("denoise", path, "-o", d, "-f", "all").exit_code == 0
    assert files(a) == files(b) and files(a)
    for n in files(a):
        assert (a / n).read_bytes() == (b / n).read_bytes(), n


def test_srid_4326_outside_lonlat_fails_in_one_line(tmp_path):
    pytest.importorskip("pyproj")
    path = tmp_path / "m.wkt"
    path.write_text("SRID=4326;" + PROJECTED)
    res = invoke("denoise", path, "-o", tmp_path / "out", "-f", "axis")
    assert res.exit_code == 1
    (line,) = res.stderr.splitlines()
    assert str(path) in line and "EPSG:4326" in line and "--planar" in line


# --- projected and unknown SRIDs ----------------------------------------------------------------


@pytest.mark.parametrize(("srid", "unit"), [(32633, "m"), (2263, "ftUS")])
def test_projected_srid_is_used_as_it_is_with_its_unit(tmp_path, srid, unit):
    pytest.importorskip("pyproj")
    path = tmp_path / "p.wkt"
    path.write_text(f"SRID={srid};{PROJECTED}")
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "axis,branches,gpkg")
    assert res.exit_code == 0, res.stderr
    axis = json.loads((out / "p.axis.json").read_text())
    assert axis["crs"] == {"type": "name", "properties": {"name": f"EPSG:{srid}"}}
    assert "local_projection" not in axis
    assert axis["objects"][0]["area"] == pytest.approx(2000 * 200)  # its own units
    crs, fields, _ = gpkg_layer(out / "p.gpkg", "centerlines")
    assert crs == f"EPSG:{srid}" and f"length_{unit}" in fields
    _, fields, _ = gpkg_layer(out / "p.gpkg", "shapes")
    assert f"area_{unit}2" in fields
    # branches.csv keeps the names of a planar input, as for a GeoJSON crs member
    assert "length" in read_csv(out / "p.branches.csv")[0]


def test_unknown_srid_fails_in_one_line_naming_the_input(tmp_path):
    pytest.importorskip("pyproj")
    path = tmp_path / "u.wkt"
    path.write_text("SRID=999999;" + PROJECTED)
    out = tmp_path / "out"
    res = invoke("denoise", path, "-o", out, "-f", "axis")
    assert res.exit_code == 1
    (line,) = res.stderr.splitlines()
    assert str(path) in line and "unknown CRS 'EPSG:999999'" in line and "--planar" in line
    assert files(out) == []


@pytest.mark.parametrize("command", ["denoise", "batch"])
def test_without_pyproj_srid_4326_fails_in_one_line_naming_the_fix(tmp_path, monkeypatch, command):
    geom = shapely.box(10, 50, 10.02, 50.003)  # lon/lat, needs no pyproj to be drawn
    path = write_wkt(tmp_path / "lake.wkt", geom, "SRID=4326;")
    plain = write_wkt(tmp_path / "plain.wkt", geom, "SRID=0;")
    monkeypatch.setitem(sys.modules, "pyproj", None)  # import pyproj raises ImportError
    extra = ("-j", "1") if command == "batch" else ()
    out = tmp_path / "out"
    res = invoke(command, path, "-o", out, "-f", "axis", *extra)
    assert res.exit_code == 1
    (line,) = [line for line in res.stderr.splitlines() if line]
    assert str(path) in line and "pyproj" in line
    assert "medial-denoise[geo]" in line and "--planar" in line
    assert [f for f in files(out) if f.endswith(".json")] == []
    assert invoke(command, plain, "-o", out, "-f", "axis", *extra).exit_code == 0
    assert invoke(command, path, "-o", out, "-f", "axis", "--planar", *extra).exit_code == 0
    assert {"plain.axis.json", "lake.axis.json"} <= set(files(out))


# --- batch and the viewer read it the same way ------------------------------------------------


def test_batch_writes_the_bytes_of_denoise_for_srid_4326(tmp_path):
    path = write_wkt(tmp_path / "lake.wkt", lonlat_strip(), "SRID=4326;")
    a, b = tmp_path / "a", tmp_path / "b"
    fmt = "axis,geojson,branches,gpkg"
    assert invoke("denoise", path, "-o", a, "-f", fmt).exit_code == 0
    assert invoke("batch", path, "-o", b, "-f", fmt, "-j", "1").exit_code == 0
    names = files(a)
    assert names and set(names) <= set(files(b))
    for n in names:
        assert (a / n).read_bytes() == (b / n).read_bytes(), n


def test_batch_hash_changes_with_planar_for_srid_4326_only(tmp_path):
    from medial_denoise.batch import BatchOptions, collect_tasks

    ll = write_wkt(tmp_path / "ll.wkt", lonlat_strip(), "SRID=4326;")
    zero = write_wkt(tmp_path / "zero.wkt", lonlat_strip(), "SRID=0;")
    t_ll, t_zero = collect_tasks([str(ll), str(zero)])
    metres, planar = BatchOptions("o"), BatchOptions("o", planar=True)
    assert metres.task_hash(t_ll) != planar.task_hash(t_ll)
    assert metres.task_hash(t_zero) == planar.task_hash(t_zero)


def test_view_computes_srid_4326_in_metres_like_denoise(tmp_path):
    from medial_denoise.cli.view import _read

    geom = lonlat_strip()
    path = write_wkt(tmp_path / "lake.wkt", geom, "SRID=4326;")
    (shape,) = _read([str(path)], "auto", None)
    assert shape.georef.local and shape.georef.crs == "EPSG:4326"
    assert shape.data.area == pytest.approx(L * W - 200 * 60, rel=1e-3)
    (plain,) = _read([str(write_wkt(tmp_path / "p.wkt", geom))], "auto", None)
    assert plain.georef is None and plain.data.equals(geom)


def test_viewer_result_carries_the_srid_crs(tmp_path):
    import threading
    import urllib.request

    from medial_denoise.viewer import make_server

    path = tmp_path / "p.wkt"
    path.write_text("SRID=32633;" + PROJECTED)
    srv = make_server(read_inputs(path))
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    try:
        url = f"http://127.0.0.1:{srv.server_address[1]}/api/result?input=0"
        with urllib.request.urlopen(url, timeout=60) as resp:
            doc = json.loads(resp.read())
    finally:
        srv.shutdown()
        srv.server_close()
    assert doc["crs"] == {"type": "name", "properties": {"name": "EPSG:32633"}}


@pytest.mark.parametrize("srid_text", ["SRID=999999;", "SRID=4326;"])
def test_batch_fails_a_bad_srid_alone_in_one_line(tmp_path, srid_text):
    pytest.importorskip("pyproj")
    bad = tmp_path / "bad.wkt"  # an unknown CRS, or projected metres said to be lon/lat
    bad.write_text(srid_text + PROJECTED)
    good = write_wkt(tmp_path / "good.wkt", shapely.box(0, 0, 40, 30))
    out = tmp_path / "out"
    res = invoke("batch", bad, good, "-o", out, "-f", "axis", "-j", "1")
    assert res.exit_code == 1
    errors = [line for line in res.stderr.splitlines() if "error" in line]
    assert len(errors) == 1 and str(bad) in errors[0] and "--planar" in errors[0]
    assert "Traceback" not in res.output
    assert [f for f in files(out) if f.endswith(".json")] == ["good.axis.json"]

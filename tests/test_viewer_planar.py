"""``medial-denoise view --planar``: lon/lat inputs in plain degrees, as ``denoise --planar``.

The viewer runs as the command line starts it (a subprocess, Ctrl-C to stop); its API's
result must be in degrees with ``--planar`` and in metres without, and its command line must
name ``--planar`` exactly when it was given, and compute the same result.
"""

import json
import shlex
import sys

import pytest
from click.testing import CliRunner

from _view_process import view_get

pytest.importorskip("pyproj")  # metres need the geo extra

#: A lake of 0.02 by 0.01 degrees at 50 degrees north, with a bay: longitude and latitude
#: (a GeoJSON without a crs member, RFC 7946).
LAKE = [[10.0, 50.0], [10.02, 50.0], [10.02, 50.004], [10.021, 50.005], [10.02, 50.006],
        [10.02, 50.01], [10.0, 50.01], [10.0, 50.0]]  # fmt: skip
#: Metres in a degree of latitude (WGS 84, near 50 degrees north).
METRES_PER_DEGREE_LAT = 111_229.0


@pytest.fixture(scope="module")
def lake(tmp_path_factory):
    path = tmp_path_factory.mktemp("planar") / "lake.geojson"
    feature = {"type": "Feature", "properties": {},
               "geometry": {"type": "Polygon", "coordinates": [LAKE]}}  # fmt: skip
    path.write_text(json.dumps(feature))
    return path


def view_result(path, *flags):
    """The full ``/api/result`` document of input 0 of ``medial-denoise view PATH FLAGS``."""
    return view_get(path, "api/result?input=0", *flags)


@pytest.mark.parametrize("planar", [True, False])
def test_view_planar_computes_in_degrees_and_says_so(lake, tmp_path, planar):
    from medial_denoise.cli.main import main

    doc = view_result(lake, *(["--planar"] if planar else []))
    radius = max(n["radius"] for n in doc["nodes"])
    # The widest circle fits the lake's short side, 0.01 degrees of latitude across.
    short_side = 0.01 if planar else 0.01 * METRES_PER_DEGREE_LAT
    assert 0.4 * short_side < radius <= 0.5 * short_side * 1.01
    args = shlex.split(doc["command"])
    assert args[:3] == ["medial-denoise", "denoise", str(lake)]
    assert ("--planar" in args) is planar
    # The command shown computes the view's result, in the same units.
    run = CliRunner().invoke(main, [*args[1:], "-o", str(tmp_path), "-f", "axis", "-q"])
    assert run.exit_code == 0, run.output
    written = json.loads((tmp_path / "lake.axis.json").read_text())
    assert [n["radius"] for n in written["nodes"]] == [n["radius"] for n in doc["nodes"]]
    assert [n["status"] for n in written["nodes"]] == [n["status"] for n in doc["nodes"]]
    assert ("local_projection" in written) is not planar


def test_view_planar_needs_no_pyproj(lake, monkeypatch, capsys):
    from medial_denoise.cli.view import _read

    monkeypatch.setitem(sys.modules, "pyproj", None)
    (shape,) = _read([str(lake)], "auto", None, planar=True)
    assert shape.georef is None or not shape.georef.local
    assert shape.data.bounds == pytest.approx((10.0, 50.0, 10.021, 50.01))  # degrees as read
    assert _read([str(lake)], "auto", None) == []  # metres need it: one line, as for denoise
    (line,) = capsys.readouterr().err.splitlines()
    assert str(lake) in line and "--planar" in line

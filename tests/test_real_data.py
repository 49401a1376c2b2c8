"""The command line on a subset of the real data: zero failures (benchmarks/real_data.py).

20 MPEG-7 silhouettes (one every 70 files, so every 3rd or 4th class) and 30 Natural Earth
lakes (one every 14 features, holes included), through the same CLI call and checks as the
full run over all 1400 silhouettes and 412 lakes. Skipped when ../shared/data is absent.
"""

import importlib.util
import json
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("real_data", ROOT / "benchmarks/real_data.py")
real_data = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(real_data)

FORMATS = ["mask", "axis"]


def test_cli_on_twenty_mpeg7_silhouettes(mpeg7_dir, tmp_path):
    gifs = real_data.mpeg7_files(70)
    assert len(gifs) == 20
    summary = real_data.run_set("mpeg7", gifs, [p.stem for p in gifs], FORMATS, tmp_path)
    assert summary["failures"] == []
    axis = json.loads((tmp_path / "mpeg7" / f"{gifs[0].stem}.axis.json").read_text())
    assert axis["coordinates"] == "image" and axis["nodes"]


def test_cli_on_thirty_lakes(lakes_path, tmp_path):
    indexes = range(0, real_data.n_lakes(), 14)
    assert len(indexes) == 30
    path = real_data.lake_subset(tmp_path / "lakes.geojson", indexes)
    stems = [f"lakes.{i}" for i in range(len(indexes))]
    summary = real_data.run_set("lakes", [path], stems, FORMATS, tmp_path, lonlat=True)
    assert summary["failures"] == []
    features = json.loads(path.read_text(encoding="utf-8"))["features"]
    for stem, feature in zip(stems, features, strict=True):
        axis = json.loads((tmp_path / "lakes" / f"{stem}.axis.json").read_text(encoding="utf-8"))
        assert axis["properties"] == feature["properties"]  # its own feature's, in order


def test_degrees_are_a_failure_of_the_lonlat_check(lakes_path, tmp_path):
    # The lon/lat check can fail: --planar outputs have no local projection.
    path = real_data.lake_subset(tmp_path / "lakes.geojson", [0, 1])
    out = tmp_path / "planar"
    from test_cli import invoke

    assert invoke("denoise", path, "-o", out, "-f", "axis,geojson", "--planar").exit_code == 0
    problems = real_data.check_lonlat(
        out, ["lakes.0", "lakes.1"], ["axis", "geojson"], collection="lakes"
    )
    assert "lakes.0.axis.json: no local_projection in metres" in problems
    assert any("no length_m" in p for p in problems)


def test_a_failure_is_reported(tmp_path):
    # The check itself can fail: a missing input is an exit status and a line on stderr.
    summary = real_data.run_set("bad", [tmp_path / "missing.gif"], ["missing"], FORMATS, tmp_path)
    assert summary["failures"][0] == "exit status 1"
    assert any("missing.gif: no such file" in f for f in summary["failures"])
    assert "missing.mask.png: missing or empty" in summary["failures"]


@pytest.fixture(autouse=True)
def _data_paths_agree(request):
    # The benchmark and conftest must look for the data in the same place.
    import conftest

    assert conftest.MPEG7 == real_data.MPEG7 and conftest.LAKES == real_data.LAKES

"""The Python examples of README.md run as written, in order, each section in one namespace.

The files they name are made first in a scratch folder: ``out/pencil.axis.json`` by the
command line (``medial-denoise denoise pencil.png -o out``), ``lakes.geojson`` and
``ne_50m_lakes.geojson`` as a few lakes (the examples read any such file; the whole data set
would take minutes).
"""

import json
import pathlib
import re

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from medial_denoise.cli import main
from medial_denoise.samples import load_sample

README = pathlib.Path(__file__).resolve().parents[1] / "README.md"

#: Three lakes, lon/lat, one with a hole: what the examples' GeoJSON files hold.
LAKES = {
    "type": "FeatureCollection",
    "features": [
        {
            "type": "Feature",
            "properties": {"name": name},
            "geometry": {
                "type": "Polygon",
                "coordinates": [
                    [[x0, 50.0], [x0 + 0.3, 50.0], [x0 + 0.3, 50.1], [x0, 50.12], [x0, 50.0]],
                    *hole,
                ],
            },
        }
        for name, x0, hole in [
            ("Long", 10.0, []),
            ("Ring", 11.0, [[[11.1, 50.03], [11.2, 50.03], [11.2, 50.07], [11.1, 50.03]]]),
            ("Short", 12.0, []),
        ]
    ],
}


def python_blocks(section):
    """The ```python blocks of the README section whose heading is `section`."""
    text = README.read_text(encoding="utf-8")
    match = re.search(rf"^## {re.escape(section)}\n(.*?)(?=^## )", text, re.M | re.S)
    assert match, f"no section {section!r} in README.md"
    return re.findall(r"^```python\n(.*?)^```", match.group(1), re.M | re.S)


@pytest.fixture
def scratch(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Image.fromarray(load_sample("pencil").astype(np.uint8) * 255).save("pencil.png")
    result = CliRunner().invoke(main, ["denoise", "pencil.png", "-o", "out", "-q"])
    assert result.exit_code == 0, result.output
    for name in ("lakes.geojson", "ne_50m_lakes.geojson"):
        pathlib.Path(name).write_text(json.dumps(LAKES), encoding="utf-8")
    return tmp_path


@pytest.mark.parametrize(("section", "needs"), [("Python API", "pyproj"), ("GIS", "geopandas")])
def test_readme_python_examples_run_as_written(scratch, section, needs):
    if needs:
        pytest.importorskip(needs)
    blocks = python_blocks(section)
    assert blocks
    namespace = {}
    for i, code in enumerate(blocks):
        exec(compile(code, f"README.md, {section!r} block {i}", "exec"), namespace)
    if section == "Python API":  # what write_outputs wrote: "again" and the lakes into "out"
        assert (scratch / "again" / "pencil.axis.json").is_file()
        written = {p.name for p in (scratch / "out").iterdir()}
        assert {f"lakes.{i}.axis.json" for i in range(3)} <= written
        # "as the command line does it": the same bytes as denoise --split
        cli = scratch / "cli"
        result = CliRunner().invoke(main, ["denoise", "lakes.geojson", "--split", "-o", cli])
        assert result.exit_code == 0, result.output
        for path in sorted(cli.iterdir()):
            assert (scratch / "out" / path.name).read_bytes() == path.read_bytes(), path.name

"""``medial-denoise view`` reads its inputs as ``denoise`` does, and its command line says how.

``--labels``, ``--layer`` and ``--id-field`` are the options of ``denoise``; they, and
``--foreground`` and ``--level``, are repeated in the command line the page shows, so that
the command computes the view's result (a label image read as a grey image would merge the
labels; another grey level would give another mask).
"""

import json
import shlex

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from _view_process import view_get
from medial_denoise.cli.main import main


def touching_labels():
    """Two labels that touch: one mask would merge them into one object."""
    lab = np.zeros((40, 60), dtype=np.uint8)
    lab[5:35, 5:30] = 1
    lab[5:35, 30:55] = 2
    return lab


def written_axis(args, out):
    """The nodes of the axis ``denoise`` writes with the viewer's command line `args`."""
    run = CliRunner().invoke(main, [*args[1:], "-o", str(out), "-f", "axis", "-q"])
    assert run.exit_code == 0, run.output
    return sorted(out.glob("*.axis.json"))


@pytest.mark.parametrize("labels", [True, False])
def test_view_labels_serves_each_label_and_its_command_line_says_so(tmp_path, labels):
    path = tmp_path / "cells.png"
    Image.fromarray(touching_labels()).save(path)
    flags = ["--labels"] if labels else ["--level", "0.5"]
    inputs = view_get(path, "api/inputs", *flags)
    names = [item["name"] for item in inputs]
    assert names == (["cells.label-1", "cells.label-2"] if labels else ["cells"])
    doc = view_get(path, "api/result?input=1" if labels else "api/result?input=0", *flags)
    args = shlex.split(doc["command"])
    assert args[:3] == ["medial-denoise", "denoise", str(path)]
    assert args[3:] == flags  # the reading options, repeated; the rest are defaults
    # The command shown computes the view's result: same nodes, same statuses.
    files = written_axis(args, tmp_path / "out")
    written = json.loads(files[-1].read_text())
    assert [n["status"] for n in written["nodes"]] == [n["status"] for n in doc["nodes"]]
    assert [n["radius"] for n in written["nodes"]] == [n["radius"] for n in doc["nodes"]]
    # one object with --labels (label 2 alone), both labels merged into one without
    assert len(written["objects"]) == 1
    width = max(n["radius"] for n in written["nodes"])
    assert (width < 13) is labels  # a 25 px wide label, or the 50 px wide union


@pytest.mark.parametrize(
    ("kwargs", "expected"),
    [
        ({}, ()),
        ({"foreground": "black"}, ("--foreground", "black")),
        ({"level": 127.5}, ("--level", "127.5")),
        ({"level": "otsu", "labels": True}, ("--level", "otsu", "--labels")),
        ({"layer": "roads", "id_field": "name"}, ("--layer", "roads", "--id-field", "name")),
    ],
)
def test_read_args_repeat_exactly_the_reading_options_given(kwargs, expected):
    from medial_denoise.cli.view import _read_args

    options = {"foreground": "auto", "level": None, "labels": False, "layer": None}
    options.update(kwargs)
    options.setdefault("id_field", None)
    foreground, level = options.pop("foreground"), options.pop("level")
    assert _read_args(foreground, level, **options) == expected


def test_a_features_command_line_splits_so_its_downloads_are_the_files_written(tmp_path):
    # The viewer serves each feature of a GeoJSON on its own, and its geojson and gpkg
    # downloads are the per-feature files, which 'denoise' writes only with --split.
    import threading
    import urllib.request

    from medial_denoise.cli.view import _read
    from medial_denoise.viewer import make_server

    features = [
        {"type": "Feature", "id": f"f{i}", "properties": {"n": i},
         "geometry": {"type": "Polygon", "coordinates": [[
             [10.0, 50.0], [10.01 + 0.002 * i, 50.0], [10.01 + 0.002 * i, 50.003],
             [10.0, 50.003], [10.0, 50.0]]]}}
        for i in range(3)
    ]  # fmt: skip
    path = tmp_path / "many.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    shapes = _read([str(path)], "auto", None)
    server = make_server(shapes, port=0)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    base = f"http://127.0.0.1:{server.server_address[1]}/api/"
    try:
        with urllib.request.urlopen(base + "result?input=1&compact=1", timeout=60) as resp:
            args = shlex.split(json.loads(resp.read())["command"])
        assert args[3:] == ["--split"]
        out = tmp_path / "out"
        run = CliRunner().invoke(main, [*args[1:], "-o", str(out), "-f", "geojson,gpkg", "-q"])
        assert run.exit_code == 0, run.output
        for fmt, suffix in (("geojson", ".axis.geojson"), ("gpkg", ".gpkg")):
            url = base + f"download?input=1&format={fmt}"
            with urllib.request.urlopen(url, timeout=60) as resp:
                body = resp.read()
            assert body == (out / f"{shapes[1].name}{suffix}").read_bytes(), fmt
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=5)

"""SVG inputs on the command line: denoise, batch and view take them; bad ones fail cleanly."""

import inspect
import json

import pytest
from click.testing import CliRunner

from medial_denoise.cli import main

NS = 'xmlns="http://www.w3.org/2000/svg"'
RING = (
    f'<svg {NS} viewBox="0 0 100 100"><path fill-rule="evenodd" '
    'd="M10 50 A40 40 0 1 1 90 50 A40 40 0 1 1 10 50 Z '
    'M30 50 A20 20 0 1 1 70 50 A20 20 0 1 1 30 50 Z"/>'
    '<rect x="45" y="2" width="10" height="16"/></svg>'
)


def runner():
    if "mix_stderr" in inspect.signature(CliRunner).parameters:  # click < 8.2
        return CliRunner(mix_stderr=False)
    return CliRunner()


def test_denoise_an_svg(tmp_path):
    src = tmp_path / "ring.svg"
    src.write_text(RING)
    out = tmp_path / "out"
    result = runner().invoke(main, ["denoise", str(src), "-o", str(out), "-f", "axis,svg"])
    assert result.exit_code == 0, result.stderr
    assert sorted(p.name for p in out.iterdir()) == ["ring.axis.json", "ring.svg"]
    doc = json.loads((out / "ring.axis.json").read_text())
    assert doc["source"] == str(src)
    # One object (the ring and the bar that overlaps it), its hole kept, in the SVG's own
    # y-down coordinates: the bar at the top of the drawing has the smallest y.
    assert doc["coordinates"] == "geometry" and len(doc["objects"]) == 1
    (loops,) = doc["boundary"]["loops"]
    assert len(loops) == 2
    ys = [y for _, y in loops[0]]
    assert min(ys) == pytest.approx(2) and max(ys) == pytest.approx(90, abs=0.05)


def test_denoise_in_the_input_folder_does_not_overwrite_the_input(tmp_path, monkeypatch):
    src = tmp_path / "ring.svg"
    src.write_text(RING)
    monkeypatch.chdir(tmp_path)
    result = runner().invoke(main, ["denoise", "ring.svg", "-f", "svg,axis"])
    assert result.exit_code == 0, result.stderr
    assert src.read_text() == RING
    assert (tmp_path / "ring-2.svg").exists() and (tmp_path / "ring-2.axis.json").exists()
    assert "is the input's name" in result.stderr


def test_batch_takes_svg_files_from_a_folder(tmp_path):
    shapes = tmp_path / "shapes"
    shapes.mkdir()
    (shapes / "ring.svg").write_text(RING)
    out = tmp_path / "out"
    result = runner().invoke(main, ["batch", str(shapes), "-o", str(out), "-j", "1", "-f", "axis"])
    assert result.exit_code == 0, result.stderr
    assert (out / "ring.axis.json").exists()


BAD = {
    "malformed": (f"<svg {NS}><rect", "malformed XML"),
    "entities": (
        f'<!DOCTYPE svg [<!ENTITY a "aaaaaaaaaa">]><svg {NS}><text>&a;</text></svg>',
        "entities are refused",
    ),
    "no-fill": (f'<svg {NS}><path d="M0 0 H9 V9 Z" fill="none" stroke="red"/></svg>', "no filled"),
    "zero-area": (f'<svg {NS}><rect width="10" height="0"/></svg>', "no filled shape"),
    "huge": (f'<svg {NS}><rect width="1e300" height="1e300"/></svg>', "beyond 1e+100"),
    "many": (f"<svg {NS}>" + '<rect width="1" height="1"/>' * 60_000 + "</svg>", "elements"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_svg_is_one_line_exit_1_and_nothing_written(tmp_path, name):
    text, words = BAD[name]
    src = tmp_path / "bad.svg"
    src.write_text(text)
    out = tmp_path / "out"
    result = runner().invoke(main, ["-q", "denoise", str(src), "-o", str(out)])
    assert result.exit_code == 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and str(src) in lines[0] and words in lines[0], result.stderr
    assert "Traceback" not in result.stderr
    assert not out.exists() or not any(out.iterdir())


def test_write_outputs_refuses_to_overwrite_its_input(tmp_path):
    import medial_denoise as md
    from medial_denoise.errors import InputError
    from medial_denoise.io import read_inputs, write_outputs

    src = tmp_path / "ring.svg"
    src.write_text(RING)
    (shape,) = read_inputs(src)
    result = md.denoise(shape.data, threshold=0.01)
    with pytest.raises(InputError, match="would overwrite the input"):
        write_outputs(result, shape, tmp_path, formats=("axis", "svg"))
    assert src.read_text() == RING
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ring.svg"]  # nothing written


def test_a_drawing_written_by_medial_denoise_is_not_read_back(tmp_path):
    src = tmp_path / "ring.svg"
    src.write_text(RING)
    out = tmp_path / "out"
    assert runner().invoke(main, ["denoise", str(src), "-o", str(out), "-f", "svg"]).exit_code == 0
    result = runner().invoke(main, ["-q", "denoise", str(out / "ring.svg"), "-o", str(out)])
    assert result.exit_code == 1
    assert "is a drawing written by medial-denoise" in result.stderr


def test_drawings_of_an_svg_input_keep_y_down(tmp_path):
    import xml.etree.ElementTree as ET

    src = tmp_path / "ring.svg"
    src.write_text(RING)
    wkt = tmp_path / "square.wkt"
    wkt.write_text("POLYGON ((0 0, 4 0, 4 4, 0 4, 0 0))")
    out = tmp_path / "out"
    result = runner().invoke(main, ["denoise", str(src), str(wkt), "-o", str(out), "-f", "svg"])
    assert result.exit_code == 0, result.stderr
    e_svg = float(ET.parse(out / "ring.svg").getroot().get("data-affine").split()[4])
    e_wkt = float(ET.parse(out / "square.svg").getroot().get("data-affine").split()[4])
    assert e_svg > 0 > e_wkt  # the SVG input is drawn as it is; other geometry y up


@pytest.mark.parametrize("y_down", [False, True])
def test_figure_of_a_geometry_inverts_y_only_when_asked(y_down):
    import shapely

    import medial_denoise as md
    from medial_denoise.plotting import plot_figure

    result = md.denoise(shapely.box(0, 0, 4, 2), threshold=0.01)
    fig = plot_figure(result, y_down=y_down)
    try:
        assert all(ax.yaxis_inverted() == y_down for ax in fig.axes)
    finally:
        import matplotlib.pyplot as plt

        plt.close(fig)


def test_viewer_draws_an_svg_input_y_down(tmp_path):
    import threading
    import urllib.request

    import numpy as np

    from medial_denoise.io import InputShape, read_inputs
    from medial_denoise.viewer import make_server

    src = tmp_path / "ring.svg"
    src.write_text(RING)
    mask = np.zeros((20, 20), dtype=bool)
    mask[4:16, 4:16] = True
    shapes = [*read_inputs(src, errors="keep"), InputShape("box", mask, "mask")]
    srv = make_server(shapes, host="127.0.0.1", port=0)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    try:
        docs = []
        for index in (0, 1):
            url = f"http://127.0.0.1:{srv.server_address[1]}/api/result?input={index}"
            with urllib.request.urlopen(url, timeout=60) as resp:
                docs.append(json.loads(resp.read()))
    finally:
        srv.shutdown()
        srv.server_close()
        thread.join(timeout=5)
    assert docs[0]["coordinates"] == "geometry" and docs[0]["y_down"] is True
    assert docs[1]["y_down"] is False

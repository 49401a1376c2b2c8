"""Branch table numbers against shapes whose answers are known by geometry."""

import json
import math

import numpy as np
import pytest
import shapely

import medial_denoise as md
from medial_denoise.branch_table import BRANCH_COLUMNS, BRANCH_TYPES, branch_columns
from medial_denoise.io.branches_csv import branches_csv
from medial_denoise.samples import SAMPLE_NAMES, load_sample

pd = pytest.importorskip("pandas")


def rectangle(w, h, pad=10):
    mask = np.zeros((h + 2 * pad, w + 2 * pad), dtype=bool)
    mask[pad : pad + h, pad : pad + w] = True
    return mask


def annulus(r_in, r_out):
    n = 2 * r_out + 20
    yy, xx = np.mgrid[:n, :n]
    d = np.hypot(yy - n / 2, xx - n / 2)
    return (d < r_out) & (d >= r_in)


def plus(arm, width):
    lines = shapely.MultiLineString([[(-arm, 0), (arm, 0)], [(0, -arm), (0, arm)]])
    return lines.buffer(width / 2)


@pytest.mark.parametrize(("w", "h"), [(140, 40), (200, 30), (90, 50)])
def test_rectangle_main_branch_and_corners(w, h):
    df = md.denoise(rectangle(w, h)).branch_table()
    assert sorted(df["type"]) == ["endpoint-junction"] * 4 + ["junction-junction"]
    main = df[df["type"] == "junction-junction"].iloc[0]
    assert main["length"] == pytest.approx(w - h, abs=1.5)
    assert main["euclidean"] == pytest.approx(w - h, abs=1.5)
    assert main["width_mean"] == pytest.approx(h, abs=0.5)
    assert main["restored"] == 0
    corners = df[df["type"] == "endpoint-junction"]
    # A corner branch runs along the diagonal bisector from the junction to the corner.
    assert corners["euclidean"].to_numpy() == pytest.approx(h / math.sqrt(2), abs=2.5)
    assert (corners["length"] >= corners["euclidean"] - 1e-9).all()
    assert (corners["width_min"] < 4).all()
    assert corners["width_max"].to_numpy() == pytest.approx(h, abs=0.5)
    assert corners["node_src"].isin(main[["node_src", "node_dst"]]).all()


@pytest.mark.parametrize(("r_in", "r_out"), [(50, 80), (30, 40), (60, 100)])
def test_annulus_is_one_cycle(r_in, r_out):
    res = md.denoise(annulus(r_in, r_out))
    df = res.branch_table()
    assert (df["type"] == "cycle").sum() == 1
    # At most a restored stub of a node or two besides the loop.
    others = df[df["type"] != "cycle"]
    assert (others["length"] < 2).all() and (others["type"] == "endpoint-junction").all()
    row = df[df["type"] == "cycle"].iloc[0]
    r_mid = (r_in + r_out) / 2
    assert row["length"] == pytest.approx(2 * math.pi * r_mid, rel=0.01)
    assert row["width_mean"] == pytest.approx(r_out - r_in, abs=1.0)
    assert row["node_src"] == row["node_dst"] and row["euclidean"] == 0
    assert row["nodes"] + (others["nodes"] - 1).sum() == res.kept.sum()


@pytest.mark.parametrize(("arm", "width"), [(50, 16), (80, 10)])
def test_plus_has_four_arms_at_one_junction(arm, width):
    df = md.denoise(plus(arm, width)).branch_table()
    arms = df[df["type"] == "endpoint-junction"]
    hubs = df[df["type"] == "junction-junction"]
    assert len(arms) == 4
    # Each arm runs from the centre to the centre of its round cap.
    assert arms["length"].to_numpy() == pytest.approx(arm, abs=0.05 * width)
    assert arms["width_min"].to_numpy() == pytest.approx(width, rel=0.02)
    # Delaunay nodes have three neighbours at most: the four-way meeting is junctions
    # joined by branches of (nearly) no length.
    assert hubs["length"].sum() < 0.1 * width
    assert len(df) == 4 + len(hubs)


@pytest.mark.parametrize("name", SAMPLE_NAMES)
def test_branch_table_invariants_on_samples(name):
    res = md.denoise(load_sample(name))
    cols = branch_columns(res)
    assert tuple(cols) == BRANCH_COLUMNS
    assert set(cols["type"]) <= set(BRANCH_TYPES)
    # The branches cover every kept edge once: total length equals the edges' length.
    e = res.edges()
    total = np.hypot(*(res.centers[e[:, 0]] - res.centers[e[:, 1]]).T).sum()
    assert cols["length"].sum() == pytest.approx(total)
    assert (cols["length"] >= cols["euclidean"] - 1e-9).all()
    assert (cols["width_min"] <= cols["width_mean"] + 1e-12).all()
    assert (cols["width_mean"] <= cols["width_max"] + 1e-12).all()
    assert ((cols["restored"] >= 0) & (cols["restored"] <= 1)).all()
    cycles = (cols["type"] == "cycle").sum()
    assert cycles <= len(res.axis.cycle_edges)
    df = res.branch_table()
    assert list(df.columns) == list(BRANCH_COLUMNS) and len(df) == len(cols["branch"])


def test_restored_share_counts_restored_nodes():
    res = md.denoise(rectangle(140, 40))
    cols = branch_columns(res)
    restored = int((res.status == md.result.RESTORED).sum())
    assert restored > 0
    # Restored nodes lie on corner branches only; a corner's junction node is kept.
    assert (cols["restored"] * cols["nodes"]).sum() == pytest.approx(restored)


def test_single_node_axis_is_one_point_branch():
    mask = np.zeros((9, 9), dtype=bool)
    mask[3:6, 3:6] = True
    res = md.denoise(mask, threshold_area=1000, restore=False)
    cols = branch_columns(res)
    assert cols["nodes"].tolist() == [1]
    assert cols["type"].tolist() == ["endpoint-endpoint"]
    assert cols["length"].tolist() == [0.0]


def test_csv_round_trips_numbers():
    res = md.denoise(load_sample("holes"))
    df = pd.read_csv(__import__("io").StringIO(branches_csv(res)))
    cols = branch_columns(res)
    for c in BRANCH_COLUMNS:
        assert df[c].tolist() == cols[c].tolist(), c


def test_csv_label_column():
    res = md.denoise(rectangle(40, 20))
    lines = branches_csv(res, label=7).splitlines()
    assert lines[0].startswith("label,branch,")
    assert all(line.startswith("7,") for line in lines[1:])


def test_branch_table_does_not_modify_result():
    res = md.denoise(load_sample("pencil"))
    before = res.status.copy()
    res.branch_table()
    assert np.array_equal(res.status, before)


@pytest.mark.parametrize("name", [*SAMPLE_NAMES, "rectangle"])
def test_geojson_lines_are_the_table_rows(tmp_path, name):
    """``STEM.axis.geojson``'s ``branch`` joins ``STEM.branches.csv``: same rows, same nodes.

    The GeoJSON split its lines at roots too (a rectangle's main axis was two lines there
    and one row in the table), so its branch numbers named other branches than the CSV's.
    """
    import csv

    from medial_denoise.io import InputShape, write_outputs

    shape = load_sample(name) if name != "rectangle" else rectangle(60, 20)
    res = md.denoise(shape)
    write_outputs(res, InputShape("s", shape, "mask"), tmp_path, formats="geojson,branches")
    doc = json.loads((tmp_path / "s.axis.geojson").read_text())
    lines = [f["properties"] for f in doc["features"] if f["properties"]["kind"] == "axis"]
    with open(tmp_path / "s.branches.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(lines) == len(rows) > 0
    for line, row in zip(lines, rows, strict=True):
        assert line["branch"] == int(row["branch"])
        ends = (int(row["node_src"]), int(row["node_dst"]))
        assert (line["nodes"][0], line["nodes"][-1]) == ends
        assert len(set(line["nodes"])) == int(row["nodes"])
        assert line["width_max"] == pytest.approx(float(row["width_max"]))

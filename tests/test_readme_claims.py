"""README.md's checkable statements, held against the code.

Each test names the README section whose claim it checks. Where the README lists names
(options, columns, JSON members, extensions), the list is read from README.md itself, so the
test fails when either side changes without the other.
"""

import base64
import csv
import glob
import hashlib
import inspect
import json
import re
import shlex
import threading
import urllib.error
import urllib.parse
import urllib.request
from pathlib import Path

import click
import numpy as np
import pytest

import medial_denoise as md
from medial_denoise.cli import main
from test_cli import files, invoke, save_png, spur_mask

README = Path(__file__).resolve().parents[1] / "README.md"
TEXT = README.read_text(encoding="utf-8")


def section(heading):
    """The text of the README section (any level) under `heading`, up to the next heading."""
    match = re.search(rf"^#+ {re.escape(heading)}\n(.*?)(?=^#+ |\Z)", TEXT, re.M | re.S)
    assert match, f"no section {heading!r} in README.md"
    return match.group(1)


def table_rows(text, first_header):
    """The rows (lists of cells) of the Markdown table of `text` whose first header is given."""
    match = re.search(rf"^\| {re.escape(first_header)} \|.*\n\|[-|]+\|\n((?:\|.*\n)+)", text, re.M)
    assert match, f"no table headed {first_header!r}"
    return [
        [c.strip() for c in row.strip().strip("|").split(" | ")] for row in match[1].splitlines()
    ]


def long_options(command):
    """The ``--long`` option names of a subcommand of the command line."""
    return {o for p in main.commands[command].params for o in p.opts if o.startswith("--")}


def option_row(name):
    """The meaning cell of the row of README's "Command line" option table naming `name`."""
    rows = table_rows(section("Command line"), "option")
    (row,) = [r for r in rows if name in re.findall(r"`(--[a-z-]+)", r[0])]
    return row[1]


# --- "Command line": the synopsis and the option tables -----------------------------------

SYNOPSIS = re.search(
    r"```sh\n(medial-denoise denoise .*?)^medial-denoise --version", TEXT, re.S | re.M
)[1]


@pytest.mark.parametrize("command", ["denoise", "batch", "demo", "view"])
def test_command_line_synopsis_names_every_option(command):
    # "Command line": the synopsis; batch lists its own options and "every option of denoise"
    blocks = re.split(r"^medial-denoise (?=\w)", SYNOPSIS, flags=re.M)
    (block,) = [b for b in blocks if b.startswith(command + " ")]
    named = set(re.findall(r"(?<![\w-])(--[a-z-]+|-[a-z]{1,2})\b", block))
    if command == "batch":
        assert "[every option of denoise]" in block
    params = [p for p in main.commands[command].params if isinstance(p, click.Option)]
    if command == "batch":
        named |= {o for p in main.commands["denoise"].params for o in p.opts}
    missing = [p.opts for p in params if not named & set(p.opts) and p.name != "help"]
    assert missing == []
    known = {o for p in params for o in p.opts} | {"-vv"}
    named -= set(main.commands["denoise"].params[0].opts)  # the argument INPUTS
    assert named <= known


def test_command_line_option_table_has_a_row_per_denoise_option():
    # "Command line": the table of options (-v / -q have a row of their own, as short options)
    rows = table_rows(section("Command line"), "option")
    named = {o for r in rows for o in re.findall(r"`(--[a-z-]+)", r[0])}
    assert named == long_options("denoise") - {"--verbose", "--quiet"}


def test_batch_takes_every_denoise_option_the_readme_lists():
    # "`batch`: many inputs...": "all `denoise` options" lists them; --split is implied
    (row,) = [r for r in table_rows(section("`batch`: many inputs, in parallel, resumable"),
                                    "option") if r[0] == "all `denoise` options"]  # fmt: skip
    listed = set(re.findall(r"`(--[a-z-]+)`", row[1]))
    assert listed == long_options("denoise") - {"--out-dir", "--split", "--verbose", "--quiet"}
    assert "always writes per feature, as `denoise --split`" in row[1]
    assert listed <= long_options("batch")


@pytest.mark.parametrize(
    ("option", "phrase", "param", "default"),
    [
        ("--threshold", "Default `0.5%`", "threshold", "0.5%"),
        ("--tolerance", "(default 0.15)", "tolerance", 0.15),
        ("--restoration", "`average` (default)", "restoration", "average"),
        ("--chains", "`departure` (default)", "chains", "departure"),
        ("--follow", "`smooth` (default", "follow", "smooth"),
        ("--ligature", "default: none rejected (`none`)", "ligature", None),
        ("--max-slope", "default `0.9`", "max_slope", 0.9),
        ("--min-gain", "(default 0: none)", "min_gain", 0.0),
        ("--min-turn", "default 0: no test", "min_turn", 0.0),
        ("--min-spread", "default 50", "min_spread", 50.0),
        ("--spread-at", "`links` (default)", "spread_at", "links"),
        ("--limb-length", "(default 1;", "limb_length", 1.0),
        ("--limb-ratio", "(default 0.5;", "limb_ratio", 0.5),
        ("--connectivity", "`2` (default)", "connectivity", "2"),
        ("--foreground", "`auto` (default", "foreground", "auto"),
        ("--max-samples", "(default 2,000,000;", "max_samples", 2_000_000),
        ("--out-dir", "(default `.` for `denoise`", "out_dir", "."),
    ],
)
def test_command_line_defaults_are_the_readme_s(option, phrase, param, default):
    # "Command line": each option's stated default is the command's and the library's
    assert phrase in option_row(option)
    (p,) = [p for p in main.commands["denoise"].params if p.name == param]
    if param != "max_samples":  # None on the command line: the library's default
        assert p.default == default or str(p.default) == str(default)
    library = inspect.signature(md.denoise).parameters
    if param == "threshold":  # the CLI's 0.5% is the library's fraction 0.005
        assert md.DenoiseOptions().threshold == md.denoise(spur_mask()).options.threshold == 0.005
    elif param == "connectivity":
        assert library[param].default == int(default)
    elif param in library:
        assert library[param].default == default


def test_demo_writes_into_demo_output_by_default():
    # "Command line": "`demo-output` for `demo`"
    assert "`demo-output` for `demo`" in option_row("--out-dir")
    (p,) = [p for p in main.commands["demo"].params if p.name == "out_dir"]
    assert p.default == "demo-output"


# --- "Command line": an output folder that cannot be used ---------------------------------


def unusable(tmp_path, kind):
    """(the --out-dir, the path the message blames, what is wrong with it)."""
    if kind == "a file":
        (tmp_path / "afile").write_text("x")
        return tmp_path / "afile", tmp_path / "afile", "is a file, not a folder"
    if kind == "below a file":
        (tmp_path / "afile").write_text("x")
        return tmp_path / "afile" / "sub", tmp_path / "afile", "is a file, not a folder"
    (tmp_path / "link").symlink_to(tmp_path / "nowhere")
    return tmp_path / "link", tmp_path / "link", "is a broken symbolic link"


@pytest.mark.parametrize("command", ["denoise", "batch", "demo"])
@pytest.mark.parametrize("kind", ["a file", "below a file", "a broken link"])
def test_an_unusable_output_folder_is_one_line_and_exit_status_1(tmp_path, command, kind):
    # "Command line", --out-dir: "one line, `OUT: cannot use it as the output folder (afile
    # is a file, not a folder)`, exit status 1", before any input is read
    assert "`OUT: cannot use it as the output folder (afile is a file, not a folder)`, exit " \
           "status 1" in option_row("--out-dir")  # fmt: skip
    png = save_png(tmp_path / "rect.png", spur_mask())
    out, culprit, problem = unusable(tmp_path, kind)
    before = files(tmp_path)
    args = {"denoise": ["denoise", png], "batch": ["batch", png, "-j", "1"], "demo": ["demo"]}
    result = invoke(*args[command], "-o", out)
    assert result.exit_code == 1
    assert result.stderr.splitlines() == [
        f"medial-denoise: error: {out}: cannot use it as the output folder ({culprit} {problem})"
    ]
    assert result.stdout == ""
    assert files(tmp_path) == before


@pytest.mark.parametrize("value", ["-1", "150%", "abc"])
def test_a_bad_threshold_is_a_usage_error_on_one_line(tmp_path, value):
    # "Command line": "**2** usage error (a bad option value such as `--threshold -1`,
    # `150%` or `abc` ...), printed on one line"
    assert f"`--threshold {value}`" in TEXT or f"`{value}`" in TEXT
    png = save_png(tmp_path / "rect.png", spur_mask())
    result = invoke("denoise", png, "-t", value, "-o", tmp_path / "out")
    assert result.exit_code == 2
    (line,) = result.stderr.splitlines()
    assert "--threshold" in line and repr(value) in line
    assert not (tmp_path / "out").exists()


def test_an_area_below_one_is_taken_as_given_with_a_warning(tmp_path):
    # "Command line", --threshold: "one between 0 and 1 is taken as given with a warning"
    png = save_png(tmp_path / "rect.png", spur_mask())
    result = invoke("denoise", png, "-t", "0.005", "-f", "axis", "-o", tmp_path)
    assert result.exit_code == 0
    (line,) = result.stderr.splitlines()
    assert line.startswith("medial-denoise: warning: --threshold 0.005 ") and "0.5%" in line
    doc = json.loads((tmp_path / "rect.axis.json").read_text())
    assert doc["options"]["threshold_area"] == 0.005


# --- "Inputs" -----------------------------------------------------------------------------


def test_inputs_table_lists_every_extension_a_reader_takes():
    # "Inputs": the extensions column, against the content sniffer's table
    from medial_denoise.io._sniff import EXTENSIONS

    rows = table_rows(section("Inputs"), "input")
    listed = {e for r in rows for e in re.findall(r"`(\.[a-z0-9]+)`", r[1])}
    assert listed == set(EXTENSIONS)


@pytest.mark.parametrize("suffix", [".tif", ".tiff", ".jpg", ".jpeg", ".txt", ".dat", ""])
def test_a_file_is_read_by_its_content_when_its_extension_allows(tmp_path, suffix):
    # "Inputs": "The content decides the reader (a known extension must agree with it; a
    # file with another extension, or none, is read by its content ...)"
    path = tmp_path / f"shape{suffix}"
    save_png(tmp_path / "shape.png", spur_mask()).rename(path)
    result = invoke("denoise", path, "-f", "axis", "-o", tmp_path / "out")
    if suffix in {".tif", ".tiff", ".jpg", ".jpeg", ".txt"}:  # a PNG under another name
        assert result.exit_code == 1
        (line,) = result.stderr.splitlines()
        assert "the content is PNG" in line and repr(suffix) in line
        assert not (tmp_path / "out").exists()
    else:
        assert result.exit_code == 0, result.stderr
        assert files(tmp_path / "out") == ["shape.axis.json"]


# --- "`batch`": the manifest --------------------------------------------------------------


def test_batch_manifest_has_the_readme_s_columns_and_a_rerun_skips(tmp_path):
    # "`batch`": "`OUT/manifest.csv` has one row per task: `input`, `shape` ..."
    text = section("`batch`: many inputs, in parallel, resumable")
    sentence = re.search(r"`OUT/manifest.csv` has one row per task: (.*?)\(SHA-256", text, re.S)
    sentence = unbracketed(sentence[1])
    columns = [c for group in re.findall(r"`([a-z/]+)`", sentence) for c in group.split("/")]
    png = save_png(tmp_path / "rect.png", spur_mask())
    out = tmp_path / "out"
    first = invoke("batch", png, "-o", out, "-j", "1", "-f", "mask")
    second = invoke("batch", png, "-o", out, "-j", "1", "-f", "mask")
    assert first.exit_code == second.exit_code == 0
    with open(out / "manifest.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == columns
    assert [r[columns.index("status")] for r in rows[1:]] == ["skipped"]
    assert second.stdout.splitlines()[-1].startswith("batch: 0 ok, 1 skipped, 0 failed; ")


# --- "Output files" -----------------------------------------------------------------------


def unbracketed(text):
    """`text` without its parenthesised asides."""
    while (shorter := re.sub(r"\([^()]*\)", "", text)) != text:
        text = shorter
    return text


def schema_members():
    """The top-level members of the README's ``STEM.axis.json`` schema block."""
    block = re.search(r"^```\n(\{\n  \"schema\".*?)^```", TEXT, re.M | re.S)[1]
    return re.findall(r'^  "([a-z_]+)":', block, re.M)


def listed(text, start, end):
    """The backquoted names in `text` between the phrases `start` and `end`."""
    match = re.search(re.escape(start) + "(.*?)" + re.escape(end), text, re.S)
    assert match, start
    return re.findall(r'`"?([a-z_]+)"?`|"([a-z_]+)"', match[1])


def names(pairs):
    return [a or b for a, b in pairs]


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """The outputs of an image with a hole and of a two-feature lon/lat GeoJSON."""
    pytest.importorskip("pyproj")
    tmp = tmp_path_factory.mktemp("written")
    mask = np.zeros((60, 80), dtype=bool)
    mask[10:50, 10:70] = True
    mask[25:35, 30:45] = False
    save_png(tmp / "holed.png", mask)
    features = [
        {
            "type": "Feature",
            "properties": {"name": name},
            "geometry": {
                "type": "Polygon",
                "coordinates": [[[x, 50], [x + 0.2, 50], [x + 0.2, 50.05], [x, 50]]],
            },
        }  # fmt: skip
        for name, x in [("a", 10.0), ("b", 11.0)]
    ]
    (tmp / "lakes.geojson").write_text(json.dumps({"type": "FeatureCollection",
                                                   "features": features}))  # fmt: skip
    (tmp / "one.geojson").write_text(json.dumps({"type": "FeatureCollection",
                                                 "features": features[:1]}))  # fmt: skip
    (tmp / "bare.geojson").write_text(json.dumps(features[0]["geometry"]))
    out = tmp / "out"
    for name in ("holed.png", "lakes.geojson", "one.geojson", "bare.geojson"):
        result = invoke("denoise", tmp / name, "-o", out, "-q")
        assert result.exit_code == 0, result.stderr
    return out


@pytest.mark.parametrize("name", ["holed", "lakes.0", "bare"])
def test_axis_json_members_are_the_schema_s(written, name):
    # "`STEM.axis.json` (schema `medial-denoise/axis/2`)": the members, nodes and objects
    doc = json.loads((written / f"{name}.axis.json").read_text())
    schema = schema_members()
    optional = {"crs", "local_projection", "georeference"}  # "only for ..." in the block
    assert set(schema) - optional <= set(doc) <= set(schema)
    assert ("local_projection" in doc) == (name != "holed")
    text = section("`STEM.axis.json` (schema `medial-denoise/axis/2`)")
    node_keys = re.search(r"Each node is `\{(.*?)\}`", text, re.S)[1]
    assert re.findall(r"\"(\w+)\"", node_keys) == list(doc["nodes"][0])
    object_keys = names(listed(text, "Each entry of `objects` holds", "Numbers that are"))
    assert set(object_keys) - {"removed"} == set(doc["objects"][0])
    for k in ("holes", "hole_area"):  # "`removed` sums them"
        total = sum(o[f"{k}_filled"] for o in doc["objects"])
        assert doc["removed"][k] == pytest.approx(total)


def test_branches_csv_columns_are_the_readme_s(written):
    # "Output files", `branches`: `branch`, `object`, `node_src`, ... `restored`
    (row,) = [r for r in table_rows(section("Output files"), "format") if r[0] == "`branches`"]
    text = unbracketed(row[2].split("(`medial_denoise.branch_table`): ")[1])
    columns = re.findall(r"`([a-z_]+)`", text.split("; a first column")[0])
    with open(written / "holed.branches.csv", newline="") as f:
        header = next(csv.reader(f))
    assert header == columns


@pytest.mark.parametrize(
    ("stem", "expected"),
    [
        ("lakes", {"lakes.centerlines.geojson", "lakes.shapes.geojson"}),
        ("one", {"one.centerlines.geojson", "one.shapes.geojson"}),  # a collection of one
        ("bare", {"bare.axis.geojson"}),  # a bare geometry: one shape
        ("holed", {"holed.axis.geojson"}),
    ],
)
def test_geojson_is_gathered_per_collection_whatever_its_size(written, stem, expected):
    # "Output files": `geojson` for a FeatureCollection or a layer, even of one feature
    got = {p for p in files(written) if p.endswith(".geojson") and p.split(".")[0] == stem}
    assert got == expected


def test_a_long_feature_name_is_cut_to_100_bytes_with_its_sha256(tmp_path):
    # "Command line", --id-field: "a value or id over 100 bytes is cut and ends in `-` and
    # 10 hex digits of its SHA-256"
    value = "é" * 80  # 160 bytes in UTF-8
    feature = {"type": "Feature", "id": value, "properties": {},
               "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [4, 0], [4, 3], [0, 0]]]}}  # fmt: skip # noqa: E501
    path = tmp_path / "f.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": [feature]}))
    result = invoke("denoise", path, "--planar", "-f", "axis", "-o", tmp_path / "out")
    assert result.exit_code == 0, result.stderr
    (name,) = files(tmp_path / "out")
    cut = name.removeprefix("f.").removesuffix(".axis.json")
    assert len(cut.encode()) <= 100 and value.startswith(cut[:-11])
    assert cut[-11:] == "-" + hashlib.sha256(value.encode()).hexdigest()[:10]


# --- "`view`": the endpoints --------------------------------------------------------------


@pytest.fixture(scope="module")
def server():
    from medial_denoise.io import InputShape
    from medial_denoise.viewer import make_server

    srv = make_server([InputShape("rect", spur_mask(), "mask")], host="127.0.0.1", port=0)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{srv.server_address[1]}"
    srv.shutdown()
    srv.server_close()
    thread.join(timeout=5)


def get_json(url):
    with urllib.request.urlopen(url, timeout=30) as resp:
        return json.loads(resp.read())


def test_view_compact_answer_has_the_members_the_readme_lists(server):
    # "`view`": "with `&compact=1` only `{"schema", "axis_id", ...}`"
    text = section("`view`: choose the threshold on a local web page")
    members = re.search(r"`&compact=1` only `\{(.*?)\}`", text, re.S)[1]
    members = re.findall(r'"([a-z_]+)"', members)
    doc = get_json(f"{server}/api/result?input=0&compact=1")
    assert list(doc) == members
    assert len(base64.b64decode(doc["status"])) == doc["n_nodes"]


def test_view_full_answer_is_the_axis_json_plus_the_readme_s_members(server):
    # "`view`": "the `STEM.axis.json` document of that view (plus `axis_id`, `counts`,
    # `y_down` ... and `command`)"
    text = section("`view`: choose the threshold on a local web page")
    plus = re.search(r"document of that view \(plus (.*?)\); with", text, re.S)[1]
    plus = re.findall(r"`([a-z_]{2,})`", plus)
    doc = get_json(f"{server}/api/result?input=0")
    extra = [k for k in doc if k not in schema_members()]
    assert extra == plus
    assert doc["y_down"] is False and doc["command"].startswith("medial-denoise denoise ")


def test_view_options_are_the_library_defaults(server):
    # "`view`": "every control starting at the library's default (`GET /api/options`, read
    # from `DenoiseOptions`"
    defaults = get_json(f"{server}/api/options")["defaults"]
    options = md.DenoiseOptions()
    for key, value in defaults.items():
        if key == "threshold":
            assert value == "0.5%"
            continue
        expected = getattr(options, key)
        if expected is None:
            assert value == "none", key
        elif isinstance(expected, (bool, str)):
            assert value == expected, key
        else:
            assert float(value) == expected, key


# --- "Command line" and "`batch`": the shell examples, run as written ----------------------


def shell_examples():
    """The command lines of the README's Examples block and of batch's first block."""
    block = re.search(r"^Examples:\n\n```sh\n(.*?)^```", TEXT, re.M | re.S)[1]
    batch = re.search(r"^```sh\n(medial-denoise batch .*?)^```", TEXT, re.M | re.S)[1]
    return [line for line in (block + batch).splitlines() if line.strip()]


def shell_words(line):
    """`line` split as a shell would, expanding unquoted patterns in the current folder."""
    words = []
    for word in shlex.split(line, comments=True):
        quoted = f"'{word}'" in line
        words += [word] if quoted or "*" not in word else sorted(glob.glob(word))
    return words


@pytest.mark.parametrize("line", shell_examples())
def test_shell_examples_run_as_written(tmp_path, monkeypatch, line):
    # "Command line", Examples; "`batch`": its first example
    monkeypatch.chdir(tmp_path)
    for folder in ("shapes", "scans/a"):
        Path(folder).mkdir(parents=True)
    save_png(Path("shapes/rect.png"), spur_mask())
    save_png(Path("shapes/ell.png"), spur_mask(50, 50))
    save_png(Path("scans/a/deep.tif"), spur_mask())
    np.save("blob.npy", spur_mask())
    features = [{"type": "Feature", "properties": {"name": str(i)}, "geometry": {
        "type": "Polygon", "coordinates": [[[i, 0], [i + 0.1, 0], [i, 0.05], [i, 0]]]}}
        for i in range(2)]  # fmt: skip
    Path("lakes.geojson").write_text(
        json.dumps({"type": "FeatureCollection", "features": features})
    )
    words = shell_words(line)
    assert words[0] == "medial-denoise"
    result = invoke(*words[1:])
    assert result.exit_code == 0, result.stderr
    written = [Path(p) for p in result.stdout.splitlines() if not p.startswith("batch: ")]
    assert all(p.is_file() for p in written) and (written or "batch" in words)
    if "--no-restore" in words:  # "absolute area, prune-only"
        doc = json.loads(Path("blob.axis.json").read_text())
        assert doc["options"]["threshold_area"] == 25 and doc["options"]["restore"] is False
    if "lakes.geojson" in words and "denoise" in words:  # "one result per feature"
        names = ["lakes.0.axis.json", "lakes.1.axis.json"]
        names += ["lakes.centerlines.geojson", "lakes.shapes.geojson"]
        assert {p.name for p in written} == set(names)
    if "batch" in words:  # every file of the folder, the pattern's and each feature
        with open("out/manifest.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        inputs = [row["input"] for row in rows]
        assert all(Path("out", name).is_file() for r in rows for name in r["outputs"].split(";"))
        assert result.stdout.splitlines()[-1].startswith("batch: 5 ok, 0 skipped, 0 failed; ")
        assert sorted(inputs) == sorted(["shapes/ell.png", "shapes/rect.png", "scans/a/deep.tif"]
                                        + ["lakes.geojson"] * 2)  # fmt: skip


# --- "GIS": a rectangle of known size ------------------------------------------------------


@pytest.mark.parametrize(("crs", "scale"), [("EPSG:32633", 1.0), ("EPSG:4326", 1 / 0.9996)])
def test_a_strip_measures_its_size_in_metres(crs, scale):
    # "GIS": "On a 2000 m x 200 m rectangle in EPSG:32633 the middle branch measures 1800 m
    # and 200 m wide (within 0.05 %); the same rectangle in lon/lat measures 0.04 % more"
    # (UTM's central-meridian scale factor 0.9996: its strip lies on 15° E, easting 500 km)
    pytest.importorskip("pyproj")
    from medial_denoise.geo import denoise_geodataframe
    from test_geo import L, W, middle, strip

    lines, _ = denoise_geodataframe(strip(crs), threshold=0.01)
    mid = middle(lines)
    assert mid["length_m"].sum() == pytest.approx((L - W) * scale, rel=5e-4)
    assert mid["width_mean_m"].to_numpy() == pytest.approx(W * scale, rel=5e-4)


# --- "Command line", --max-samples: the memory of writing a large axis ---------------------


@pytest.mark.parametrize("name", ["kept", "lac été"])  # ASCII and not
def test_json_outputs_are_json_dumps_bytes_in_a_fraction_of_its_memory(name):
    # "Command line", --max-samples: "Peak memory is about 2.3 kB per sample with the default
    # formats, most of it for writing `STEM.axis.json`": json.dumps with an indent holds a
    # list of every token (9 times the text in this test); the writers' encoder does not
    import tracemalloc

    from medial_denoise.io.outputs import _dumps

    nodes = [{"id": i, "x": i / 7, "parent": None, "status": name} for i in range(20000)]
    doc = {"schema": "x", "nodes": nodes, "nan": None}
    expected = (json.dumps(doc, indent=1, allow_nan=False, ensure_ascii=False) + "\n").encode()
    tracemalloc.start()
    try:
        data = _dumps(doc)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert data == expected
    assert peak < 4 * len(data)
    with pytest.raises(ValueError, match="not JSON compliant"):
        _dumps({"x": float("nan")})


# --- "Set up and run": the demo -------------------------------------------------------------


def test_demo_writes_the_default_formats_of_the_four_samples_and_prints_the_figures(
    tmp_path, monkeypatch
):
    # "Set up and run": "the default output files of every sample (every format but `gpkg`)
    # ... are written to `demo-output/`, and the figures' paths are printed"
    from medial_denoise.io.outputs import DEFAULT_FORMATS
    from medial_denoise.samples import SAMPLE_NAMES as SAMPLES

    assert "every format but `gpkg`" in section("Set up and run")
    assert "gpkg" not in DEFAULT_FORMATS and len(SAMPLES) == 4
    monkeypatch.chdir(tmp_path)
    result = invoke("demo")
    assert result.exit_code == 0, result.stderr
    suffixes = {"mask": ".mask.png", "axis": ".axis.json", "geojson": ".axis.geojson",
                "svg": ".svg", "figure": ".figure.png", "branches": ".branches.csv",
                "skeleton": ".skeleton.png"}  # fmt: skip
    assert set(suffixes) == set(DEFAULT_FORMATS)
    expected = sorted(name + suffix for name in SAMPLES for suffix in suffixes.values())
    assert files("demo-output") == expected
    printed = [line.strip() for line in result.stdout.splitlines() if line.startswith("  ")]
    assert sorted(printed) == sorted(f"demo-output/{name}.figure.png" for name in SAMPLES)


@pytest.mark.parametrize("command", ["denoise", "batch", "demo"])
@pytest.mark.parametrize("where", ["before", "after"])
def test_quiet_prints_nothing_but_errors(tmp_path, command, where):
    # "Command line", -q: "errors only: no warnings, no progress bar, and nothing on stdout";
    # "Accepted before or after the subcommand"
    png = save_png(tmp_path / "rect.png", spur_mask())
    inputs = [png, tmp_path / "missing.png"]
    args = {
        "denoise": ["denoise", *inputs, "-f", "axis"],
        "batch": ["batch", *inputs, "-f", "axis", "-j", "1"],
        "demo": ["demo"],
    }[command] + ["-t", "0.5", "-o", tmp_path / "out"]
    loud = invoke(*args)
    quiet = invoke("-q", *args) if where == "before" else invoke(*args, "-q")
    assert "warning: --threshold 0.5 " in loud.stderr  # an area below 1, taken as given
    assert loud.stdout != "" and quiet.stdout == ""
    assert quiet.exit_code == loud.exit_code == (0 if command == "demo" else 1)
    errors = [line for line in loud.stderr.splitlines() if "error:" in line]
    assert quiet.stderr.splitlines() == errors


def test_view_result_parameters_are_the_readme_s(server):
    # "`view`": "`GET /api/result?input=I&threshold=T&restore=1&...`" and "`&compact=1`"
    text = section("`view`: choose the threshold on a local web page")
    query = re.search(r"`GET /api/result\?(.*?)`", text)[1]
    documented = [pair.split("=")[0] for pair in query.split("&")] + ["compact"]
    try:
        urllib.request.urlopen(f"{server}/api/result?input=0&bogus=1", timeout=30)
    except urllib.error.HTTPError as exc:
        assert exc.code == 400
        error = json.loads(exc.read())["error"]
    valid = error.split("valid: ")[1].split(", ")
    assert sorted(valid) == sorted(documented)
    # every one of them, at a value other than the default, is answered
    values = dict(pair.split("=") for pair in query.split("&"))
    values.update(input="0", threshold="1%", restore="1", tolerance="0.2", restoration="segment",
                  chains="ends", follow="heavy", min_gain="1", max_slope="none", ligature="1",
                  min_turn="5", min_spread="10", spread_at="head", limb_length="none",
                  limb_ratio="0")  # fmt: skip
    doc = get_json(f"{server}/api/result?" + urllib.parse.urlencode(values))
    assert doc["options"]["chains"] == "ends" and doc["options"]["max_slope"] is None


# --- the extras: what needs them, and the one line without them ----------------------------

#: Runs the command line with the named top-level modules made unimportable (as if the extra
#: holding them were not installed): sys.argv[1] is the comma list, the rest the arguments.
WITHOUT = """
import sys
blocked = set(sys.argv[1].split(","))
class Blocker:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in blocked:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
sys.meta_path.insert(0, Blocker())
sys.argv = ["medial-denoise", *sys.argv[2:]]
from medial_denoise.cli import main
main()
"""
GEO = "geopandas,pyogrio,pyproj,rasterio"
SVG = (
    '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 9 9"><rect width="8" height="3"/></svg>'
)


@pytest.mark.parametrize(
    ("blocked", "args", "words"),
    [  # "Inputs" (SVG: svg extra), "GIS" (gpkg; lon/lat), "`batch`" (--scheduler: dask)
        ("svgelements", ["denoise", "d.svg"], "pip install 'medial-denoise[svg]'"),
        (GEO, ["denoise", "r.png", "-f", "gpkg"], "pip install 'medial-denoise[geo]'"),
        (
            GEO,
            ["denoise", "lonlat.geojson"],
            "pip install 'medial-denoise[geo]', or pass --planar",
        ),
        ("dask", ["batch", "r.png", "--scheduler", "tcp://127.0.0.1:9"], "[dask]'"),
        (GEO, ["denoise", "lonlat.geojson", "--planar"], None),  # "--planar ... need nothing"
        (GEO, ["denoise", "r.png", "plain.wkt"], None),  # "images and WKT ... need nothing"
        ("svgelements," + GEO, ["batch", "r.png", "-j", "1"], None),
    ],
)
def test_an_extra_is_needed_only_where_the_readme_says(tmp_path, blocked, args, words):
    import subprocess
    import sys

    save_png(tmp_path / "r.png", spur_mask())
    (tmp_path / "d.svg").write_text(SVG)
    (tmp_path / "plain.wkt").write_text("POLYGON ((0 0, 10 0, 10 4, 0 4, 0 0))")
    ring = [[10, 50], [10.2, 50], [10.2, 50.1], [10, 50]]
    (tmp_path / "lonlat.geojson").write_text(
        json.dumps({"type": "Polygon", "coordinates": [ring]})
    )
    formats = [] if "-f" in args else ["-f", "axis"]
    proc = subprocess.run(
        [sys.executable, "-c", WITHOUT, blocked, *args, *formats, "-o", "out"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
    )
    if words is None:
        assert proc.returncode == 0, proc.stderr
        assert (tmp_path / "out").is_dir()
        return
    assert proc.returncode == 1
    (line,) = proc.stderr.splitlines()
    assert line.startswith("medial-denoise: error: ") and words in line
    assert not (tmp_path / "out").exists()  # nothing written


# --- "Command line": warnings and failing features, in denoise and batch alike -------------


def mixed_collection(path):
    """A FeatureCollection whose features succeed, warn or fail (README, "Command line")."""
    box = [[[0, 0], [4, 0], [4, 2], [0, 2], [0, 0]]]
    bowtie = [[[0, 0], [2, 2], [2, 0], [0, 2], [0, 0]]]  # invalid: repaired, with a warning
    geometries = [
        {"type": "Polygon", "coordinates": box},
        None,  # "geometry": null
        {"type": "Polygon", "coordinates": []},  # empty
        {"type": "Polygon", "coordinates": [[[0, 0], [1, 1], [0, 0], [0, 0]]]},  # < 3 points
        {"type": "LineString", "coordinates": [[0, 0], [1, 1]]},  # a line
        {"type": "Polygon", "coordinates": bowtie},
        {"type": "GeometryCollection", "geometries": [  # a point dropped, with a warning
            {"type": "Polygon", "coordinates": box}, {"type": "Point", "coordinates": [9, 9]}]},
    ]  # fmt: skip
    features = [{"type": "Feature", "properties": {}, "geometry": g} for g in geometries]
    path.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    return path


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_batch_reports_warnings_and_failures_in_one_line_each_as_denoise(tmp_path, jobs):
    # "Command line": "each feature succeeds or fails on its own (... in one line naming it;
    # in `batch` too)"; "Warnings are one line each too, `medial-denoise: warning: INPUT:
    # what happened` (a repaired invalid geometry, the non-polygonal parts dropped from a
    # GeometryCollection ...); `-q` hides them"
    path = mixed_collection(tmp_path / "mix.geojson")
    common = ["--planar", "-f", "axis"]
    alone = invoke("denoise", path, *common, "-o", tmp_path / "d")
    batch = invoke("batch", path, *common, "-o", tmp_path / "b", "-j", jobs)
    quiet = invoke("batch", path, *common, "-o", tmp_path / "q", "-j", jobs, "-q")
    assert alone.exit_code == batch.exit_code == quiet.exit_code == 1
    lines = alone.stderr.splitlines()
    assert sum("warning:" in line for line in lines) == 2
    assert sum("error:" in line for line in lines) == 4
    assert all(line.startswith(f"medial-denoise: {kind}: {path}") for line in lines
               for kind in ["warning" if "warning:" in line else "error"])  # fmt: skip
    assert sorted(batch.stderr.splitlines()) == sorted(lines)
    assert sorted(quiet.stderr.splitlines()) == sorted(line for line in lines if "error:" in line)


@pytest.mark.parametrize("command", ["denoise", "batch"])
def test_a_threshold_that_leaves_only_the_root_circle_warns(tmp_path, command):
    # "Command line", warnings: "a threshold so large that an object is reduced to its root
    # circle"
    png = save_png(tmp_path / "rect.png", spur_mask())
    extra = ["-j", "1"] if command == "batch" else []
    result = invoke(command, png, "-t", "99%", "-f", "axis", "-o", tmp_path / "out", *extra)
    assert result.exit_code == 0
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"medial-denoise: warning: {png}: the object is reduced to its root")
    doc = json.loads((tmp_path / "out" / "rect.axis.json").read_text())
    assert doc["objects"][0]["kept"] == 1  # the warning is true


@pytest.mark.parametrize(
    ("crs", "carried"),
    [(None, None), ("urn:ogc:def:crs:OGC:1.3:CRS84", "urn:ogc:def:crs:OGC:1.3:CRS84"),
     ("EPSG:4326", "EPSG:4326"),
     ("EPSG:4258", "EPSG:4258"), ("EPSG:3857", "EPSG:3857")],
)  # fmt: skip
def test_gis_tables_name_the_crs_unless_it_is_rfc_7946_s(tmp_path, crs, carried):
    # "GIS": "The GeoJSON collections carry a legacy `crs` member naming the input's CRS,
    # lon/lat too, unless the input is a GeoJSON without one"
    pytest.importorskip("pyproj")
    ring = [[10, 50], [10.2, 50], [10.2, 50.1], [10, 50]]
    features = [{"type": "Feature", "properties": {}, "geometry": {"type": "Polygon",
                 "coordinates": [[[x + dx, y] for x, y in ring]]}} for dx in (0, 1)]  # fmt: skip
    doc = {"type": "FeatureCollection", "features": features}
    if crs is not None:
        doc["crs"] = {"type": "name", "properties": {"name": crs}}
    (tmp_path / "c.geojson").write_text(json.dumps(doc))
    result = invoke("denoise", tmp_path / "c.geojson", "-f", "geojson", "-o", tmp_path, "-q")
    assert result.exit_code == 0, result.stderr
    for which in ("centerlines", "shapes"):
        out = json.loads((tmp_path / f"c.{which}.geojson").read_text())
        assert out.get("crs", {}).get("properties", {}).get("name") == carried


def test_auto_threshold_values_are_logged_and_written(tmp_path):
    # "Command line", --threshold: "`auto`: chosen per object from its axis ...; the values
    # chosen are `objects[].threshold_area` in `STEM.axis.json` and are logged with `-v`"
    mask = spur_mask(60, 120)
    mask[30:50, 70:110] = True  # a second object
    png = save_png(tmp_path / "two.png", mask)
    result = invoke("-v", "denoise", png, "-t", "auto", "-f", "axis", "-o", tmp_path)
    assert result.exit_code == 0, result.stderr
    doc = json.loads((tmp_path / "two.axis.json").read_text())
    chosen = [o["threshold_area"] for o in doc["objects"]]
    assert len(chosen) == 2 and doc["options"]["threshold"] == "auto"
    (line,) = [line for line in result.stderr.splitlines() if "automatic threshold" in line]
    logged = [float(v) for v in line.split(": ")[-1].split(", ")]
    assert logged == pytest.approx(chosen, rel=1e-3)


@pytest.mark.parametrize(("name", "unit"), [("holed", ""), ("bare", "_m")])
def test_axis_geojson_lines_are_the_branches_csv_rows_in_order(written, name, unit):
    # "Output files", `geojson`: "the kept axis as one `LineString` per branch (the rows of
    # `STEM.branches.csv`, in order: its `branch` joins the two ...), carrying `radius` per
    # vertex and `width_mean` / `width_min` / `width_max`, those of `STEM.branches.csv`"
    doc = json.loads((written / f"{name}.axis.geojson").read_text())
    with open(written / f"{name}.branches.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    lines = [f for f in doc["features"] if f["properties"].get("kind") != "shape"]
    (shape,) = [f for f in doc["features"] if f["properties"].get("kind") == "shape"]
    assert shape["geometry"]["type"] in {"Polygon", "MultiPolygon"}
    assert len(lines) == len(rows) > 0
    for row, line in zip(rows, lines, strict=True):
        props = line["properties"]
        assert line["geometry"]["type"] == "LineString"
        assert props["branch"] == int(row["branch"])
        assert len(props[f"radius{unit}"]) == len(line["geometry"]["coordinates"])
        for key in ("width_mean", "width_min", "width_max"):
            assert props[key + unit] == pytest.approx(float(row[key + unit]), rel=1e-12)


def test_the_paper_rule_overrides_the_options_it_sets(tmp_path):
    # "Command line", --restoration: "`paper` ...; `--tolerance`, `--chains`, `--max-slope`,
    # `--min-spread` and `--limb-length` are then ignored, and `STEM.axis.json` records the
    # values the rule used"
    from medial_denoise.options import PAPER_RULE

    row = option_row("--restoration")
    named = set(re.findall(r"`--([a-z-]+)`", row.split("are then ignored")[0].split("; ")[-1]))
    assert {n.replace("-", "_") for n in named} == set(PAPER_RULE) - {"restoration", "direction"}
    png = save_png(tmp_path / "rect.png", spur_mask())
    given = ["--tolerance", "0.5", "--chains", "all", "--max-slope", "0.3", "--min-spread", "10",
             "--limb-length", "2"]  # fmt: skip
    result = invoke("denoise", png, "--restoration", "paper", *given, "-f", "axis", "-o", tmp_path)
    assert result.exit_code == 0, result.stderr
    options = json.loads((tmp_path / "rect.axis.json").read_text())["options"]
    assert {k: options[k] for k in PAPER_RULE} == dict(PAPER_RULE)

"""``medial-denoise batch``: the files of ``denoise`` on any executor; resumable; isolated."""

import contextlib
import csv
import dataclasses
import functools
import inspect
import json
import os
import pickle
import signal
import subprocess
import sys
import time
from concurrent.futures.process import BrokenProcessPool

import numpy as np
import pytest
import shapely
from click.testing import CliRunner
from PIL import Image

import medial_denoise as md
from medial_denoise.batch import Manifest, ManifestRow, execute
from medial_denoise.cli import main

FORMATS = "mask,axis,geojson,svg"


def runner():
    if "mix_stderr" in inspect.signature(CliRunner).parameters:  # click < 8.2
        return CliRunner(mix_stderr=False)
    return CliRunner()


def invoke(*args):
    return runner().invoke(main, [str(a) for a in args])


def _square(size, side, spur, offset=0):
    m = np.zeros((size, size), dtype=np.uint8)
    a = 6 + offset
    m[a : a + side, a : a + side] = 255
    m[a + side // 2 : a + side // 2 + 2, a + side : a + side + spur] = 255  # noise spur
    return m


def write_png(path, array):
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(array).save(path)
    return path


@pytest.fixture
def inputs(tmp_path):
    """A folder of masks (one in a subfolder) and a GeoJSON file of three polygons."""
    src = tmp_path / "in"
    for k in range(4):
        write_png(src / f"m{k}.png", _square(48, 20 + 3 * k, 3 + k, offset=k))
    write_png(src / "sub" / "deep.png", _square(40, 18, 4))
    features = [
        {
            "type": "Feature",
            "id": f"p{k}",
            "properties": {"k": k},
            "geometry": shapely.geometry.mapping(shapely.box(0, 0, 3 + k, 2).buffer(0.3)),
        }
        for k in range(3)
    ]
    (src / "polys.geojson").write_text(
        json.dumps({"type": "FeatureCollection", "features": features})
    )
    return src


def files_of(folder):
    return {
        p.relative_to(folder).as_posix(): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and p.name != "manifest.csv"
    }


def read_manifest(out):
    with open(out / "manifest.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def all_inputs(src):
    return sorted(str(p) for p in src.rglob("*") if p.is_file())


@pytest.fixture
def denoise_files(inputs, tmp_path):
    out = tmp_path / "ref"
    res = invoke(
        "denoise", *all_inputs(inputs), "-o", out, "-f", FORMATS, "-t", "1%", "--split"
    )  # batch writes per feature, as denoise does with --split
    assert res.exit_code == 0, res.stderr
    return files_of(out)


@pytest.mark.parametrize("jobs", [1, 2])
def test_batch_writes_the_same_bytes_as_denoise(inputs, denoise_files, tmp_path, jobs):
    out = tmp_path / f"j{jobs}"
    res = invoke("batch", *all_inputs(inputs), "-o", out, "-j", jobs, "-f", FORMATS, "-t", "1%")
    assert res.exit_code == 0, res.stderr
    assert res.stderr == ""
    got = files_of(out)
    assert sorted(got) == sorted(denoise_files)
    assert len(got) == 8 * 4  # 5 masks + 3 features, 4 formats each
    for name, data in denoise_files.items():
        assert got[name] == data, name
    rows = read_manifest(out)
    assert [r["status"] for r in rows] == ["ok"] * 8
    assert "batch: 8 ok, 0 skipped, 0 failed; 32 file(s) written" in res.stdout


def test_a_folder_is_searched_recursively_and_the_out_dir_inside_it_is_left_out(inputs):
    (inputs / ".hidden.png").write_bytes(b"not an image")
    (inputs / "notes.md").write_text("not an input")
    out = inputs / "out"
    res = invoke("batch", inputs, "-o", out, "-j", 1, "-f", "axis")
    assert res.exit_code == 0, res.stderr
    rows = read_manifest(out)
    assert sorted((r["name"], r["shape"]) for r in rows) == sorted(
        [(f"m{k}", "") for k in range(4)]
        + [("deep", "")]
        + [(f"polys.p{k}", f"p{k}") for k in range(3)]
    )
    res = invoke("batch", inputs, "-o", out, "-j", 1, "-f", "axis")  # outputs not read back
    assert res.exit_code == 0, res.stderr
    assert "0 ok, 8 skipped, 0 failed" in res.stdout


@pytest.mark.parametrize(
    ("pattern", "names"),
    [
        ("m[01].png", ["m0", "m1"]),
        ("*.png", ["m0", "m1", "m2", "m3"]),
        ("**/*.png", ["deep", "m0", "m1", "m2", "m3"]),
    ],
)
def test_quoted_globs_are_expanded(inputs, tmp_path, pattern, names):
    out = tmp_path / "out"
    res = invoke("batch", f"{inputs}/{pattern}", "-o", out, "-j", 1, "-f", "axis")
    assert res.exit_code == 0, res.stderr
    assert sorted(r["name"] for r in read_manifest(out)) == names


def test_a_glob_that_matches_nothing_is_one_failure(inputs, tmp_path):
    out = tmp_path / "out"
    res = invoke("batch", f"{inputs}/*.tif", f"{inputs}/m0.png", "-o", out, "-j", 1, "-f", "axis")
    assert res.exit_code == 1
    assert res.stderr.splitlines() == [
        f"medial-denoise: error: {inputs}/*.tif: no file matches this pattern"
    ]
    assert (out / "m0.axis.json").is_file()


@pytest.mark.parametrize("jobs", [1, 2])
def test_one_failing_input_is_one_line_and_the_others_are_written(inputs, tmp_path, jobs):
    write_png(inputs / "empty.png", np.zeros((20, 20), dtype=np.uint8))
    (inputs / "broken.geojson").write_text("{not json")
    out = tmp_path / "out"
    res = invoke("batch", inputs, "-o", out, "-j", jobs, "-f", "axis")
    assert res.exit_code == 1
    lines = res.stderr.splitlines()
    assert len(lines) == 2, res.stderr
    assert any(str(inputs / "empty.png") in line for line in lines)
    assert any(str(inputs / "broken.geojson") in line for line in lines)
    assert all(line.startswith("medial-denoise: error: ") for line in lines)
    assert "Traceback" not in res.stderr
    assert len(list(out.glob("*.axis.json"))) == 8
    rows = {r["input"]: r for r in read_manifest(out)}
    assert rows[str(inputs / "empty.png")]["status"] == "failed"
    assert "no object" in rows[str(inputs / "empty.png")]["error"]
    assert rows[str(inputs / "broken.geojson")]["status"] == "failed"
    assert "8 ok, 0 skipped, 2 failed" in res.stdout
    # The rerun retries the failed tasks only.
    res = invoke("batch", inputs, "-o", out, "-j", jobs, "-f", "axis")
    assert res.exit_code == 1
    assert "0 ok, 8 skipped, 2 failed" in res.stdout
    (inputs / "empty.png").unlink()
    (inputs / "broken.geojson").unlink()
    res = invoke("batch", inputs, "-o", out, "-j", jobs, "-f", "axis")
    assert res.exit_code == 0, res.stderr
    assert "0 ok, 8 skipped, 0 failed" in res.stdout


def _mtimes(out):
    return {p.name: p.stat().st_mtime_ns for p in out.iterdir() if p.name != "manifest.csv"}


def _statuses(out):
    return {r["name"]: r["status"] for r in read_manifest(out)}


def test_a_rerun_redoes_only_what_changed(inputs, tmp_path):
    out = tmp_path / "out"
    args = ["batch", inputs, "-o", out, "-j", 1, "-f", "mask,axis"]
    assert invoke(*args).exit_code == 0
    before = _mtimes(out)
    res = invoke(*args)
    assert res.exit_code == 0, res.stderr
    assert "0 ok, 8 skipped" in res.stdout
    assert _mtimes(out) == before
    assert set(_statuses(out).values()) == {"skipped"}
    # A changed input and a deleted output: those two tasks only.
    write_png(inputs / "m1.png", _square(48, 30, 9))
    (out / "m2.mask.png").unlink()
    res = invoke(*args)
    assert res.exit_code == 0, res.stderr
    assert "2 ok, 6 skipped" in res.stdout
    st = _statuses(out)
    assert {n for n, s in st.items() if s == "ok"} == {"m1", "m2"}
    # Other options: everything again; so does --force.
    assert "8 ok, 0 skipped" in invoke(*args, "-t", "2%").stdout
    assert "0 ok, 8 skipped" in invoke(*args, "-t", "2%").stdout
    assert "8 ok, 0 skipped" in invoke(*args, "-t", "2%", "--force").stdout


def test_manifest_rows_hold_counts_outputs_and_hash(inputs, tmp_path):
    out = tmp_path / "out"
    assert invoke("batch", inputs / "m0.png", "-o", out, "-j", 1, "-f", "mask,axis").exit_code == 0
    (row,) = read_manifest(out)
    axis = json.loads((out / "m0.axis.json").read_text())
    assert row["input"] == str(inputs / "m0.png")
    assert row["outputs"] == "m0.mask.png;m0.axis.json"
    assert int(row["nodes"]) == len(axis["nodes"])
    assert int(row["kept"]) == sum(n["status"] == "kept" for n in axis["nodes"])
    assert int(row["nodes"]) == sum(int(row[k]) for k in ("kept", "restored", "pruned"))
    assert float(row["seconds"]) > 0
    assert len(row["hash"]) == 64


def test_a_cut_last_line_and_stale_temporary_files_are_ignored(inputs, tmp_path):
    out = tmp_path / "out"
    args = ["batch", inputs / "m0.png", inputs / "m1.png", "-o", out, "-j", 1, "-f", "axis"]
    assert invoke(*args).exit_code == 0
    text = (out / "manifest.csv").read_text()
    last = text.splitlines()[-1]
    # As a kill -9 in the middle of appending a row would leave it: m1's row is cut short.
    (out / "manifest.csv").write_text(text + last[: len(last) - 10])
    (out / ".m1.axis.json.abc123_x.tmp").write_text('{"cut')
    m = Manifest(out)
    assert sorted(m.previous) == [(str(inputs / "m0.png"), ""), (str(inputs / "m1.png"), "")]
    res = invoke(*args)
    assert res.exit_code == 0, res.stderr
    assert "0 ok, 2 skipped" in res.stdout
    assert not list(out.glob(".*"))
    assert len(read_manifest(out)) == 2


def test_manifest_rows_of_other_inputs_are_kept(inputs, tmp_path):
    out = tmp_path / "out"
    assert invoke("batch", inputs / "m0.png", "-o", out, "-j", 1, "-f", "axis").exit_code == 0
    assert invoke("batch", inputs / "m1.png", "-o", out, "-j", 1, "-f", "axis").exit_code == 0
    assert [r["name"] for r in read_manifest(out)] == ["m1", "m0"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["batch", "x.png"], "Missing option '--out-dir'"),
        (["batch", "x.png", "-o", "o", "-j", "0"], "0 is not in the range x>=1"),
        (["batch", "x.png", "-o", "o", "-t", "150%"], "not less than 100%"),
    ],
)
def test_usage_errors_exit_2_on_one_line(tmp_path, args, message):
    os.chdir(tmp_path)
    res = invoke(*args)
    assert res.exit_code == 2
    assert len(res.stderr.splitlines()) == 1
    assert message in res.stderr


def test_batch_has_every_option_of_denoise():
    from medial_denoise.cli.batch import batch_command
    from medial_denoise.cli.denoise import denoise_command

    denoise_opts = {o for p in denoise_command.params for o in p.opts}
    assert denoise_opts <= {o for p in batch_command.params for o in p.opts}


def test_a_dead_worker_process_is_replaced_and_its_item_retried(tmp_path):
    items = [1, 2, -1, 3]  # -1 kills its worker the first time (the marker file is absent)
    fn = functools.partial(_die_once, marker=str(tmp_path / "died"))
    got = {}
    for item, outcome in execute(fn, items, jobs=2):
        got[item] = outcome.result()
    assert got == {1: 1, 2: 2, -1: -1, 3: 3}
    assert (tmp_path / "died").is_file()


def test_a_worker_that_dies_every_time_fails_its_item_only_after_a_retry(tmp_path):
    outcomes = dict(execute(_die_once, [-1], jobs=2))
    with pytest.raises(BrokenProcessPool):
        outcomes[-1].result()


def _die_once(item, marker="/nonexistent/dir/marker"):
    if item < 0 and not os.path.exists(marker):
        with contextlib.suppress(OSError):
            open(marker, "w").close()
        os.kill(os.getpid(), signal.SIGKILL)
    return item


def test_kill_9_of_the_batch_leaves_complete_files_and_the_rerun_completes(inputs, tmp_path):
    for k in range(4, 16):
        write_png(inputs / f"m{k}.png", _square(60, 30 + k, 4))
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "medial_denoise.cli", "-q", "batch", str(inputs), "-o", str(out)]
    cmd += ["-j", "2", "-f", "mask,axis"]
    proc = subprocess.Popen(cmd, start_new_session=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        manifest = out / "manifest.csv"
        if manifest.is_file() and len(manifest.read_text().splitlines()) >= 3:
            break
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)  # the batch and its workers, mid-run
    proc.wait()
    for p in out.iterdir():
        if p.name.startswith("."):
            continue  # a temporary file: never a visible output
        if p.suffix == ".png":
            with Image.open(p) as im:
                im.load()
        elif p.suffix == ".json":
            json.loads(p.read_text())
    res = invoke("batch", inputs, "-o", out, "-j", 2, "-f", "mask,axis")
    assert res.exit_code == 0, res.stderr
    statuses = [r["status"] for r in read_manifest(out)]
    assert len(statuses) == 20 and set(statuses) <= {"ok", "skipped"}
    assert "skipped" in statuses
    fresh = tmp_path / "fresh"
    assert invoke("batch", inputs, "-o", fresh, "-j", 1, "-f", "mask,axis").exit_code == 0
    assert files_of(out) == files_of(fresh)


def test_manifest_row_parse_rejects_cut_rows():
    row = ManifestRow("a.png", "", "a", "ok", hash="f" * 64)
    values = list(dataclasses.astuple(row))
    assert ManifestRow.parse(values) == row
    assert ManifestRow.parse(values[:-1]) is None
    assert ManifestRow.parse(values[:-1] + ["f" * 63]) is None
    assert ManifestRow.parse(values[:3] + ["done"] + values[4:]) is None


_NODE_ARRAYS = (
    "centers radii triangle_areas subtree_areas parents objects status gradients protected "
    "triangles neighbors samples sample_objects object_areas roots object_spacings "
    "object_thresholds"
).split()


@pytest.mark.parametrize("kind", ["mask", "geometry"])
def test_result_round_trips_through_pickle(kind):
    mask = _square(48, 24, 5) > 0
    shape = mask if kind == "mask" else shapely.box(0, 0, 6, 2).union(shapely.box(5, 0, 6, 5))
    res = md.denoise(shape, threshold=0.01)
    back = pickle.loads(pickle.dumps(res))
    assert back == res
    for name in _NODE_ARRAYS:
        a, b = getattr(res, name), getattr(back, name)
        assert a.dtype == b.dtype and np.array_equal(a, b), name
        assert b.flags.writeable == a.flags.writeable, name  # read-only stays read-only
    assert back.options == res.options
    assert back.unprocessed == res.unprocessed
    assert len(back.loops) == len(res.loops)
    for lx, ly in zip(res.loops, back.loops, strict=True):
        assert all(np.array_equal(x, y) for x, y in zip(lx, ly, strict=True))
    if kind == "mask":
        assert np.array_equal(back.mask, res.mask)
    assert shapely.to_wkb(back.geometry) == shapely.to_wkb(res.geometry)


@pytest.fixture(scope="module")
def dask_scheduler():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address="127.0.0.1:0",  # None still asks for port 8787
    ) as cluster:
        yield cluster.scheduler_address


def test_dask_writes_the_same_bytes_as_denoise(inputs, denoise_files, tmp_path, dask_scheduler):
    out = tmp_path / "dask"
    res = invoke(
        "batch", *all_inputs(inputs), "-o", out, "--scheduler", dask_scheduler, "-f", FORMATS,
        "-t", "1%",
    )  # fmt: skip
    assert res.exit_code == 0, res.stderr
    assert files_of(out) == denoise_files
    assert "8 ok, 0 skipped, 0 failed" in res.stdout


def test_dask_failures_are_isolated_too(inputs, tmp_path, dask_scheduler):
    write_png(inputs / "empty.png", np.zeros((20, 20), dtype=np.uint8))
    out = tmp_path / "dask"
    res = invoke("batch", inputs, "-o", out, "--scheduler", dask_scheduler, "-f", "axis")
    assert res.exit_code == 1
    (line,) = res.stderr.splitlines()
    assert line.startswith(f"medial-denoise: error: {inputs / 'empty.png'}: ")
    assert "no object" in line
    assert "8 ok, 0 skipped, 1 failed" in res.stdout


def test_an_unreachable_scheduler_is_one_line(tmp_path, inputs):
    pytest.importorskip("distributed")
    import dask

    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        res = invoke(
            "batch", inputs / "m0.png", "-o", tmp_path / "o", "--scheduler", "tcp://127.0.0.1:9"
        )
    assert res.exit_code == 1
    assert len(res.stderr.splitlines()) == 1, res.stderr
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in res.stderr
    assert not (tmp_path / "o" / "manifest.csv").exists()  # it was left with a header only


class _Unpicklable(Exception):
    def __init__(self, message, *, code):
        super().__init__(message)
        self.code = code


def _sqrt_or_fail(x):
    if x % 7 == 3:
        raise ValueError(f"bad item {x}")
    if x == 50:
        raise _Unpicklable("no way back", code=1)  # keyword-only: fails to unpickle
    return int(x**0.5)


def test_dask_chunks_small_items_and_keeps_each_outcome_apart(dask_scheduler):
    from medial_denoise.batch.executors import chunk_size

    items = list(range(200))
    assert chunk_size(len(items), 2) > 1  # the items really travel in chunks
    got = {}
    for item, outcome in execute(_sqrt_or_fail, items, scheduler=dask_scheduler):
        try:
            got[item] = outcome.result()
        except ValueError as exc:
            got[item] = str(exc)
        except RuntimeError as exc:
            got[item] = f"runtime: {exc}"
    assert sorted(got) == items
    for x in items:
        if x % 7 == 3:
            assert got[x] == f"bad item {x}"
        elif x == 50:
            assert got[x] == "runtime: _Unpicklable: no way back"
        else:
            assert got[x] == int(x**0.5)


@pytest.mark.parametrize(
    ("n", "threads", "want"), [(0, 2, 1), (31, 2, 1), (64, 2, 2), (1400, 2, 16), (100, 0, 6)]
)
def test_chunk_size_keeps_about_16_tasks_per_thread(n, threads, want):
    from medial_denoise.batch.executors import chunk_size

    assert chunk_size(n, threads) == want

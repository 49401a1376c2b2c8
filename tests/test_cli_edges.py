"""The command line at the edges of the file system and the shell.

Output folders that cannot be used, a stdout that cannot be written, SIGTERM mid-run: each is
one line on stderr, no traceback, the usual exit status, and only complete files left.
"""

import csv
import json
import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from test_cli import executable, files, invoke, save_png, spur_mask

COMMANDS = {
    "denoise": ["denoise", "{inputs}", "-o", "{out}", "-f", "mask"],
    "batch": ["batch", "{inputs}", "-o", "{out}", "-f", "mask", "-j", "1"],
    "demo": ["demo", "-o", "{out}"],
}


def command(name, inputs, out):
    """The arguments of subcommand `name` on `inputs` (a list of paths) into `out`."""
    args = []
    for arg in COMMANDS[name]:
        if arg == "{inputs}":
            args += [str(p) for p in inputs]
        else:
            args.append(arg.replace("{out}", str(out)))
    return args


@pytest.fixture
def pngs(tmp_path):
    return [save_png(tmp_path / f"rect{i}.png", spur_mask()) for i in range(2)]


def unusable_folder(tmp_path, kind):
    """An --out-dir that can be neither used nor created, and the path the error names."""
    if kind == "under a file":
        (tmp_path / "afile").write_text("not a folder\n")
        return tmp_path / "afile" / "sub", tmp_path / "afile"
    if kind == "deep under a file":
        (tmp_path / "afile").write_text("not a folder\n")
        return tmp_path / "afile" / "a" / "b", tmp_path / "afile"
    if kind == "broken symlink":
        (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
        return tmp_path / "dangling", tmp_path / "dangling"
    raise AssertionError(kind)


@pytest.mark.parametrize("name", ["denoise", "demo"])
@pytest.mark.parametrize("kind", ["under a file", "deep under a file", "broken symlink"])
def test_an_output_folder_that_cannot_be_created_is_one_line_naming_it(pngs, tmp_path, name, kind):
    out, culprit = unusable_folder(tmp_path, kind)
    before = files(tmp_path)
    result = invoke(*command(name, pngs, out))
    assert result.exit_code == 1
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"medial-denoise: error: {out}: cannot use it as the output folder")
    assert str(culprit) in line and "rect" not in line
    assert result.stdout == ""
    assert files(tmp_path) == before


@pytest.mark.parametrize("name", ["denoise", "demo"])
def test_a_read_only_parent_is_one_line_naming_the_folder(pngs, tmp_path, name, monkeypatch):
    # Root writes anywhere whatever the mode, so the refusal is simulated where it is asked.
    ro = tmp_path / "ro"
    ro.mkdir()
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda p, m, **kw: Path(p) != ro and real_access(p, m))
    result = invoke(*command(name, pngs, ro / "sub"))
    assert result.exit_code == 1
    (line,) = result.stderr.splitlines()
    assert line == (
        f"medial-denoise: error: {ro / 'sub'}: cannot use it as the output folder "
        f"({ro} is not writable)"
    )
    assert files(ro) == []


@pytest.mark.parametrize("depth", [0, 1, 3])
def test_a_missing_output_folder_is_still_created(pngs, tmp_path, depth):
    out = tmp_path.joinpath("out", *["sub"] * depth)
    result = invoke("denoise", pngs[0], "-o", out, "-f", "mask")
    assert result.exit_code == 0, result.stderr
    assert files(out) == ["rect0.mask.png"]


# --- a stdout that cannot be written ------------------------------------------------------


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
@pytest.mark.parametrize(
    "args",
    [
        ["denoise", "{png}", "-o", "{out}", "-f", "mask"],
        ["batch", "{png}", "-o", "{out}", "-f", "mask", "-j", "1"],
        ["denoise", "--help"],
        ["--version"],
    ],
    ids=["denoise", "batch", "help", "version"],
)
def test_stdout_on_a_full_disk_is_one_line_and_status_1(pngs, tmp_path, args):
    args = [a.replace("{png}", str(pngs[0])).replace("{out}", str(tmp_path / "o")) for a in args]
    with open("/dev/full", "w") as full:
        run = subprocess.run(
            [executable(), *args], stdout=full, stderr=subprocess.PIPE, text=True, check=False
        )
    assert run.returncode == 1
    assert run.stderr.splitlines() == ["medial-denoise: error: No space left on device"]


@pytest.mark.parametrize(
    "args",
    [
        ["denoise", "{png}", "-o", "{out}", "-f", "mask"],
        ["batch", "{png}", "-o", "{out}", "-f", "mask", "-j", "1"],
        ["demo", "-o", "{out}"],
        ["denoise", "--help"],
    ],
    ids=["denoise", "batch", "demo", "help"],
)
def test_a_pipe_closed_early_is_quiet_and_the_files_are_written(pngs, tmp_path, args):
    # 'medial-denoise ... | head -1': the reader has gone before the listing is printed.
    out = tmp_path / "o"
    args = [a.replace("{png}", str(pngs[0])).replace("{out}", str(out)) for a in args]
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        run = subprocess.run(
            [executable(), *args], stdout=write_end, stderr=subprocess.PIPE, text=True, check=False
        )
    finally:
        os.close(write_end)
    assert run.returncode == 1
    assert run.stderr == ""
    if "--help" not in args:
        assert files(out) and not [f for f in files(out) if f.endswith(".tmp")]


# --- SIGTERM mid-run ----------------------------------------------------------------------


def slow_pngs(folder, n):
    """`n` masks that take about a second each: a disc under 2 % of random specks."""
    folder.mkdir()
    rng = np.random.default_rng(0)
    yy, xx = np.mgrid[:400, :400]
    disc = (yy - 200) ** 2 + (xx - 200) ** 2 < 160**2
    paths = []
    for i in range(n):
        mask = disc | (rng.random(disc.shape) < 0.02)
        paths.append(folder / f"s{i}.png")
        Image.fromarray(np.where(mask, 255, 0).astype(np.uint8)).save(paths[-1])
    return paths


def terminate_once_written(args, out, *, signum=signal.SIGTERM, timeout=120, preexec_fn=None):
    """Run the command, send `signum` once its first file is written; return the run.

    The command starts with `signum` at its default disposition (unless `preexec_fn` says
    otherwise): a test run itself under ``nohup`` (as a CI job may be) would otherwise pass
    SIGHUP on ignored, and the command rightly keeps it ignored.
    """
    if preexec_fn is None:

        def preexec_fn():
            signal.signal(signum, signal.SIG_DFL)

    proc = subprocess.Popen(
        [executable(), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=preexec_fn,
    )
    deadline = time.monotonic() + timeout
    while not (out.exists() and any(p.suffix == ".png" for p in out.iterdir())):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "no file written in time"
        time.sleep(0.05)
    proc.send_signal(signum)
    stdout, stderr = proc.communicate(timeout=timeout)
    return proc.returncode, stdout, stderr


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP], ids=["TERM", "HUP"])
@pytest.mark.parametrize("name", ["denoise", "batch"])
def test_a_stop_signal_stops_as_ctrl_c_does(tmp_path, name, signum):
    inputs = slow_pngs(tmp_path / "in", 8)
    out = tmp_path / "out"
    code, stdout, stderr = terminate_once_written(command(name, inputs, out), out, signum=signum)
    assert code == 128 + signum
    (line,) = stderr.splitlines()
    left = files(out)
    assert not [f for f in left if f.startswith(".") or f.endswith(".tmp")]
    written = sorted(f for f in left if f != "manifest.csv")
    assert 0 < len(written) < len(inputs)
    if name == "denoise":  # the files written are listed, as after Ctrl-C
        listed = sorted(Path(p).name for p in stdout.splitlines())
    else:  # the manifest's rows name files that are there, complete
        with open(out / "manifest.csv", newline="") as fh:
            rows = list(csv.DictReader(fh))
        assert all(r["status"] == "ok" for r in rows)
        listed = sorted(f for r in rows for f in r["outputs"].split(";"))
    assert set(listed) <= set(written)
    s = "" if len(listed) == 1 else "s"
    assert line == f"medial-denoise: interrupted; {len(listed)} file{s} written before that"
    for f in listed:
        with Image.open(out / f) as image:
            assert image.size == (400, 400)


def test_an_ignored_sigterm_stays_ignored(tmp_path):
    # nohup and some supervisors start a command with a signal ignored: it must stay so.
    inputs = slow_pngs(tmp_path / "in", 2)
    out = tmp_path / "out"
    code, stdout, stderr = terminate_once_written(
        command("denoise", inputs, out),
        out,
        preexec_fn=lambda: signal.signal(signal.SIGTERM, signal.SIG_IGN),
    )
    assert code == 0, stderr
    assert sorted(Path(p).name for p in stdout.splitlines()) == ["s0.mask.png", "s1.mask.png"]


# --- long file names ----------------------------------------------------------------------


def stem_of(size, char):
    """A file stem of `size` bytes in UTF-8 made of `char` (one or two bytes)."""
    width = len(char.encode())
    assert size % width == 0
    return char * (size // width)


@pytest.mark.parametrize("char", ["a", "é"])
@pytest.mark.parametrize("name", ["denoise", "batch"])
def test_an_output_name_of_255_bytes_is_written(tmp_path, char, name):
    # STEM.mask.png is exactly 255 bytes, the longest name most file systems take; the
    # temporary file beside it has a longer name unless its prefix is cut.
    stem = stem_of(255 - len(".mask.png"), char)
    png = save_png(tmp_path / f"{stem}.png", spur_mask())
    out = tmp_path / "out"
    result = invoke(*command(name, [png], out))
    assert result.exit_code == 0, result.stderr
    assert [f for f in files(out) if f != "manifest.csv"] == [f"{stem}.mask.png"]


@pytest.mark.parametrize("char", ["a", "é"])
def test_an_output_name_too_long_is_one_line_naming_it(tmp_path, char):
    stem = stem_of(256 - len(".mask.png") + (len(char.encode()) - 1), char)
    target = save_png(tmp_path / f"{stem}.png", spur_mask())
    out = tmp_path / "out"
    result = invoke("denoise", target, "-o", out, "-f", "mask")
    assert result.exit_code == 1
    (line,) = result.stderr.splitlines()
    size = len(f"{stem}.mask.png".encode())
    assert line.endswith(  # the output's name, not a .tmp one
        f"{out / stem}.mask.png: the file name is too long ({size} bytes; its file system "
        "takes at most 255)"
    )
    assert files(out) == []


@pytest.mark.parametrize("size", [200, 246, 255])
@pytest.mark.parametrize("char", ["a", "é", "漢"])
def test_a_staged_file_fits_and_is_recognised_as_a_leftover(tmp_path, size, char):
    from medial_denoise._atomic import stage_bytes
    from medial_denoise.cli.batch import _STALE

    width = len(char.encode())
    stem = char * ((size - len(".mask.png")) // width)
    path = tmp_path / f"{stem}.mask.png"
    tmp = stage_bytes(path, b"data")
    assert len(os.fsencode(tmp.name)) <= 255
    assert tmp.name.startswith(".") and tmp.name.endswith(".tmp") and _STALE.match(tmp.name)
    assert tmp.read_bytes() == b"data" and not path.exists()


# --- batch into its input's own folder -----------------------------------------------------


@pytest.mark.parametrize(
    ("pattern", "out_name"),
    [("in", "in"), ("in/*.png", "in"), ("in/**/*.png", "in/out"), ("in", "in/out")],
)
def test_a_batch_rerun_into_its_input_folder_reads_no_output_back(tmp_path, pattern, out_name):
    folder = tmp_path / "in"
    folder.mkdir()
    for i in range(2):
        save_png(folder / f"rect{i}.png", spur_mask())
    out = tmp_path / out_name
    args = ["batch", str(tmp_path / pattern), "-o", out, "-f", "mask,skeleton", "-j", "1"]
    first = invoke(*args)
    assert first.exit_code == 0, first.stderr
    after_first = files(out)
    assert [f for f in after_first if f.endswith(".png") and "." in f[:-4]] == [
        "rect0.mask.png", "rect0.skeleton.png", "rect1.mask.png", "rect1.skeleton.png",
    ]  # fmt: skip
    for _ in range(2):
        again = invoke(*args)
        assert again.exit_code == 0, again.stderr
        assert again.stdout.startswith("batch: 0 ok, 2 skipped, 0 failed;")
        assert files(out) == after_first


# --- view's own errors ---------------------------------------------------------------------


def test_view_with_no_readable_input_says_so_in_the_usual_form(tmp_path):
    result = invoke("view", tmp_path / "nope.png", "--no-browser")
    assert result.exit_code == 1
    assert result.stderr.splitlines()[-1] == "medial-denoise: error: no input could be read"
    assert "Error:" not in result.stderr


def test_view_on_a_busy_port_says_so_in_the_usual_form(pngs):
    import socket

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        result = invoke("view", pngs[0], "--no-browser", "--port", port)
    assert result.exit_code == 1
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"medial-denoise: error: cannot listen on 127.0.0.1:{port}: ")


# --- --formats repeated ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("args", "suffixes"),
    [
        (["-f", "mask", "-f", "axis"], [".axis.json", ".mask.png"]),
        (["-f", "axis", "-f", "mask,axis"], [".axis.json", ".mask.png"]),
        (["-f", "svg", "-f", " svg ,branches", "-f", "svg"], [".branches.csv", ".svg"]),
        (["-f", "mask"], [".mask.png"]),
    ],
)
@pytest.mark.parametrize("name", ["denoise", "batch"])
def test_repeated_formats_are_all_written(pngs, tmp_path, args, suffixes, name):
    out = tmp_path / "out"
    extra = ["-j", "1"] if name == "batch" else []
    result = invoke(name, pngs[0], "-o", out, *args, *extra)
    assert result.exit_code == 0, result.stderr
    assert [f for f in files(out) if f != "manifest.csv"] == [f"rect0{s}" for s in suffixes]


@pytest.mark.parametrize("value", ["", ",", " , "])
def test_a_repeated_formats_with_an_empty_value_is_a_usage_error(pngs, tmp_path, value):
    result = invoke("denoise", pngs[0], "-o", tmp_path / "out", "-f", "mask", "-f", value)
    assert result.exit_code == 2
    (line,) = result.stderr.splitlines()
    assert "no format given" in line
    assert files(tmp_path / "out") == []


@pytest.mark.parametrize("command_name", ["denoise", "batch"])
def test_a_file_name_that_is_not_utf8_is_written_inside_as_u_fffd(tmp_path, command_name):
    """A Latin-1 name ('caf\\xe9.png') failed every text output with an internal
    UnicodeEncodeError; the files keep the input's bytes in their names."""
    import json
    import xml.etree.ElementTree as ET

    pyogrio = pytest.importorskip("pyogrio")
    folder = os.fsencode(tmp_path)
    png = os.fsdecode(folder + b"/caf\xe9.png")
    save_png(Path(png), spur_mask())
    out = tmp_path / "out"
    where = ["-o", out] if command_name == "denoise" else ["--out-dir", out]
    result = invoke(command_name, png, *where, "-f", "all")
    assert result.exit_code == 0, result.output
    stem = os.fsencode(out) + b"/caf\xe9"
    for suffix in (b".mask.png", b".axis.json", b".axis.geojson", b".svg", b".gpkg"):
        assert os.path.isfile(stem + suffix), suffix
    doc = json.loads(Path(os.fsdecode(stem + b".axis.json")).read_bytes().decode("utf-8"))
    assert doc["source"].endswith("caf\ufffd.png")
    ET.fromstring(Path(os.fsdecode(stem + b".svg")).read_bytes())
    plain = tmp_path / "plain.gpkg"  # GDAL takes UTF-8 paths only
    plain.write_bytes(Path(os.fsdecode(stem + b".gpkg")).read_bytes())
    assert len(pyogrio.read_dataframe(plain, layer="shapes")) == 1
    if command_name == "batch":  # the manifest names the input by its bytes, and a rerun
        assert folder + b"/caf\xe9.png" in (out / "manifest.csv").read_bytes()
        again = invoke(command_name, png, *where, "-f", "all")
        assert again.exit_code == 0 and "skipped" in (out / "manifest.csv").read_text(
            errors="replace"
        )


@pytest.mark.parametrize("name", ["denoise", "batch"])
def test_a_stop_just_after_a_file_is_staged_leaves_no_staged_file(pngs, tmp_path, name,
                                                                 monkeypatch):  # fmt: skip
    """A stop between staging a file and its writer holding it left ``.NAME.RANDOM.tmp``
    (a batch stopped by SIGTERM left one in one run of the signal test)."""
    import medial_denoise._atomic as atomic

    real = atomic.stage_bytes

    def stage_then_stop(path, data):
        real(path, data)
        raise KeyboardInterrupt

    monkeypatch.setattr(atomic, "stage_bytes", stage_then_stop)
    out = tmp_path / "out"
    result = invoke(*command(name, pngs, out))
    assert result.exit_code == 130
    assert not [f for f in files(out) if f.startswith(".") or f.endswith(".tmp")]


@pytest.mark.parametrize("command_name", ["denoise", "batch"])
def test_a_name_the_file_system_cannot_encode_is_one_line(tmp_path, command_name):
    # Under a plain POSIX locale (no UTF-8 coercion), file names are ASCII: a feature named
    # by --id-field 'Zürich' failed with an internal UnicodeEncodeError.
    feature = {
        "type": "Feature",
        "properties": {"name": "Zürich"},
        "geometry": {
            "type": "Polygon",
            "coordinates": [[[8.5, 47.3], [8.6, 47.3], [8.6, 47.4], [8.5, 47.4], [8.5, 47.3]]],
        },
    }
    path = tmp_path / "lakes.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": [feature]}))
    out = tmp_path / "out"
    env = dict(os.environ, LC_ALL="POSIX", PYTHONCOERCECLOCALE="0", PYTHONUTF8="0")
    args = [command_name, str(path), "--id-field", "name", "-o", str(out), "-f", "mask"]
    run = subprocess.run(
        [executable(), *args], capture_output=True, env=env, text=True, errors="replace",
        check=False,
    )  # fmt: skip
    assert run.returncode == 1
    lines = [t for t in run.stderr.splitlines() if "error" in t]
    assert len(lines) == 1 and "cannot be written in this system's encoding" in lines[0]
    assert "internal error" not in run.stderr and "Traceback" not in run.stderr
    assert not [f for f in files(out) if f.endswith(".png") or f.endswith(".tmp")]

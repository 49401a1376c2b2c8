"""The command line at the edges of the file system and the shell.

Output folders that cannot be used, a stdout that cannot be written, SIGTERM mid-run: each is
one line on stderr, no traceback, the usual exit status, and only complete files left.
"""

import os
import subprocess
from pathlib import Path

import pytest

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

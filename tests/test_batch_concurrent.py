"""Two batches into one output folder: the second is refused, nothing of the first is lost.

Without a lock, a second batch started into a folder a first one was writing removed the
first's temporary files as left by an interrupted run (a task of the first failed with
``[Errno 2] No such file or directory: 'OUT/.NAME.mask.png.XXXX.tmp'``, or the second failed
at once on the first's manifest rewrite), and the two manifest rewrites lost rows.
"""

import csv

import numpy as np
import pytest
from PIL import Image

from medial_denoise.batch import Manifest, ManifestRow
from test_batch import invoke


@pytest.fixture
def folder(tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    for k in range(3):
        m = np.zeros((40, 40), dtype=np.uint8)
        m[5 : 25 + k, 5:30] = 255
        Image.fromarray(m).save(src / f"m{k}.png")
    return src


def rows(out):
    with open(out / "manifest.csv", newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("jobs", [1, 2])
def test_a_second_batch_into_a_folder_in_use_is_refused_and_writes_nothing(folder, tmp_path, jobs):
    out = tmp_path / "out"
    running = Manifest(out)  # a batch in progress
    running.start()
    running.record(ManifestRow("x.png", "", "x", "failed", error="x.png: no such file"))
    tmp = out / ".x.mask.png.abc123.tmp"  # one of its outputs being written
    tmp.write_bytes(b"partial")
    try:
        res = invoke("batch", folder, "-o", out, "-j", jobs, "-f", "mask")
        assert res.exit_code == 1
        assert res.stderr.strip().splitlines() == [
            f"medial-denoise: error: {out}: cannot use it as the output folder "
            "(another batch is writing into it)"
        ]
        assert tmp.read_bytes() == b"partial"
        assert sorted(p.name for p in out.iterdir()) == [tmp.name, "manifest.csv"]
    finally:
        running.finish()
    tmp.unlink()
    res = invoke("batch", folder, "-o", out, "-j", jobs, "-f", "mask")  # free again
    assert res.exit_code == 0, res.stderr
    assert sorted((r["input"], r["status"]) for r in rows(out)) == [
        *[(str(folder / f"m{k}.png"), "ok") for k in range(3)],
        ("x.png", "failed"),
    ]


@pytest.mark.parametrize("jobs", [1, 2])
def test_a_batch_keeps_the_rows_of_one_that_ended_after_it_was_set_up(folder, tmp_path, jobs):
    out = tmp_path / "out"
    late = Manifest(out)  # read the (absent) manifest before the other batch ran
    assert invoke("batch", folder, "-o", out, "-j", jobs, "-f", "mask").exit_code == 0
    late.start()
    late.record(ManifestRow("x.png", "", "x", "failed", error="x.png: no such file"))
    late.finish()
    assert sorted((r["input"], r["status"]) for r in rows(out)) == [
        *[(str(folder / f"m{k}.png"), "ok") for k in range(3)],
        ("x.png", "failed"),
    ]

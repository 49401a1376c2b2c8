"""libtiff's own stderr lines on damaged TIFFs end up in the reader's one-line error."""

import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from medial_denoise._cstderr import captured_c_stderr
from medial_denoise.errors import ReadError
from medial_denoise.io.read_image import read_image_mask


def _mask():
    m = np.zeros((48, 64), dtype=np.uint8)
    m[8:40, 10:54] = 255
    m[20:28, 24:40] = 0
    return m


def _tiff(tmp_path, compression):
    path = tmp_path / f"{compression}.tif"
    Image.fromarray(_mask()).save(path, compression=compression)
    return path


def _damage_strip(path):
    """Overwrite the middle of the (only) strip's compressed bytes."""
    with Image.open(path) as im:
        start, length = im.tag_v2[273][0], im.tag_v2[279][0]
    data = bytearray(path.read_bytes())
    mid = start + length // 2
    data[mid : mid + 4] = b"\xff\x00\xff\x00"
    path.write_bytes(bytes(data))
    return path


def test_intact_compressed_tiff_reads_back_without_messages(tmp_path):
    path = _tiff(tmp_path, "tiff_deflate")
    with captured_c_stderr() as lines:
        mask = read_image_mask(path)
    assert np.array_equal(mask, _mask() != 0)
    assert lines == []


@pytest.mark.parametrize("compression", ["tiff_deflate", "tiff_lzw"])
def test_damaged_strip_is_one_read_error(tmp_path, compression):
    path = _damage_strip(_tiff(tmp_path, compression))
    with captured_c_stderr() as outer:
        with pytest.raises(ReadError) as info:
            read_image_mask(path)
    message = str(info.value)
    assert str(path) in message and "\n" not in message
    # Nothing reached descriptor 2 past the reader: libtiff's lines went into the message.
    assert outer == []


def test_cli_prints_one_line_and_writes_nothing(tmp_path):
    path = _damage_strip(_tiff(tmp_path, "tiff_deflate"))
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "medial_denoise.cli", "denoise", str(path), "--out-dir", str(out)],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONWARNINGS": "error"},
        timeout=120,
    )
    assert proc.returncode == 1
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "libtiff:" in lines[0] and str(path) in lines[0]
    assert not out.exists() or not any(out.iterdir())


def test_capture_restores_descriptor_2_after_an_exception():
    before = os.fstat(2)
    with pytest.raises(KeyError), captured_c_stderr():
        raise KeyError("x")
    after = os.fstat(2)
    assert (before.st_dev, before.st_ino) == (after.st_dev, after.st_ino)


@pytest.mark.parametrize(
    "line, libtiff",
    [
        ("ZIPDecode: Decoding error at scanline 0, incorrect data check.", True),
        ("TIFFFetchNormalTag: Incorrect count for XResolution; tag ignored", True),
        ("JPEGLib: Unsupported marker type 0x52.", True),
        ("/x/y.py:3: UserWarning: something else", False),
        ("INFO:medial_denoise.io:thresholded at mid-grey", False),
    ],
)
def test_only_libtiff_lines_go_into_the_message(line, libtiff, capfd):
    from medial_denoise.io.read_image import _c_note

    lines = [line]
    note = _c_note(lines)
    assert bool(note) is libtiff
    assert lines == ([line] if libtiff else [])
    # A line that is not libtiff's (another thread's output) is given back to stderr.
    assert (line in capfd.readouterr().err) is not libtiff


def test_file_named_lines_are_libtiff_lines():
    from medial_denoise.io.read_image import _c_note

    assert _c_note(["tempfile.tif: Using code not yet in table."]).startswith("; libtiff: ")

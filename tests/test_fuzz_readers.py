"""Fuzzing of every reader: a short seeded run of benchmarks/fuzz_readers.py, and regressions.

A mutated file must give a result or a ``MedialDenoiseError``: never another exception, a
foreign warning, a hang or a huge allocation. The regression inputs below are the smallest
forms of what the longer fuzzing runs found (see BENCHMARKS.md, "Fuzzing the readers").
"""

import importlib.util
import io
import json
import pathlib
import warnings

import numpy as np
import pytest
from PIL import Image

import medial_denoise as md
from medial_denoise.errors import DroppedPartsWarning, InputError, ReadError
from medial_denoise.io import read_inputs

ROOT = pathlib.Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("fuzz_readers", ROOT / "benchmarks/fuzz_readers.py")
fuzz_readers = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(fuzz_readers)

#: Headroom of address space for one run: far above what these small inputs need.
MEMORY_CAP = 2 * 2**30


@pytest.fixture
def capped():
    with fuzz_readers.address_space_cap(MEMORY_CAP):
        yield


def test_seed_corpus_is_read_and_denoised(tmp_path, capped):
    # The harness is only meaningful if the unmutated seeds all succeed.
    for kind, seeds in fuzz_readers.seed_corpus().items():
        for i, data in enumerate(seeds):
            path = tmp_path / f"seed{i}{fuzz_readers.EXTENSION[kind]}"
            path.write_bytes(data)
            assert fuzz_readers.run_one(path) == ("ok", ""), (kind, i)


@pytest.mark.parametrize("kind", fuzz_readers.KINDS)
def test_short_seeded_fuzz_run_finds_nothing(kind, tmp_path):
    summary = fuzz_readers.fuzz(60, seed=20260, kinds=(kind,), workdir=tmp_path, seconds=10)
    counts = summary["outcomes"][kind]
    assert counts["ok"] + counts["refused"] + counts["finding"] == 60
    assert counts["refused"] > 0  # the mutations do damage the files
    findings = {key: n for key, (n, _, _) in summary["findings"].items()}
    assert not findings, findings


def test_mutation_is_deterministic():
    data = fuzz_readers.seed_corpus()["png"][0]
    a = [fuzz_readers.mutate(data, np.random.default_rng(5)) for _ in range(3)]
    b = [fuzz_readers.mutate(data, np.random.default_rng(5)) for _ in range(3)]
    assert a == b and a[0] != data


# --- regressions: .npy ------------------------------------------------------------------------


def npy_bytes(arr):
    buf = io.BytesIO()
    np.save(buf, arr)
    return buf.getvalue()


SQUARE = np.zeros((6, 7), dtype=bool)
SQUARE[1:4, 2:5] = True


def damaged_npy(old, new):
    data = npy_bytes(SQUARE)
    assert old in data
    return data.replace(old, new, 1)


NPY_CASES = {
    # A header dict left open: numpy's Python 2 fallback raised tokenize.TokenError.
    "token-error": (damaged_npy(b"}", b" "), "cannot read the NumPy array"),
    "not-a-dict": (damaged_npy(b"{'descr'", b"['descr'"), "cannot read the NumPy array"),
    "bad-dtype": (damaged_npy(b"'|b1'", b"'|q9'"), "cannot read the NumPy array"),
    "object-dtype": (damaged_npy(b"'|b1'", b"'|O' "), "Python objects"),
    "complex-dtype": (damaged_npy(b"'|b1'", b"'<c8'"), "boolean or numeric"),
    "negative-shape": (damaged_npy(b"(6, 7)", b"(-6, 7)"), "expected a 2D array"),
    "3d-shape": (damaged_npy(b"(6, 7)", b"(6,7,1)"), "expected a 2D array"),
    # A 42-byte payload claiming 10^14 elements: refused before anything is allocated.
    "huge-shape": (damaged_npy(b"(6, 7)", b"(10000000, 9999999)"), "the header claims"),
    "short-data": (npy_bytes(SQUARE)[:-5], "the header claims"),
    "bad-version": (damaged_npy(b"NUMPY\x01", b"NUMPY\x07"), "unsupported .npy format"),
}


@pytest.mark.parametrize("name", sorted(NPY_CASES))
def test_damaged_npy_is_a_read_error(name, tmp_path, capped):
    data, message = NPY_CASES[name]
    path = tmp_path / "a.npy"
    path.write_bytes(data)
    with pytest.raises(ReadError, match=message) as info:
        read_inputs(path)
    text = str(info.value)
    assert text.startswith(str(path)) and "\n" not in text


def test_npy_header_parsed_by_the_python2_fallback_still_loads(tmp_path):
    # numpy warns (UserWarning) when it needs its fallback; the file itself is fine.
    data = damaged_npy(b"'shape': (6, 7), }", b"'shape': (6L,7L),}")
    path = tmp_path / "a.npy"
    path.write_bytes(data)
    (shape,) = read_inputs(path)
    np.testing.assert_array_equal(shape.data, SQUARE)


# --- regressions: images ----------------------------------------------------------------------


def test_decompression_bomb_warning_is_a_read_error(tmp_path, monkeypatch):
    # Between MAX_IMAGE_PIXELS and twice that, Pillow only warns and decodes the bomb.
    path = tmp_path / "big.png"
    Image.fromarray(np.eye(40, dtype=np.uint8) * 255).save(path)
    monkeypatch.setattr(Image, "MAX_IMAGE_PIXELS", 1000)  # 1600 pixels: warning range
    with pytest.raises(ReadError, match="decompression bomb") as info:
        read_inputs(path)
    assert "\n" not in str(info.value)
    monkeypatch.setattr(Image, "MAX_IMAGE_PIXELS", 500)  # beyond twice the limit: an error
    with pytest.raises(ReadError, match="decompression bomb"):
        read_inputs(path)


def test_small_png_claiming_a_huge_size_is_refused(tmp_path, capped):
    import struct
    import zlib

    # A valid 1-bit PNG header claiming 60000 x 60000 pixels, with a few bytes of data.
    ihdr = struct.pack(">IIBBBBB", 60000, 60000, 1, 0, 0, 0, 0)

    def chunk(tag, body):
        return (
            struct.pack(">I", len(body)) + tag + body + struct.pack(">I", zlib.crc32(tag + body))
        )

    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 64))
    path = tmp_path / "bomb.png"
    path.write_bytes(data + chunk(b"IEND", b""))
    with pytest.raises(ReadError, match="decompression bomb"):
        read_inputs(path)


def test_png_chunk_claiming_four_gib_is_a_read_error(tmp_path, capped):
    import struct

    # Found by the fuzzer: Pillow reads the rest of a chunk at once, so a damaged IDAT
    # length of 4 GiB raised MemoryError (under the address-space cap) after decoding.
    buf = io.BytesIO()
    Image.fromarray(SQUARE.astype(np.uint8) * 255).save(buf, format="PNG")
    data = buf.getvalue()
    at = data.index(b"IDAT") - 4
    path = tmp_path / "a.png"
    path.write_bytes(data[:at] + struct.pack(">I", 0xFFFFFF00) + data[at + 4 :])
    with pytest.raises(ReadError, match="cannot decode the image"):
        read_inputs(path)


def tiff_bytes():
    buf = io.BytesIO()
    Image.fromarray(SQUARE.astype(np.uint8) * 255).save(buf, format="TIFF")
    return bytearray(buf.getvalue())


def tiff_entries(data):
    """(offset, tag) of each entry of the first IFD of a little-endian TIFF."""
    ifd = int.from_bytes(data[4:8], "little")
    n = int.from_bytes(data[ifd : ifd + 2], "little")
    entries = [ifd + 2 + 12 * i for i in range(n)]
    return [(e, int.from_bytes(data[e : e + 2], "little")) for e in entries]


# A mutated LZW TIFF (seed 3 of the fuzzer): Pillow raised TypeError("Missing dimensions").
TIFF_WITHOUT_DIMENSIONS = bytes.fromhex(
    "49492a006c000000800020503824160d0784426150b864361d0f81bfe25138a4561f158c45223168"
    "2c663d1b8d4763d189044e0d239240a53048e495ff2e97c8a4d2c90c365b2a9ac326e009dc2a773d"
    "84ca28108a14e6174599cda9131a55222f4b88546a553aa556ab0100090000010300010000001e00"
    "000001010300010000001800000002010300010000000800000003010300010000000500002c663d"
    "1b8dffffd189044e0d239240a53048e495ff2e97c8a4d2c90c365b2a9ac326e009dc2a773d84ca28"
    "108a14e6174599cda913000601030001000000010000001101040001000000080000001601030001"
    "000000180000001701040001000000630000001c010300010000000100000000000000"
)


def test_tiff_without_dimensions_is_a_read_error(tmp_path):
    path = tmp_path / "a.tif"
    path.write_bytes(TIFF_WITHOUT_DIMENSIONS)
    with pytest.raises(ReadError, match="cannot decode the image"):
        read_inputs(path)


def test_tiff_tag_beyond_the_file_is_a_read_error(tmp_path):
    # Pillow skips the tag with a UserWarning: the pixels it then decodes may be wrong.
    data = tiff_bytes()
    (entry,) = [e for e, tag in tiff_entries(data) if tag == 284]  # PlanarConfiguration
    data[entry + 2 : entry + 4] = (2).to_bytes(2, "little")  # type ASCII
    data[entry + 4 : entry + 8] = (500).to_bytes(4, "little")  # 500 bytes
    data[entry + 8 : entry + 12] = (10**6).to_bytes(4, "little")  # past the end
    path = tmp_path / "a.tif"
    path.write_bytes(bytes(data))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ReadError, match="damaged image file"):
            read_inputs(path)


# --- regressions: vector text -----------------------------------------------------------------


def test_deeply_nested_geojson_is_a_read_error(tmp_path):
    path = tmp_path / "a.geojson"
    path.write_text('{"type": "Polygon", "coordinates": ' + "[" * 100_000 + "]" * 100_000 + "}")
    with pytest.raises(ReadError, match="nested too deeply"):
        read_inputs(path)


@pytest.mark.parametrize("number", ["1e400", "-1e999"])
def test_wkt_number_beyond_float_range_is_refused_without_a_warning(number, tmp_path):
    path = tmp_path / "a.wkt"
    path.write_text(f"POLYGON ((0 0, {number} 0, 4 4, 0 4, 0 0))")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ReadError, match="NaN or infinite"):
            read_inputs(path)


@pytest.mark.parametrize("coordinate", ["1e308", "-3e120"])
def test_polygon_coordinate_that_overflows_is_refused(coordinate, tmp_path):
    # The area was inf and the result silently dropped that part, with RuntimeWarnings.
    path = tmp_path / "a.wkt"
    path.write_text(
        f"MULTIPOLYGON (((2 2, 20 2, {coordinate} 14, 2 14, 2 2)), ((30 0, 36 0, 36 6, 30 0)))"
    )
    (shape,) = read_inputs(path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match="beyond 1e"):
            md.denoise(shape.data, threshold=0.01)


# Unbounded sample count (issue 9, "GIS inputs": the default spacing depended on the area
# only): a MemoryError under the 2 GiB cap, the OOM killer without one, before the spacing
# bound and the sample cap landed.
HUGE_SAMPLE_COUNT = {
    # A valid needle 2e12 long and about 10 wide: spacing sqrt(area)/100 ~ 4e4 gives ~1e8
    # samples along its 4e12 perimeter (a 1 GiB array, then more).
    "needle": "POLYGON ((2 2, 20 2, 20 14, 1999999999999 18, 2 14, 2 2))",
    # A hole reaching out to 1e13: make_valid leaves slivers with a vanishing spacing.
    "sliver": "POLYGON ((2 2, 20 2, 20 14, 11 18, 2 14, 2 2), (8 6, 12 9999999999996, 12 10, "
    "8 10, 8 6))",
}


@pytest.mark.parametrize("name", sorted(HUGE_SAMPLE_COUNT))
def test_polygon_with_a_huge_sample_count_is_refused_cleanly(name, tmp_path, capped):
    path = tmp_path / "a.wkt"
    path.write_text(HUGE_SAMPLE_COUNT[name])
    with warnings.catch_warnings():
        for category in fuzz_readers._library_warnings():
            warnings.simplefilter("ignore", category)
        try:
            for shape in read_inputs(path):
                md.denoise(shape.data, threshold=0.01)
        except md.MedialDenoiseError:
            pass  # a clear refusal is a pass


def test_geojson_seed_is_what_the_fuzzer_reads():
    # Guard the harness: the FeatureCollection seed has two features, one with a hole.
    seeds = fuzz_readers.seed_corpus()["geojson"]
    collection = json.loads(seeds[2])
    assert [f["geometry"]["type"] for f in collection["features"]] == ["Polygon", "MultiPolygon"]


def test_needle_polygon_finishes(tmp_path):
    # Found by the fuzzer as a hang: Qhull on the ~100k nearly collinear samples of a valid
    # needle (3600 x 6, area 18) did not finish. An object thinner than a quarter of its
    # spacing is now kept as it is, without an axis.
    path = tmp_path / "needle.wkt"
    path.write_text("POLYGON ((30 0, 36 0, 3630 6, 30 0))")
    with fuzz_readers.Runner(seconds=6) as run:
        assert run(path) == ("ok", "")


def test_largest_part_that_is_a_needle_is_not_dropped_as_a_sliver(tmp_path):
    # Found by the fuzzer through an SVG: every part, the largest (a needle 8e12 long) too,
    # was thinner than 1e-6 x sqrt(largest area), all were dropped as slivers and
    # remove_specks raised IndexError on a boundary without objects.
    path = tmp_path / "a.wkt"
    path.write_text(
        "MULTIPOLYGON (((30 2, 33 2, 33 4, 30 4, 30 2)), "
        "((22 22, 8000000000010 14, 26 14, 22 22)))"
    )
    (shape,) = read_inputs(path)
    with pytest.warns(DroppedPartsWarning, match="dropped 1 sliver"):
        result = md.denoise(shape.data, threshold=0.01)
    assert result.geometry.bounds[2] > 1e12  # the needle is what is left


def test_svg_seeds_cover_every_element_kind():
    # Guard the harness: the SVG seeds hold each kind of filled element the reader takes.
    text = b"".join(fuzz_readers.seed_corpus()["svg"])
    for tag in (b"<path", b"<circle", b"<ellipse", b"<rect", b"<polyline", b"<polygon", b"<use"):
        assert tag in text, tag

"""Readers: every format, the foreground rule, content sniffing and each bad input."""

import json
import pathlib

import numpy as np
import pytest
import shapely
from PIL import Image

import medial_denoise.io
from medial_denoise.errors import EmptyInputError, InputError, ReadError
from medial_denoise.io import InputShape, read_inputs


def shape_mask(h=40, w=56):
    """A mask with a hole, a diagonal spur and a second object; no border contact."""
    m = np.zeros((h, w), dtype=bool)
    m[6:30, 5:30] = True
    m[14:22, 12:20] = False
    m[30:36, 30:36] = np.eye(6, dtype=bool) | np.eye(6, k=1, dtype=bool)
    m[8:16, 38:50] = True
    return m


MASK = shape_mask()


def grey(mask, *, fg=255, bg=0):
    return np.where(mask, fg, bg).astype(np.uint8)


def save(tmp_path, name, image, **kwargs):
    path = tmp_path / name
    image.save(path, **kwargs)
    return path


def read_one(path, **kwargs):
    shapes = read_inputs(path, **kwargs)
    assert len(shapes) == 1
    return shapes[0]


# --- images -------------------------------------------------------------------------------


def palette_image(mask, colours):
    im = Image.fromarray(mask.astype(np.uint8), mode="P")
    im.putpalette([c for rgb in colours for c in rgb] + [0] * (768 - 3 * len(colours)))
    return im


IMAGE_CASES = {
    "png-L": ("m.png", lambda m: Image.fromarray(grey(m)), {}),
    "png-1bit": ("m.png", lambda m: Image.fromarray(m).convert("1"), {}),
    "png-RGB-colour": (
        "m.png",
        lambda m: Image.fromarray(np.stack([grey(m, fg=250, bg=20)] * 3, axis=-1)),
        {},
    ),
    "png-16bit": (
        "m.png",
        lambda m: Image.fromarray(np.where(m, 65535, 0).astype(np.uint16)),
        {},
    ),
    "png-label-0-1": ("m.png", lambda m: Image.fromarray(m.astype(np.uint8)), {}),
    "gif-palette": ("m.gif", lambda m: palette_image(m, [(0, 0, 0), (255, 255, 255)]), {}),
    "gif-palette-colours": (
        "m.gif",
        lambda m: palette_image(m, [(10, 30, 120), (250, 240, 60)]),
        {},
    ),
    "tiff-L": ("m.tif", lambda m: Image.fromarray(grey(m)), {}),
    "tiff-16bit": (
        "m.tiff",
        lambda m: Image.fromarray(np.where(m, 60000, 100).astype(np.uint16)),
        {},
    ),
    "tiff-float": ("m.tif", lambda m: Image.fromarray(m.astype(np.float32)), {}),
    "bmp": ("m.bmp", lambda m: Image.fromarray(grey(m)).convert("RGB"), {}),
    "jpeg": ("m.jpg", lambda m: Image.fromarray(grey(m)), {"quality": 95}),
}


@pytest.mark.parametrize("case", sorted(IMAGE_CASES))
def test_image_formats_read_back_the_mask(tmp_path, case):
    name, make, kwargs = IMAGE_CASES[case]
    path = save(tmp_path, name, make(MASK), **kwargs)
    s = read_one(path)
    assert s.kind == "mask" and s.reader == "image"
    assert s.name == "m" and s.source == str(path) and s.properties == {}
    assert s.data.dtype == bool and s.data.shape == MASK.shape
    # JPEG is lossy, but its ringing on a 0/255 image at quality 95 stays far from mid-grey.
    np.testing.assert_array_equal(s.data, MASK)


def test_transparent_background_uses_opacity(tmp_path):
    # An opaque black shape on a fully transparent (black) background: colour alone is
    # uniform, so the opacity must decide.
    rgba = np.zeros((*MASK.shape, 4), dtype=np.uint8)
    rgba[..., 3] = grey(MASK)
    path = save(tmp_path, "alpha.png", Image.fromarray(rgba, mode="RGBA"))
    np.testing.assert_array_equal(read_one(path).data, MASK)


def test_constant_alpha_is_ignored(tmp_path):
    la = np.stack([grey(MASK), np.full(MASK.shape, 255, np.uint8)], axis=-1)
    path = save(tmp_path, "la.png", Image.fromarray(la, mode="LA"))
    np.testing.assert_array_equal(read_one(path).data, MASK)


@pytest.mark.parametrize(
    ("fg", "bg", "foreground", "expected"),
    [
        (255, 0, "auto", MASK),
        (0, 255, "auto", MASK),  # black shape on white: the white border is background
        (255, 0, "white", MASK),
        (255, 0, "black", ~MASK),
        (0, 255, "black", MASK),
        (0, 255, "white", ~MASK),
    ],
)
def test_foreground_choice(tmp_path, fg, bg, foreground, expected):
    path = save(tmp_path, "f.png", Image.fromarray(grey(MASK, fg=fg, bg=bg)))
    np.testing.assert_array_equal(read_one(path, foreground=foreground).data, expected)


def test_auto_takes_the_border_majority_even_when_the_object_touches_it(tmp_path):
    m = np.zeros((30, 30), dtype=bool)
    m[:, :10] = True  # touches three sides, but most border pixels are background
    path = save(tmp_path, "edge.png", Image.fromarray(grey(m, fg=0, bg=255)))
    np.testing.assert_array_equal(read_one(path).data, m)


def test_mid_grey_threshold(tmp_path):
    levels = np.zeros((8, 8), dtype=np.uint8)
    levels[2:6, 2:6] = [[127, 128, 200, 255]] * 4
    path = save(tmp_path, "g.png", Image.fromarray(levels))
    expected = levels >= 128
    np.testing.assert_array_equal(read_one(path, foreground="white").data, expected)


def test_mask_is_read_only_and_shape_is_frozen(tmp_path):
    s = read_one(save(tmp_path, "m.png", Image.fromarray(grey(MASK))))
    with pytest.raises(ValueError):
        s.data[0, 0] = True
    with pytest.raises(AttributeError):
        s.name = "other"
    assert s.image_shape == MASK.shape


# --- NumPy --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "array",
    [MASK, MASK.astype(np.uint8) * 7, MASK.astype(np.float64) * -0.5, MASK.astype(np.int64)],
    ids=["bool", "uint8", "float", "int64"],
)
def test_npy_nonzero_is_object(tmp_path, array):
    path = tmp_path / "a.npy"
    np.save(path, array)
    s = read_one(path)
    assert (s.kind, s.reader, s.name) == ("mask", "npy", "a")
    np.testing.assert_array_equal(s.data, MASK)


@pytest.mark.parametrize(
    ("array", "error", "words"),
    [
        (np.zeros((5, 5)), EmptyInputError, "all zero"),
        (np.zeros((0, 4)), EmptyInputError, "empty"),
        (np.ones((2, 3, 4)), ReadError, "2D"),
        (np.array([[1.0, np.nan]]), ReadError, "NaN"),
        (np.array([["a", "b"]]), ReadError, "dtype"),
    ],
    ids=["zeros", "empty", "3d", "nan", "strings"],
)
def test_npy_bad_arrays(tmp_path, array, error, words):
    path = tmp_path / "bad.npy"
    np.save(path, array)
    with pytest.raises(error, match=words) as info:
        read_inputs(path)
    assert str(path) in str(info.value)


def test_npy_object_array_is_refused(tmp_path):
    path = tmp_path / "obj.npy"
    np.save(path, np.array([[1, None]], dtype=object), allow_pickle=True)
    with pytest.raises(ReadError, match="obj.npy"):
        read_inputs(path)


# --- GeoJSON and WKT ----------------------------------------------------------------------

SQUARE = [[[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]]]
HOLE = [[2, 2], [2, 4], [4, 4], [4, 2], [2, 2]]
POLY = {"type": "Polygon", "coordinates": [SQUARE[0], HOLE]}
MULTI = {"type": "MultiPolygon", "coordinates": [SQUARE, [[[20, 0], [25, 0], [25, 5], [20, 0]]]]}


def write_json(tmp_path, obj, name="shapes.geojson"):
    path = tmp_path / name
    path.write_text(json.dumps(obj), encoding="utf-8")
    return path


def test_geojson_bare_geometry(tmp_path):
    s = read_one(write_json(tmp_path, POLY))
    assert (s.name, s.kind, s.reader, s.properties) == ("shapes", "geometry", "geojson", {})
    assert s.data.equals(shapely.Polygon(SQUARE[0], [HOLE]))
    assert s.data.area == 100 - 4


def test_geojson_feature_keeps_properties(tmp_path):
    props = {"name": "Mälaren", "rank": 3, "nested": {"a": [1, 2]}}
    s = read_one(write_json(tmp_path, {"type": "Feature", "properties": props, "geometry": MULTI}))
    assert s.name == "shapes" and s.properties == props
    assert s.data.geom_type == "MultiPolygon" and s.data.area == 100 + 12.5


def test_geojson_feature_collection_one_shape_per_feature(tmp_path):
    fc = {
        "type": "FeatureCollection",
        "features": [
            {"type": "Feature", "id": "lake/1", "properties": {"n": 1}, "geometry": POLY},
            {"type": "Feature", "properties": None, "geometry": MULTI},
            {"type": "Feature", "id": 7, "properties": {"n": 3}, "geometry": POLY},
            {"type": "Feature", "id": 7, "properties": {"n": 4}, "geometry": POLY},
        ],
    }
    shapes = read_inputs(write_json(tmp_path, fc, "lakes.json"))
    assert [s.name for s in shapes] == ["lakes.lake_1", "lakes.1", "lakes.7", "lakes.7.3"]
    assert [s.properties for s in shapes] == [{"n": 1}, {}, {"n": 3}, {"n": 4}]
    assert [s.data.geom_type for s in shapes] == ["Polygon", "MultiPolygon", "Polygon", "Polygon"]
    assert len({s.name for s in shapes}) == len(shapes)


def test_geojson_z_coordinates_are_dropped(tmp_path):
    poly = {"type": "Polygon", "coordinates": [[[0, 0, 5], [4, 0, 5], [4, 4, 5], [0, 0, 5]]]}
    s = read_one(write_json(tmp_path, poly))
    assert not s.data.has_z and s.data.area == 8


@pytest.mark.parametrize(
    ("obj", "error", "words"),
    [
        (
            {
                "type": "FeatureCollection",
                "features": [
                    {"type": "Feature", "properties": {}, "geometry": POLY},
                    {
                        "type": "Feature",
                        "id": "road",
                        "properties": {},
                        "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 1]]},
                    },
                ],
            },
            ReadError,
            r"feature 1 \(id 'road'\) is a LineString",
        ),
        ({"type": "Point", "coordinates": [0, 0]}, ReadError, "is a Point"),
        ({"type": "Feature", "properties": {}, "geometry": None}, ReadError, "no geometry"),
        ({"type": "FeatureCollection", "features": []}, EmptyInputError, "no features"),
        ({"type": "Polygon", "coordinates": []}, EmptyInputError, "empty Polygon"),
        ({"type": "Polygon", "coordinates": [[[0, 0], [1]]]}, ReadError, "malformed"),
        ({"features": []}, ReadError, "not a GeoJSON object"),
        (
            {"type": "FeatureCollection", "features": [{"type": "Polygon"}]},
            ReadError,
            "feature 0 is not a GeoJSON Feature",
        ),
    ],
    ids=["linestring-feature", "point", "null", "no-features", "empty", "malformed", "no-type",
         "not-feature"],
)  # fmt: skip
def test_geojson_bad_content(tmp_path, obj, error, words):
    path = write_json(tmp_path, obj)
    with pytest.raises(error, match=words) as info:
        read_inputs(path)
    assert str(path) in str(info.value)


def test_geojson_invalid_json(tmp_path):
    path = tmp_path / "broken.geojson"
    path.write_text('{"type": "Polygon", ')
    with pytest.raises(ReadError, match="invalid JSON") as info:
        read_inputs(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize(
    ("text", "area", "kind"),
    [
        ("POLYGON ((0 0, 4 0, 4 4, 0 4, 0 0), (1 1, 1 2, 2 2, 2 1, 1 1))", 15.0, "Polygon"),
        ("\n multipolygon (((0 0, 2 0, 2 2, 0 0)), ((5 5, 6 5, 6 6, 5 5)))", 2.5, "MultiPolygon"),
        ("SRID=4326;POLYGON ((0 0, 3 0, 3 3, 0 0))", 4.5, "Polygon"),
        ("POLYGON Z ((0 0 1, 3 0 1, 3 3 1, 0 0 1))", 4.5, "Polygon"),
    ],
)  # fmt: skip
@pytest.mark.parametrize("suffix", [".wkt", ".txt", ""])
def test_wkt(tmp_path, text, area, kind, suffix):
    path = tmp_path / f"shape{suffix}"
    path.write_text(text)
    s = read_one(path)
    assert (s.name, s.kind, s.reader) == ("shape", "geometry", "wkt")
    assert s.data.geom_type == kind and s.data.area == pytest.approx(area)
    assert not s.data.has_z


@pytest.mark.parametrize(
    ("text", "error", "words"),
    [
        ("LINESTRING (0 0, 1 1)", ReadError, "is a LineString"),
        ("POLYGON ((0 0, 1 0, 1 1", ReadError, "invalid WKT"),
        ("POLYGON EMPTY", EmptyInputError, "empty"),
        ("POLYGON ((0 0, 1 0, 1 1, 0 0))\nPOLYGON ((5 5, 6 5, 6 6, 5 5))", ReadError, "WKT"),
    ],
)
def test_wkt_bad_content(tmp_path, text, error, words):
    path = tmp_path / "bad.wkt"
    path.write_text(text)
    with pytest.raises(error, match=words) as info:
        read_inputs(path)
    assert str(path) in str(info.value)


# --- sniffing and bad files ---------------------------------------------------------------


def test_content_decides_when_the_extension_is_unknown(tmp_path):
    png = save(tmp_path, "m.png", Image.fromarray(grey(MASK)))
    odd = tmp_path / "mask.data"
    odd.write_bytes(png.read_bytes())
    s = read_one(odd)
    assert s.reader == "image" and s.format == "png"
    np.testing.assert_array_equal(s.data, MASK)


@pytest.mark.parametrize(
    ("write", "name", "words"),
    [
        (lambda p: Image.fromarray(grey(MASK)).save(p, format="GIF"), "m.png", "content is GIF"),
        (lambda p: p.write_text('{"type": "Polygon"}'), "m.tif", "content is GEOJSON"),
        (lambda p: p.write_text("POLYGON ((0 0, 1 0, 1 1, 0 0))"), "m.npy", "content is WKT"),
        (lambda p: p.write_bytes(b"hello, not a picture\n" * 20), "m.png", "not a PNG file"),
        (lambda p: p.write_bytes(b"\x00\x01\x02" * 50), "m.bin", "unrecognised file format"),
        (lambda p: p.write_bytes(b""), "m.png", "empty"),
        (lambda p: p.write_bytes(b"\x89PNG\r\n\x1a\n" + b"\x00" * 40), "m.png", "cannot decode"),
        (lambda p: p.write_bytes(b"GIF89a" + b"\x00" * 5), "m.gif", "cannot decode"),
    ],
    ids=["gif-as-png", "json-as-tif", "wkt-as-npy", "text-as-png", "binary", "empty",
         "truncated-png", "truncated-gif"],
)  # fmt: skip
def test_unreadable_files(tmp_path, write, name, words):
    path = tmp_path / name
    write(path)
    with pytest.raises(ReadError, match=words) as info:
        read_inputs(path)
    assert str(path) in str(info.value)


def test_missing_file(tmp_path):
    path = tmp_path / "nowhere" / "shape.png"
    with pytest.raises(ReadError, match="no such file") as info:
        read_inputs(path)
    assert str(path) in str(info.value)


def test_directory(tmp_path):
    with pytest.raises(ReadError, match="directory") as info:
        read_inputs(tmp_path)
    assert str(tmp_path) in str(info.value)


@pytest.mark.parametrize(
    ("value", "foreground", "words"),
    [
        (0, "auto", "no object pixels"),
        (255, "auto", "no object pixels"),
        (0, "white", "no object pixels"),
        (255, "white", "every pixel is object"),
        (0, "black", "every pixel is object"),
    ],
)
def test_empty_and_full_images(tmp_path, value, foreground, words):
    path = save(tmp_path, "flat.png", Image.fromarray(np.full((12, 9), value, np.uint8)))
    with pytest.raises(EmptyInputError, match=words) as info:
        read_inputs(path, foreground=foreground)
    assert str(path) in str(info.value)


def test_multi_frame_gif_is_refused(tmp_path):
    frames = [Image.fromarray(grey(MASK)), Image.fromarray(grey(~MASK))]
    path = tmp_path / "anim.gif"
    frames[0].save(path, save_all=True, append_images=frames[1:])
    with pytest.raises(ReadError, match="2 frames") as info:
        read_inputs(path)
    assert str(path) in str(info.value)


def test_bad_foreground_lists_the_choices(tmp_path):
    path = save(tmp_path, "m.png", Image.fromarray(grey(MASK)))
    with pytest.raises(InputError, match="'auto', 'white', 'black'.*'grey'"):
        read_inputs(path, foreground="grey")


# --- real data ----------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["device0-1.gif", "pencil-1.gif", "apple-1.gif", "Bone-1.gif"])
def test_mpeg7_gifs(mpeg7_dir, name):
    path = mpeg7_dir / name
    with Image.open(path) as im:
        assert im.mode == "P"
        expected = np.asarray(im.convert("L")) > 127  # the data set's documented rule
    s = read_one(path)
    assert s.name == name.removesuffix(".gif") and s.format == "gif"
    np.testing.assert_array_equal(s.data, expected)


def test_lakes_one_shape_per_feature_with_names(lakes_path):
    shapes = read_inputs(lakes_path)
    raw = json.loads(lakes_path.read_text(encoding="utf-8"))["features"]
    assert len(shapes) == len(raw) == 412
    assert all(isinstance(s, InputShape) and s.kind == "geometry" for s in shapes)
    assert [s.properties.get("name") for s in shapes] == [f["properties"]["name"] for f in raw]
    assert sum(len(s.data.interiors) for s in shapes if s.data.geom_type == "Polygon") > 0
    for s, f in zip(shapes[:25], raw[:25], strict=True):
        assert s.data.equals(shapely.geometry.shape(f["geometry"]))


# --- the public readers take a path as a str too --------------------------------------------

_SQUARE_GEOJSON = '{"type": "Polygon", "coordinates": [[[0, 0], [4, 0], [4, 4], [0, 4], [0, 0]]]}'
_SQUARE_SVG = (
    '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">'
    '<rect width="4" height="4"/></svg>'
)


@pytest.mark.parametrize(
    ("reader", "name", "text", "geometry"),
    [
        ("read_geojson", "sq.geojson", _SQUARE_GEOJSON, lambda r: r[0][1]),
        ("read_wkt", "sq.wkt", "POLYGON ((0 0, 4 0, 4 4, 0 4, 0 0))", lambda r: r),
        ("read_ewkt", "sq.wkt", "SRID=0;POLYGON ((0 0, 4 0, 4 4, 0 4, 0 0))", lambda r: r[0]),
        ("read_svg", "sq.svg", _SQUARE_SVG, lambda r: r),
    ],
    ids=["geojson", "wkt", "ewkt", "svg"],
)
@pytest.mark.parametrize("as_type", [str, pathlib.Path], ids=["str", "Path"])
def test_public_readers_take_a_str_path(tmp_path, reader, name, text, geometry, as_type):
    # read_svg("drawing.svg") raised AttributeError: 'str' object has no attribute 'read_bytes'
    if reader == "read_svg":
        pytest.importorskip("svgelements")
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    geom = geometry(getattr(medial_denoise.io, reader)(as_type(path)))
    assert geom.equals(shapely.box(0, 0, 4, 4))


@pytest.mark.parametrize(
    ("leaf", "shown"), [('"0"', '"0"'), ("true", "true"), ("null", "null"), ('"x"', '"x"')]
)
@pytest.mark.parametrize("kind", ["Polygon", "MultiPolygon", "GeometryCollection"])
def test_geojson_positions_must_be_numbers(tmp_path, leaf, shown, kind):
    # shapely reads "0" as 0 and true as 1: without the check, a silently wrong shape
    ring = f"[[0, 0], [100, {leaf}], [100, 40], [0, 40], [0, 0]]"
    coords = f"[{ring}]" if kind == "Polygon" else f"[[{ring}]]"
    body = f'"type": "{kind}", "coordinates": {coords}'
    if kind == "GeometryCollection":
        body = f'"type": "{kind}", "geometries": [{{"type": "Polygon", "coordinates": [{ring}]}}]'
    path = tmp_path / "bad.geojson"
    path.write_text(f"{{{body}}}")
    with pytest.raises(ReadError, match="GeoJSON positions are numbers") as info:
        read_inputs(path)
    assert shown in str(info.value) and str(path) in str(info.value)


def test_geojson_integer_and_float_positions_are_read():
    from medial_denoise.io.read_vector import geometry_from_geojson

    ring = [[0, 0], [100, 0.5], [100.25, 40], [0, 40], [0, 0]]
    geom = geometry_from_geojson({"type": "Polygon", "coordinates": [ring]})
    assert geom.area == pytest.approx(shapely.Polygon(ring).area)


def _npy(path, mask):
    np.save(path, mask)
    return path


def _geotiff(path, mask):
    rasterio = pytest.importorskip("rasterio")
    from rasterio.transform import Affine

    profile = dict(driver="GTiff", height=mask.shape[0], width=mask.shape[1], count=1)
    transform = Affine(10.0, 0.0, 500000.0, 0.0, -10.0, 5000000.0)
    with rasterio.open(
        path, "w", crs="EPSG:32633", transform=transform, dtype="uint8", **profile
    ) as dst:
        dst.write(mask.astype(np.uint8), 1)
    return path


@pytest.mark.parametrize(
    "given", [{"level": 200}, {"level": "otsu"}, {"foreground": "black"}, {"foreground": "white"}]
)
@pytest.mark.parametrize("write", [_npy, _geotiff], ids=["npy", "geotiff"])
def test_image_options_given_for_an_array_or_a_geotiff_are_warned_about(tmp_path, write, given):
    # --level and --foreground only apply to images: a .npy or a GeoTIFF took them silently.
    mask = np.zeros((30, 40), dtype=bool)
    mask[5:25, 5:35] = True
    path = write(tmp_path / ("in.npy" if write is _npy else "in.tif"), mask)
    plain = read_inputs(path)  # no option given: no warning (pytest makes warnings errors)
    ((name, value),) = given.items()
    with pytest.warns(UserWarning, match=rf"{name}={value!r} not used \(images only"):
        (shape,) = read_inputs(path, **given)
    np.testing.assert_array_equal(shape.data, plain[0].data)  # and they change nothing


@pytest.mark.parametrize(
    "values, level, side",
    [(0, None, "dark"), (255, None, "bright"), (60000, 70000, "dark")],
    ids=["black", "white", "level above every value"],
)
def test_an_image_without_object_says_on_which_side_of_the_level_its_pixels_are(
    tmp_path, values, level, side
):
    # A 16-bit image of 60000s with --level 70000 was said to be "black".
    dtype = np.uint16 if values > 255 else np.uint8
    path = tmp_path / "flat.png"
    Image.fromarray(np.full((10, 12), values, dtype=dtype)).save(path)
    with pytest.raises(EmptyInputError, match=rf"no object pixels .*; every pixel is {side}\)$"):
        read_inputs(path, level=level)

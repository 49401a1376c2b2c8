import numpy as np
import pytest
import shapely

import medial_denoise as md

SQUARE = np.pad(np.ones((10, 10), bool), 5)


@pytest.mark.parametrize(
    ("shape", "kwargs", "error", "match"),
    [
        (np.zeros((10, 10)), {"threshold": 0.01}, md.EmptyInputError, "no object"),
        (np.ones((3, 10, 10)), {"threshold": 0.01}, md.InputError, r"2D.*\(3, 10, 10\)"),
        (np.array([[np.nan, 1.0]]), {"threshold": 0.01}, md.InputError, "NaN"),
        (np.array([["a"]]), {"threshold": 0.01}, md.InputTypeError, "dtype"),
        ("not a shape", {"threshold": 0.01}, md.InputTypeError, "str"),
        (shapely.Polygon(), {"threshold": 0.01}, md.EmptyInputError, "empty"),
        (
            shapely.Polygon([(0, 0), (1, 1), (0, 0)]),
            {"threshold": 0.01},
            md.GeometryError,
            "three distinct",
        ),
        (
            shapely.LineString([(0, 0), (1, 1)]),
            {"threshold": 0.01},
            md.InputTypeError,
            "LineString",
        ),
        ([np.array([[0, 0], [1, np.nan], [1, 1]])], {"threshold": 0.01}, md.InputError, "NaN"),
        ([np.array([[0, 0], [1, 1], [0, 0]])], {"threshold": 0.01}, md.GeometryError, "three"),
        (SQUARE, {"threshold": -0.1}, md.ThresholdError, "-0.1"),
        (SQUARE, {"threshold": 1.0}, md.ThresholdError, r"\[0, 1\)"),
        (SQUARE, {"threshold": 1.5}, md.ThresholdError, "1.5"),
        (SQUARE, {"threshold_area": -5}, md.ThresholdError, "-5"),
        (SQUARE, {"threshold": float("nan")}, md.ThresholdError, "finite"),
        (SQUARE, {"threshold": 0.1, "threshold_area": 3}, md.ThresholdError, "not both"),
        (SQUARE, {"threshold": 0.1, "spacing": 0}, md.InputError, "spacing=0"),
        (SQUARE, {"threshold": 0.1, "connectivity": 4}, md.InputError, "connectivity=4"),
        (SQUARE, {"threshold": 0.1, "direction": "up"}, md.InputError, "'stretch'"),
        (SQUARE, {"threshold": 0.1, "tolerance": -1}, md.InputError, "tolerance=-1"),
    ],
)
def test_bad_input_raises_a_specific_error_naming_it(shape, kwargs, error, match):
    with pytest.raises(error, match=match):
        md.denoise(shape, **kwargs)


def test_errors_share_one_base_and_are_value_errors():
    assert issubclass(md.ThresholdError, md.MedialDenoiseError)
    assert issubclass(md.ThresholdError, ValueError)
    assert issubclass(md.InputTypeError, TypeError)


def test_default_threshold_is_the_command_lines():
    res = md.denoise(SQUARE)
    assert res.options.threshold == md.DEFAULT_THRESHOLD == 0.005
    assert res == md.denoise(SQUARE, threshold=0.005)


def test_denoise_passes_the_sample_cap_on():
    import shapely

    with pytest.raises(md.InputError, match="max_samples=1,000"):
        md.denoise(shapely.box(0, 0, 1000, 1), spacing=0.001, max_samples=1000)
    res = md.denoise(shapely.box(0, 0, 10, 1), spacing=0.1, max_samples=1000)
    assert "max_samples" not in res.options.as_dict()


# --- (x, y) points where a mask or a sequence of loops is expected -------------------------

_T = np.linspace(0, 2 * np.pi, 60, endpoint=False)
STAR = np.c_[np.cos(_T), np.sin(_T)] * (40 + 12 * np.cos(5 * _T))[:, None]


@pytest.mark.parametrize(
    "points",
    [STAR, STAR + 100, np.rint(STAR + 100).astype(np.int64), STAR.astype(np.float32)],
    ids=["float", "float-positive", "int", "float32"],
)
def test_a_points_array_is_not_denoised_as_a_two_pixel_wide_mask(points):
    # md.denoise(coords) silently returned the axis of a (60, 2) image
    with pytest.raises(md.InputError, match=r"\(60, 2\).*points.*shapely\.Polygon"):
        md.denoise(points)


@pytest.mark.parametrize(
    "points",
    [STAR.tolist(), [tuple(p) for p in STAR], (STAR[:, 0], STAR[:, 1])],
    ids=["lists", "tuples", "xs-ys"],
)
def test_a_flat_sequence_of_points_names_the_way_to_pass_one_loop(points):
    # the message was "loops[0] must have shape (M, 2), got (2,)"
    with pytest.raises(md.InputError, match=r"\[points\].*shapely\.Polygon\(points\)"):
        md.denoise(points)


@pytest.mark.parametrize("mask", [np.ones((6, 2), bool), np.ones((6, 2)), np.eye(6)[:, :2]])
def test_a_binary_two_column_mask_is_still_a_mask(mask):
    assert md.denoise(mask, threshold=0).mask.shape == mask.shape


def test_the_suggested_forms_of_points_give_the_polygons_result():
    assert md.denoise([STAR]) == md.denoise(shapely.Polygon(STAR))

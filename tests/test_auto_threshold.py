"""threshold='auto': deterministic, scale-aware, in range, reported per object, on the CLI."""

import inspect
import json
import logging

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

import medial_denoise as md
from medial_denoise.auto_threshold import AUTO_WINDOW, auto_thresholds, side_branches
from medial_denoise.cli import main
from medial_denoise.errors import InputError, ThresholdError
from medial_denoise.samples import SAMPLE_NAMES, load_sample


def square_with_spurs(n=60, offset=(0, 0), shape=(200, 200)):
    """A square with two thin spurs of noise, placed at `offset`."""
    m = np.zeros(shape, dtype=bool)
    r, c = offset
    m[r + 10 : r + 10 + n, c + 10 : c + 10 + n] = True
    mid = r + 10 + n // 2
    m[mid : mid + 2, c + 10 + n : c + 14 + n] = True  # spur on the right side
    m[r + 6 : r + 10, c + 20 : c + 22] = True  # spur on the top side
    return m


def two_objects():
    m = square_with_spurs(60)
    m |= square_with_spurs(30, offset=(100, 100))
    return m


def reference_thresholds(axis, lo=AUTO_WINDOW[0], hi=AUTO_WINDOW[1], penalty=0.5):
    """The rule of medial_denoise.auto_threshold written out with plain loops."""
    children = {}
    for v, p in enumerate(axis.parents.tolist()):
        if p >= 0:
            children.setdefault(p, []).append(v)
    lifetimes = {k: [] for k in range(len(axis.object_areas))}
    for kids in children.values():
        heaviest = max(kids, key=lambda v: (axis.subtree_areas[v], -v))
        for v in kids:
            if v != heaviest and not axis.protected[v]:
                k = int(axis.objects[v])
                lifetimes[k].append(axis.subtree_areas[v] / axis.object_areas[k])
    out = []
    for k, rel in lifetimes.items():
        values = sorted([lo, hi] + [x for x in rel if lo < x < hi])
        best, best_score = None, -np.inf
        for a, b in zip(values[:-1], values[1:], strict=True):
            score = np.log(b / a) - penalty * np.log(a / lo)
            if score > best_score:
                best, best_score = (a, b), score
        out.append(np.sqrt(best[0] * best[1]) * axis.object_areas[k])
    return np.array(out)


MASKS = {
    **{name: (lambda name=name: load_sample(name)) for name in SAMPLE_NAMES},
    "two objects": two_objects,
}


@pytest.mark.parametrize("name", list(MASKS))
def test_matches_the_rule_written_with_loops(name):
    axis = md.build_axis(MASKS[name]())
    np.testing.assert_allclose(auto_thresholds(axis), reference_thresholds(axis), rtol=1e-12)


@pytest.mark.parametrize("penalty", [0.0, 2.0])
def test_penalty_is_the_documented_one(penalty):
    axis = md.build_axis(load_sample("pencil"))
    got = auto_thresholds(axis, penalty=penalty)
    np.testing.assert_allclose(got, reference_thresholds(axis, penalty=penalty), rtol=1e-12)


@pytest.mark.parametrize("name", list(MASKS))
def test_in_the_window_and_not_on_a_lifetime(name):
    axis = md.build_axis(MASKS[name]())
    t = auto_thresholds(axis)
    lo, hi = AUTO_WINDOW
    assert np.all(t >= lo * axis.object_areas) and np.all(t <= hi * axis.object_areas)
    side = side_branches(axis)
    for k in range(len(t)):  # the threshold sits in a gap: no lifetime within 1 % of it
        life = axis.subtree_areas[side[axis.objects[side] == k]]
        assert not np.any(np.abs(life / t[k] - 1) < 0.01)


@pytest.mark.parametrize("name", list(MASKS))
def test_deterministic(name):
    mask = MASKS[name]()
    a, b = md.denoise(mask, threshold="auto"), md.denoise(mask, threshold="auto")
    assert a == b
    assert a.object_thresholds.tobytes() == b.object_thresholds.tobytes()
    assert a.mask.tobytes() == b.mask.tobytes()


@pytest.mark.parametrize("name", ["pencil", "noisy-rectangle", "leaf", "two objects"])
def test_twice_the_resolution_gives_four_times_the_area(name):
    mask = MASKS[name]()
    t1 = auto_thresholds(md.build_axis(mask))
    t2 = auto_thresholds(md.build_axis(np.kron(mask, np.ones((2, 2), dtype=bool))))
    ratio = t2 / t1
    assert np.all((ratio > 3.0) & (ratio < 5.3)), ratio


def test_noise_pruned_and_reported_per_object(tmp_path):
    mask = two_objects()
    res = md.denoise(mask, threshold="auto")
    assert res.n_objects == 2
    assert res.options.threshold == "auto" and res.options.threshold_area is None
    t = res.object_thresholds
    assert t.shape == (2,) and not t.flags.writeable
    assert t[0] != t[1]  # each object its own, relative to its own area
    assert [o["threshold_area"] for o in res.object_summary()] == t.tolist()
    # the spurs are gone, the squares are whole
    assert not res.mask[40:42, 72].any() and not res.mask[7, 20:22].any()
    assert res.mask[10:70, 10:70].all() and res.mask[110:140, 110:140].all()
    # pruning at the chosen values by hand gives the same kept axis
    kept = md.pruning._prune(res.axis, t)
    manual = md.DenoiseResult.from_stages(
        res.axis, kept, md.restore_features(res.axis, kept), threshold="auto"
    )
    assert manual == res


def test_specks_and_pinholes_judged_at_the_default():
    mask = np.zeros((120, 120), dtype=bool)
    mask[10:110, 10:110] = True
    mask[30, 30] = False  # pinhole
    mask[2, 2] = True  # speck
    mask[112:116, 112:116] = True  # a 16 px speck: above 0.1 % of the cell, below 0.5 %
    auto = md.denoise(mask, threshold="auto")
    fixed = md.denoise(mask, threshold=md.options.DEFAULT_THRESHOLD)
    assert auto.removed.as_dict() == fixed.removed.as_dict()
    assert auto.removed.specks == 2 and auto.removed.holes.sum() == 1


def test_prune_and_object_thresholds_take_auto():
    axis = md.build_axis(two_objects())
    t = md.pruning.object_thresholds(axis, threshold="auto")
    np.testing.assert_array_equal(t, auto_thresholds(axis))
    np.testing.assert_array_equal(
        md.prune(axis, threshold="auto"), md.pruning._prune(axis, auto_thresholds(axis))
    )


def test_split_equals_denoise():
    from medial_denoise.batch import denoise_split

    mask = two_objects()
    assert denoise_split(mask, jobs=1, threshold="auto") == md.denoise(mask, threshold="auto")


def test_no_lifetime_in_the_window_gives_its_middle():
    axis = md.build_axis(two_objects())
    wide = auto_thresholds(axis, window=(0.9, 0.99))  # no side branch lives that long
    np.testing.assert_allclose(wide, np.sqrt(0.9 * 0.99) * axis.object_areas)


BAD_API = {
    "Auto": ({"threshold": "Auto"}, ThresholdError, ["'Auto'", "'auto'"]),
    "abc": ({"threshold": "abc"}, ThresholdError, ["'abc'", "'auto'"]),
    "empty": ({"threshold": ""}, ThresholdError, ["''", "'auto'"]),
    "both": ({"threshold": "auto", "threshold_area": 5.0}, ThresholdError, ["not both"]),
    "area auto": ({"threshold_area": "auto"}, ThresholdError, ["threshold_area='auto'"]),
}


@pytest.mark.parametrize("case", BAD_API, ids=list(BAD_API))
def test_bad_values_give_clear_errors(case):
    kwargs, error, words = BAD_API[case]
    with pytest.raises(error) as info:
        md.denoise(square_with_spurs(), **kwargs)
    message = str(info.value)
    assert "\n" not in message
    for word in words:
        assert word in message


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"window": (0.02, 0.001)}, ["window", "lo < hi"]),
        ({"window": (0.001, 1.5)}, ["window", "< 1"]),
        ({"window": (0.0, 0.01)}, ["window[0]"]),
        ({"window": "x"}, ["window"]),
        ({"penalty": -1}, ["penalty", "negative"]),
    ],
)
def test_bad_window_or_penalty(kwargs, words):
    axis = md.build_axis(square_with_spurs())
    with pytest.raises(InputError) as info:
        auto_thresholds(axis, **kwargs)
    for word in words:
        assert word in str(info.value)


def runner():
    if "mix_stderr" in inspect.signature(CliRunner).parameters:  # click < 8.2
        return CliRunner(mix_stderr=False)
    return CliRunner()


@pytest.mark.parametrize("spelling", ["auto", "AUTO"])
def test_cli_threshold_auto(tmp_path, spelling, caplog):
    mask = two_objects()
    path = tmp_path / "two.png"
    Image.fromarray(mask.astype(np.uint8) * 255).save(path)
    out = tmp_path / "out"
    with caplog.at_level(logging.INFO, logger="medial_denoise.cli"):
        result = runner().invoke(
            main, ["-v", "denoise", str(path), "-t", spelling, "-o", str(out), "-f", "axis,figure"]
        )
    assert result.exit_code == 0, result.output
    doc = json.loads((out / "two.axis.json").read_text())
    assert doc["options"]["threshold"] == "auto"
    expected = md.denoise(mask, threshold="auto").object_thresholds
    assert [o["threshold_area"] for o in doc["objects"]] == expected.tolist()
    assert (out / "two.figure.png").is_file()
    logged = [r.getMessage() for r in caplog.records if "automatic threshold" in r.getMessage()]
    assert logged == [
        f"two: automatic threshold area per object: {expected[0]:.4g}, {expected[1]:.4g}"
    ]


@pytest.mark.parametrize("bad", ["autox", "auto%", "au to"])
def test_cli_bad_threshold_word(tmp_path, bad):
    path = tmp_path / "s.png"
    Image.fromarray(square_with_spurs().astype(np.uint8) * 255).save(path)
    result = runner().invoke(main, ["denoise", str(path), "-t", bad, "-o", str(tmp_path / "o")])
    assert result.exit_code == 2
    assert f"{bad!r}" in result.stderr and "auto" in result.stderr
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())

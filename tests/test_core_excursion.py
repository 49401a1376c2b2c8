"""The boundary-turn and spoke-spread tests of restored chains (``min_turn``, ``min_spread``)."""

import functools

import numpy as np
import pytest
import shapely

import medial_denoise as md
from medial_denoise import _excursion
from medial_denoise.synthetic import make_synthetic

# These tests were written against the rules of their own options: tolerance 0.1 and no
# spread test, the defaults until 2026-12-14 (a call may still set either).
_denoise = functools.partial(md.denoise, tolerance=0.1, min_spread=0.0)

# The rules these tests were written against: no slope ceiling, end chains as the baseline.
TESTED = {"chains": "all", "min_turn": 15.0, "min_spread": 60.0, "max_slope": None}
ENDS = {"chains": "ends", "max_slope": None}


def noisy(name, seed):
    area = make_synthetic(name, resolution=256, count=0).clean_mask.sum()
    s = np.sqrt(area)
    return make_synthetic(name, resolution=256, count=10, size=(0.025 * s, 0.05 * s), rng=seed)


def reached(res, corners):
    return np.array([res.geometry.distance(shapely.Point(c)) for c in corners]) <= 2.0


def noise_left(res, s):
    return (res.mask & s.noise_mask).sum() / s.noise_mask.sum()


def edge_pairs(axis):
    child = np.flatnonzero(axis.parents >= 0)
    return axis.parents[child], child


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("name", ["animal", "neck", "star"])
def test_tested_side_chains_keep_their_corners_and_drop_their_noise(name, seed):
    s = noisy(name, seed)
    every = _denoise(s.noisy_mask, chains="all", max_slope=None)
    tested = _denoise(s.noisy_mask, **TESTED)
    ends = _denoise(s.noisy_mask, **ENDS)
    # Every corner the untested side chains reach is reached with the tests too ...
    assert reached(tested, s.corners).sum() >= reached(every, s.corners).sum()
    assert reached(tested, s.corners).sum() >= reached(ends, s.corners).sum()
    # ... while the noise they bring back is gone (no more than the end chains keep).
    assert noise_left(tested, s) <= noise_left(ends, s) + 1e-9


def test_the_animal_gets_its_side_corners_back_without_the_side_noise():
    s = noisy("animal", 0)
    every = _denoise(s.noisy_mask, chains="all", max_slope=None)
    tested = _denoise(s.noisy_mask, **TESTED)
    ends = _denoise(s.noisy_mask, **ENDS)
    assert reached(tested, s.corners).sum() > reached(ends, s.corners).sum()
    assert noise_left(every, s) > 2 * noise_left(tested, s)


def square_loop(side, step):
    t = np.arange(0, side, step, dtype=float)
    z, o = np.zeros_like(t), np.full_like(t, side)
    return np.concatenate([np.c_[t, z], np.c_[o, t], np.c_[side - t, o], np.c_[z, side - t]])


def test_turns_on_a_square_are_what_its_corners_make_them():
    # A square only turns left, by 90 degrees at each corner and nowhere else: a stretch
    # (with its tangent windows) turns by 0 to 360 degrees, and by a whole number of right
    # angles when its tangent windows lie along sides (most of them).
    axis = md.build_axis([square_loop(40.0, 1.0)])
    e, f = edge_pairs(axis)
    turn = np.degrees(_excursion.stretch_turns(axis, e, f))
    ok = np.isfinite(turn)
    assert ok.mean() > 0.9
    assert turn[ok].min() > -1e-6 and turn[ok].max() < 360 + 1e-6
    quarter = turn[ok] / 90.0
    whole = np.isclose(quarter, np.round(quarter), atol=1e-6)
    assert whole.mean() > 0.8
    assert 1 in set(np.round(quarter[whole]).astype(int))


def test_a_circle_inscribed_in_a_square_spreads_its_spokes_by_a_right_angle():
    # The root circle of a square touches all four sides at their midpoints: any chord
    # between two neighbouring touch points is seen from its centre at 90 degrees.
    axis = md.build_axis([square_loop(40.0, 1.0)])
    e, f = edge_pairs(axis)
    spread = np.degrees(_excursion.chord_spreads(axis, e, f))
    assert np.nanmax(spread) <= 180.0 + 1e-9 and np.nanmin(spread) >= 0.0
    root = axis.roots[0]
    at_root = spread[e == root]
    assert np.isclose(at_root, 90.0, atol=3.0).any()


def test_a_spike_on_a_straight_side_does_not_turn_the_boundary():
    mask = np.zeros((100, 220), bool)
    mask[20:80, 20:200] = True
    for i in range(14):  # a thin spike down from the bottom side
        mask[80 + i, 107 + i // 3 : 114 - i // 3] = True
    res = _denoise(mask, threshold=0.01, restore=False)
    axis, kept = res.axis, res.status == md.KEPT
    e, f = edge_pairs(axis)
    hang = kept[e] & ~kept[f]
    base = np.hypot(*(axis.centers[f] - [110.0, 80.0]).T) < 10.0
    cand = np.flatnonzero(hang & base)
    assert len(cand)
    spike = cand[np.argmax(axis.subtree_areas[f[cand]])]  # the subtree that fills the spike
    assert axis.subtree_areas[f[spike]] > 40
    turn = np.degrees(_excursion.stretch_turns(axis, e[[spike]], f[[spike]]))
    assert abs(turn[0]) < 30.0, turn


@pytest.mark.parametrize("kw", [{"min_turn": 30.0}, {"min_spread": 60.0}, TESTED])
def test_restored_nodes_are_pruned_and_a_subset_of_the_untested_ones(kw):
    s = noisy("animal", 1)
    base = {"chains": kw.get("chains", "ends"), "max_slope": None}
    loose = _denoise(s.noisy_mask, **base)
    strict = _denoise(s.noisy_mask, **{**base, **kw})
    again = _denoise(s.noisy_mask, **{**base, **kw})
    r_loose = loose.status == md.RESTORED
    r_strict = strict.status == md.RESTORED
    assert not (r_strict & (loose.status == md.KEPT)).any()
    assert np.array_equal(strict.status == md.KEPT, loose.status == md.KEPT)
    assert not (r_strict & ~r_loose).any()
    if kw is TESTED:  # the side chains into this animal's noise fail the tests
        assert r_strict.sum() < r_loose.sum()
    assert np.array_equal(strict.mask, again.mask)
    assert np.array_equal(strict.status, again.status)


@pytest.mark.parametrize("chains", ["ends", "all"])
def test_zero_angles_test_nothing(chains):
    s = noisy("leaf", 0)
    a = _denoise(s.noisy_mask, chains=chains)
    b = _denoise(s.noisy_mask, chains=chains, min_turn=0.0, min_spread=0.0)
    assert np.array_equal(a.mask, b.mask) and np.array_equal(a.status, b.status)


@pytest.mark.parametrize("name", ["min_turn", "min_spread"])
@pytest.mark.parametrize("bad", [-1.0, float("nan"), "60"])
def test_bad_angles_are_refused_by_name(name, bad):
    with pytest.raises(md.InputError, match=name):
        md.DenoiseOptions(**{name: bad})


def test_options_record_the_angles():
    opts = md.DenoiseOptions(min_turn=15, min_spread=60)
    assert opts.as_dict()["min_turn"] == 15.0 and opts.as_dict()["min_spread"] == 60.0


def test_no_pairs_give_no_turns():
    axis = md.build_axis([square_loop(10.0, 1.0)])
    empty = np.zeros(0, dtype=np.int64)
    assert _excursion.stretch_turns(axis, empty, empty).shape == (0,)
    assert _excursion.chord_spreads(axis, empty, empty).shape == (0,)


def _cli(*args):
    import inspect

    from click.testing import CliRunner

    from medial_denoise.cli import main

    kw = {"mix_stderr": False} if "mix_stderr" in inspect.signature(CliRunner).parameters else {}
    return CliRunner(**kw).invoke(main, [str(a) for a in args])


def test_the_command_line_passes_the_angles_and_records_them(tmp_path):
    import json

    s = noisy("animal", 0)
    np.save(tmp_path / "a.npy", s.noisy_mask)
    out = tmp_path / "out"
    res = _cli("denoise", tmp_path / "a.npy", "--chains", "all", "--min-turn", "15",
               "--min-spread", "60", "--max-slope", "none", "-f", "axis,mask",
               "-o", out, "-q")  # fmt: skip
    assert res.exit_code == 0, res.output
    opts = json.loads((out / "a.axis.json").read_text())["options"]
    assert (opts["min_turn"], opts["min_spread"]) == (15.0, 60.0)
    from PIL import Image

    written = np.asarray(Image.open(out / "a.mask.png")) > 0
    assert np.array_equal(written, _denoise(s.noisy_mask, **TESTED).mask)


@pytest.mark.parametrize("flag", ["--min-turn", "--min-spread"])
def test_the_command_line_refuses_a_negative_angle_in_one_line(tmp_path, flag):
    np.save(tmp_path / "a.npy", np.pad(np.ones((20, 20), bool), 2))
    res = _cli("denoise", tmp_path / "a.npy", flag, "-5", "-o", tmp_path)
    assert res.exit_code == 2
    assert flag in res.stderr and "Traceback" not in res.stderr
    assert not list(tmp_path.glob("a.*.png"))

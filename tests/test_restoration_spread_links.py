"""The spoke-spread test at every link of a chain (``spread_at='links'``, the default)."""

import json

import numpy as np
import pytest

import medial_denoise as md
from medial_denoise.synthetic import SHAPE_NAMES, make_synthetic

YY, XX = np.mgrid[:120, :260]


def limb(tip="round", bump_angle=None):
    """A 41 px wide bar ending at x = 180 in a round cap (radius 20) or a right-angle wedge.

    With `bump_angle` (degrees from the bar's axis), a disc of radius 4.5 sits on the round
    cap at that angle. Returns the mask and the bump's pixels outside the clean shape.
    """
    m = (np.abs(YY - 60) <= 20) & (XX >= 20) & (XX <= 180)
    if tip == "round":
        m |= (XX - 180) ** 2 + (YY - 60) ** 2 <= 20**2
    else:
        m |= (XX > 180) & (np.abs(YY - 60) <= 20 - (XX - 180))
    bump = np.zeros_like(m)
    if bump_angle is not None:
        a = np.radians(bump_angle)
        bx, by = 180 + 20 * np.cos(a), 60 + 20 * np.sin(a)
        bump = ((XX - bx) ** 2 + (YY - by) ** 2 <= 4.5**2) & ~m
    return m | bump, bump


@pytest.mark.parametrize("angle", [20, 35])
def test_a_bump_on_a_rounded_end_is_regrown_only_when_the_head_alone_is_tested(angle):
    mask, bump = limb(bump_angle=angle)
    head = md.denoise(mask, threshold=0.01, spread_at="head")
    links = md.denoise(mask, threshold=0.01, spread_at="links")
    assert np.count_nonzero(head.mask & bump) >= 0.8 * np.count_nonzero(bump)
    assert np.count_nonzero(links.mask & bump) == 0
    # the rounded end itself is still regrown: the chain stops at the bump, not before it
    clean = mask & ~bump
    pruned = md.denoise(mask, threshold=0.01, restore=False)
    assert np.count_nonzero(links.mask & clean) > np.count_nonzero(pruned.mask & clean)


def test_a_sharp_tip_is_still_reached():
    mask, _ = limb(tip="wedge")
    res = md.denoise(mask, threshold=0.01)
    assert res.options.spread_at == "links"
    ys, xs = np.nonzero(res.mask)
    assert np.hypot(xs - 200, ys - 60).min() <= 1.0  # the wedge's tip is (200, 60)
    pruned = md.denoise(mask, threshold=0.01, restore=False)
    ys, xs = np.nonzero(pruned.mask)
    assert np.hypot(xs - 200, ys - 60).min() >= 5.0  # pruning alone cuts it


@pytest.mark.parametrize("name", SHAPE_NAMES)
def test_testing_every_link_only_shortens_chains(name):
    s = make_synthetic(name, resolution=160, count=8, size=(3, 6), rng=7)
    head = md.denoise(s.noisy_mask, threshold=0.005, spread_at="head")
    links = md.denoise(s.noisy_mask, threshold=0.005, spread_at="links")
    np.testing.assert_array_equal(head.status == md.KEPT, links.status == md.KEPT)
    head_r, links_r = head.status == md.RESTORED, links.status == md.RESTORED
    assert not (links_r & ~head_r).any()  # every node restored with links is one with head


@pytest.mark.parametrize("name", ["star", "animal"])
def test_without_a_spread_test_the_place_does_not_matter(name):
    s = make_synthetic(name, resolution=160, count=8, size=(3, 6), rng=3)
    a = md.denoise(s.noisy_mask, threshold=0.005, min_spread=0, spread_at="head")
    b = md.denoise(s.noisy_mask, threshold=0.005, min_spread=0, spread_at="links")
    np.testing.assert_array_equal(a.status, b.status)


@pytest.mark.parametrize("value", ["chain", "", None, 1, "LINKS"])
def test_a_bad_spread_at_is_refused_by_name(value):
    with pytest.raises(md.InputError, match="spread_at"):
        md.DenoiseOptions(spread_at=value)


def test_the_command_line_passes_spread_at(tmp_path):
    from click.testing import CliRunner
    from PIL import Image

    from medial_denoise.cli import main

    mask, _ = limb(bump_angle=20)
    src = tmp_path / "limb.png"
    Image.fromarray(mask.astype(np.uint8) * 255).save(src)
    runner = CliRunner()
    restored = {}
    for at in ("head", "links"):
        out = tmp_path / at
        args = ["denoise", str(src), "-t", "1%", "--spread-at", at, "-o", str(out), "-f", "axis"]
        got = runner.invoke(main, args)
        assert got.exit_code == 0, got.output
        doc = json.loads((out / "limb.axis.json").read_text())
        assert doc["options"]["spread_at"] == at
        restored[at] = sum(node["status"] == "restored" for node in doc["nodes"])
        lib = md.denoise(mask, threshold=0.01, spread_at=at)
        assert restored[at] == int((lib.status == md.RESTORED).sum())
    assert restored["links"] < restored["head"]  # the bump's chain is cut (see above)
    bad = runner.invoke(main, ["denoise", str(src), "--spread-at", "chain"])
    assert bad.exit_code == 2 and "spread-at" in bad.output

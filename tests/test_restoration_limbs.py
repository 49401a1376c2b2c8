"""The limb test: whole chains that reach beyond ``limb_length * sqrt(threshold area)``.

and beyond ``limb_ratio`` times their anchor's radius. The tests of the length pin
``limb_ratio=0`` (:data:`NO_RATIO`): the body's circles (radius about 50 px) would otherwise
set the floor (25 px beyond the 22 px prong).
"""

import json

import numpy as np
import pytest
from click.testing import CliRunner

import medial_denoise as md
from medial_denoise.cli import main as cli
from medial_denoise.synthetic import SHAPE_NAMES, make_synthetic

PRONG_LENGTH = 22  # px out of the body's top side
NO_RATIO = {"limb_ratio": 0.0}


def body_with_prong_and_bump(height=100, prong_x=80):
    """A `height` x 200 px body with a 3 px wide prong out of its top and a 7 px bump below.

    For the default 100 px at 0.5 % the threshold area is 100.5 px² (square root 10.0): the
    prong (66 px²) and the bump (about 35 px²) are both pruned; the prong stands out 22 px,
    the bump 7 px. Returns the mask, the prong's pixels and the bump's pixels.
    """
    yy, xx = np.mgrid[: height + 60, :260]
    bottom = 30 + height
    body = (yy >= 30) & (yy < bottom) & (xx >= 30) & (xx < 230)
    prong = (yy >= 30 - PRONG_LENGTH) & (yy < 30) & (xx >= prong_x) & (xx < prong_x + 3)
    bump = (yy >= bottom) & (yy - bottom <= 7 - np.abs(xx - 155) * 7 / 5)
    return body | prong | bump, prong, bump


def covered(res, pixels):
    return np.count_nonzero(res.mask & pixels) / np.count_nonzero(pixels)


def test_a_limb_is_restored_whole_and_a_bump_is_not():
    mask, prong, bump = body_with_prong_and_bump()
    default = md.denoise(mask, **NO_RATIO)
    off = md.denoise(mask, limb_length=None)
    assert default.options.limb_length == 1.0
    assert covered(default, prong) == 1.0
    assert covered(off, prong) == 0.0  # the other tests reject it: a narrow base
    assert covered(default, bump) == covered(off, bump) == 0.0
    assert covered(md.denoise(mask, restore=False), prong) == 0.0  # pruning removes it


@pytest.mark.parametrize(
    ("limb_length", "threshold", "restored"),
    [
        (1.0, 0.005, True),  # sqrt(t A) = 10 px < 22 px
        (2.0, 0.005, True),  # 20 px
        (3.0, 0.005, False),  # 30 px
        (1.0, 0.02, True),  # 20 px
        (1.0, 0.03, False),  # 24.6 px
    ],
)
def test_the_limb_length_is_measured_in_square_roots_of_the_threshold_area(
    limb_length, threshold, restored
):
    mask, prong, _ = body_with_prong_and_bump()
    res = md.denoise(mask, threshold=threshold, limb_length=limb_length, **NO_RATIO)
    assert bool(covered(res, prong) > 0.9) is restored


def test_an_absolute_threshold_area_sets_the_same_length():
    mask, prong, _ = body_with_prong_and_bump()
    area = 0.005 * np.count_nonzero(mask)  # the objects' own area differs a little
    res = md.denoise(mask, threshold_area=area, **NO_RATIO)
    assert covered(res, prong) == 1.0
    longer = PRONG_LENGTH / np.sqrt(area) + 0.5
    res = md.denoise(mask, threshold_area=area, limb_length=longer, **NO_RATIO)
    assert covered(res, prong) < 0.9


@pytest.mark.parametrize(
    ("height", "ratio", "restored"),
    [
        (100, 0.5, False),  # circles of radius ~50 beside it: 22 px < 25 px
        (100, 0.4, True),  # 22 px > 20 px
        (60, 0.5, True),  # radius ~30: 22 px > 15 px
        (60, 1.0, False),  # 22 px < 30 px
    ],
)
def test_a_limb_must_also_outreach_a_ratio_of_its_anchors_radius(height, ratio, restored):
    # The prong in the middle of the top side hangs from the body's central axis, whose
    # circles touch both long sides: their radius is half the body's height. At 1 % the
    # prong (66 px²) is pruned from either body, and sqrt(t A) (14 or 11 px) is shorter
    # than it.
    mask, prong, _ = body_with_prong_and_bump(height, prong_x=120)
    res = md.denoise(mask, threshold=0.01, limb_ratio=ratio)
    assert res.options.limb_ratio == ratio
    assert bool(covered(res, prong) > 0.9) is restored
    # a limb or nothing: pruning removes it, and the other tests do not bring it back
    assert covered(md.denoise(mask, threshold=0.01, limb_length=None), prong) == 0.0


@pytest.mark.parametrize("threshold", [0.001, 0.002])
def test_the_ratio_keeps_noise_spikes_out_below_the_noise_scale(threshold):
    # Spikes of 3-6 px on 160 px shapes stand out farther than sqrt(t A) at these
    # thresholds (4-6 px): without the ratio the limb test restores spikes of noise.
    fractions = {}
    for ratio in (0.0, 0.5):
        left = []
        for name in SHAPE_NAMES:
            s = make_synthetic(name, resolution=160, count=8, size=(3, 6), rng=3)
            res = md.denoise(s.noisy_mask, threshold=threshold, limb_ratio=ratio)
            noise = s.noise_mask & ~s.clean_mask
            left.append(np.count_nonzero(res.mask & noise) / np.count_nonzero(noise))
        fractions[ratio] = np.mean(left)
    no_limbs = [
        np.count_nonzero(md.denoise(s.noisy_mask, threshold=threshold, limb_length=None).mask
                         & s.noise_mask & ~s.clean_mask)
        / np.count_nonzero(s.noise_mask & ~s.clean_mask)
        for s in (make_synthetic(n, resolution=160, count=8, size=(3, 6), rng=3)
                  for n in SHAPE_NAMES)
    ]  # fmt: skip
    assert fractions[0.5] < fractions[0.0]
    assert fractions[0.5] <= np.mean(no_limbs) + 0.02


@pytest.mark.parametrize("name", SHAPE_NAMES)
def test_limbs_only_add_pruned_nodes_and_never_grow_again(name):
    s = make_synthetic(name, resolution=160, count=8, size=(3, 6), rng=3)
    on = md.denoise(s.noisy_mask, threshold=0.005)
    off = md.denoise(s.noisy_mask, threshold=0.005, limb_length=None)
    assert np.array_equal(on.status == md.KEPT, off.status == md.KEPT)
    assert not ((off.status == md.RESTORED) & (on.status != md.RESTORED)).any()
    # along every restored chain the circles never grow by more than one spacing past the
    # smallest circle between the node and the kept node the chain hangs from
    restored = on.status == md.RESTORED
    parents, radii = np.asarray(on.parents), np.asarray(on.radii)
    spacing = np.asarray(on.object_spacings)[np.asarray(on.objects)]
    for v in np.flatnonzero(restored):
        u, smallest = v, radii[v]
        while restored[u]:
            u = parents[u]
            smallest = min(smallest, radii[u])
        assert radii[v] <= smallest + spacing[v] + 1e-9


@pytest.mark.parametrize("threshold", [0.002, 0.01, "auto"])
def test_the_stages_give_denoise_when_given_the_threshold(threshold):
    s = make_synthetic("animal", resolution=160, count=8, size=(3, 6), rng=5)
    axis = md.build_axis(s.noisy_mask)
    kept = md.prune(axis, threshold=threshold)
    restored = md.restore_features(axis, kept, threshold=threshold)
    staged = md.DenoiseResult.from_stages(axis, kept, restored, threshold=threshold)
    direct = md.denoise(s.noisy_mask, threshold=threshold, remove_specks=False, fill_holes=False)
    assert np.array_equal(staged.status, direct.status)


def test_the_paper_rule_pins_no_limbs():
    mask, prong, _ = body_with_prong_and_bump()
    res = md.denoise(mask, restoration="paper", limb_length=1.0)
    assert res.options.limb_length is None
    assert covered(res, prong) == 0.0


@pytest.mark.parametrize("bad", [0, -1, float("nan"), "long"])
def test_a_bad_limb_length_is_named(bad):
    with pytest.raises(md.InputError, match="limb_length"):
        md.denoise(np.ones((8, 8), bool), limb_length=bad)


@pytest.mark.parametrize("bad", [-0.5, float("nan"), float("inf"), "wide", None])
def test_a_bad_limb_ratio_is_named(bad):
    with pytest.raises(md.InputError, match="limb_ratio"):
        md.denoise(np.ones((8, 8), bool), limb_ratio=bad)


@pytest.mark.parametrize(("text", "value"), [("none", None), ("2.5", 2.5)])
def test_the_command_line_passes_and_records_the_limb_length(tmp_path, text, value):
    mask, prong, _ = body_with_prong_and_bump()
    np.save(tmp_path / "a.npy", mask)
    out = tmp_path / "out"
    args = ["denoise", str(tmp_path / "a.npy"), "-o", str(out), "-f", "axis"]
    run = CliRunner().invoke(cli, [*args, "--limb-length", text, "--limb-ratio", "0"])
    assert run.exit_code == 0, run.output
    doc = json.loads((out / "a.axis.json").read_text())
    assert doc["options"]["limb_length"] == value
    assert doc["options"]["limb_ratio"] == 0.0
    expected = md.denoise(mask, limb_length=value, **NO_RATIO)
    restored = sum(node["status"] == "restored" for node in doc["nodes"])
    assert restored == int(np.count_nonzero(expected.status == md.RESTORED))


@pytest.mark.parametrize("option", ["--limb-length", "--limb-ratio"])
def test_the_command_line_refuses_a_bad_limb_option(tmp_path, option):
    np.save(tmp_path / "a.npy", np.ones((8, 8), bool))
    run = CliRunner().invoke(cli, ["denoise", str(tmp_path / "a.npy"), option, "-2"])
    assert run.exit_code == 2
    assert option in run.output and "Traceback" not in run.output
    if option == "--limb-length":
        assert "none" in run.output

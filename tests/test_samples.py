"""The sample shapes shipped in the package (medial_denoise.samples)."""

import hashlib
import subprocess
import sys

import numpy as np
import pytest
from scipy import ndimage

import medial_denoise as md
from medial_denoise.errors import InputError
from medial_denoise.samples import SAMPLE_NAMES, load_sample, sample_synthetic

EIGHT = np.ones((3, 3), dtype=bool)


def digest(mask):
    return hashlib.sha256(np.packbits(mask).tobytes() + str(mask.shape).encode()).hexdigest()


def test_the_required_samples_are_there():
    assert {"pencil", "noisy-rectangle", "leaf", "holes"} <= set(SAMPLE_NAMES)
    assert len(set(SAMPLE_NAMES)) == len(SAMPLE_NAMES)


@pytest.mark.parametrize("name", SAMPLE_NAMES)
def test_sample_is_one_noisy_object_clear_of_the_border(name):
    mask = load_sample(name)
    assert mask.dtype == bool and mask.ndim == 2
    assert ndimage.label(mask, EIGHT)[1] == 1
    assert not (mask[0].any() or mask[-1].any() or mask[:, 0].any() or mask[:, -1].any())
    truth = sample_synthetic(name)
    assert np.array_equal(mask, truth.noisy_mask)
    assert truth.noise_mask.sum() > 0 and not (truth.noise_mask & truth.clean_mask).any()


@pytest.mark.parametrize("name", SAMPLE_NAMES)
def test_sample_is_a_fresh_array(name):
    first = load_sample(name)
    first[:] = ~first
    assert not np.array_equal(load_sample(name), first)


def test_samples_are_the_same_in_a_fresh_process():
    code = (
        "import hashlib, numpy as np\n"
        "from medial_denoise.samples import SAMPLE_NAMES, load_sample\n"
        "np.random.seed(12345)\n"  # global random state must not matter
        "for n in SAMPLE_NAMES:\n"
        "    m = load_sample(n)\n"
        "    print(hashlib.sha256(np.packbits(m).tobytes() + str(m.shape).encode()).hexdigest())\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert run.stdout.split() == [digest(load_sample(n)) for n in SAMPLE_NAMES]


def test_holes_sample_has_two_holes():
    mask = load_sample("holes")
    background, n = ndimage.label(~mask)
    assert n == 3  # the outside and two holes
    sizes = np.bincount(background.ravel())[1:]
    assert (sizes > 100).all()


def test_pencil_has_a_sharp_tip():
    assert sample_synthetic("pencil").corner_angles.min() < 30


def test_leaf_has_a_thin_stem():
    clean = sample_synthetic("leaf").clean_mask
    thickness = ndimage.distance_transform_edt(clean)
    assert thickness.max() > 20  # the blade is wide
    # Opening with a 9-pixel disc removes the stem: a long thin piece of the shape.
    disc = np.hypot(*np.mgrid[-4:5, -4:5]) <= 4
    removed = clean & ~ndimage.binary_opening(clean, disc)
    pieces, n = ndimage.label(removed, EIGHT)
    longest = max(np.ptp(np.argwhere(pieces == k), axis=0).max() for k in range(1, n + 1))
    assert longest > 40


def test_rectangle_is_noisy_on_one_side_only():
    s = sample_synthetic("noisy-rectangle")
    rows, cols = np.nonzero(s.noise_mask)
    ring = np.asarray(s.clean.exterior.coords)[:-1]
    # Distance of every noise pixel to each of the four sides.
    d = []
    for a, b in zip(ring, np.roll(ring, -1, axis=0), strict=True):
        t = np.clip(((np.column_stack([cols, rows]) - a) @ (b - a)) / ((b - a) @ (b - a)), 0, 1)
        d.append(np.hypot(*(np.column_stack([cols, rows]) - (a + t[:, None] * (b - a))).T))
    nearest = np.argmin(d, axis=0)
    assert len(np.unique(nearest)) == 1
    side = ring[(nearest[0] + 1) % 4] - ring[nearest[0]]
    longest = max(np.hypot(*(np.roll(ring, -1, axis=0) - ring).T))
    assert np.hypot(*side) == pytest.approx(longest)  # a long side


@pytest.mark.parametrize("name", SAMPLE_NAMES)
def test_denoising_a_sample_brings_it_closer_to_the_clean_shape(name):
    s = sample_synthetic(name)
    result = md.denoise(s.noisy_mask, threshold=0.005)
    assert (result.mask ^ s.clean_mask).sum() < (s.noisy_mask ^ s.clean_mask).sum()


def test_unknown_sample_names_the_choices():
    with pytest.raises(InputError, match="pencil"):
        load_sample("teapot")

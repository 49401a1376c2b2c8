"""What the limb test (``limb_length``, the default since 2026-12-19) costs.

Run from the repository root:

    python benchmarks/limb_cost.py [--repeat 7]

For a few inputs (a synthetic animal at 2048 px and a leaf at 4096 px with 200 protrusions
each, and the Otsu-thresholded ``skimage.data.coins()``), it times the restoration stage
(``md.restore_features`` on a built, pruned axis) and the whole ``md.denoise`` with
``limb_length=1`` (default) and ``limb_length=None``, interleaved, and prints medians and
their ratio. The machine is shared: read the ratios, measured side by side, not the times.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import medial_denoise as md
from medial_denoise.synthetic import make_synthetic


def inputs():
    from skimage import data, filters

    for name, side in (("animal", 2048), ("leaf", 4096)):
        s = make_synthetic(name, resolution=side, count=200, size=(4, 40), rng=1)
        yield f"{name} {side} px, 200 protrusions", s.noisy_mask
    coins = data.coins()
    yield "coins (Otsu)", coins > filters.threshold_otsu(coins)


def median_pair(run_on, run_off, repeat):
    """Interleaved medians (seconds) of two callables."""
    on, off = [], []
    for _ in range(repeat):
        for fn, out in ((run_on, on), (run_off, off)):
            t = time.perf_counter()
            fn()
            out.append(time.perf_counter() - t)
    return float(np.median(on)), float(np.median(off))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args(argv)
    print(
        "| input | nodes | restore ms, limbs / none | ratio | denoise ms, limbs / none | ratio |"
    )
    print("|---|---|---|---|---|---|")
    for name, mask in inputs():
        axis = md.build_axis(mask)
        kept = md.prune(axis, threshold=0.005)

        def stage(limb, axis=axis, kept=kept):
            return lambda: md.restore_features(axis, kept, threshold=0.005, limb_length=limb)

        def whole(limb, mask=mask):
            return lambda: md.denoise(mask, limb_length=limb)

        r_on, r_off = median_pair(stage(1.0), stage(None), args.repeat)
        d_on, d_off = median_pair(whole(1.0), whole(None), max(3, args.repeat // 2))
        print(
            f"| {name} | {axis.n_nodes} | {1000 * r_on:.0f} / {1000 * r_off:.0f} | "
            f"{r_on / r_off:.2f} | {1000 * d_on:.0f} / {1000 * d_off:.0f} | {d_on / d_off:.2f} |"
        )


if __name__ == "__main__":
    main()

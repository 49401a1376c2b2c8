"""Corner reach and bump tips kept, per restoration tolerance, on the synthetic shapes.

The figures behind the ``tolerance`` default in the README. For each of the 7 synthetic shapes
x 5 noise seeds x 3 thresholds (0.5, 1, 2 %), it reports over all true corners the median and
90th percentile distance from a corner to the reconstruction, the share within 2 px, and how
many protrusion tips (a protrusion's pixel farthest from the clean shape) are still
reconstructed. Run from the repository root:

    python benchmarks/restoration_tolerance.py
"""

import numpy as np
import shapely

import medial_denoise as md
from medial_denoise.reconstruction import reconstruct_geometry, reconstruct_mask
from medial_denoise.synthetic import SHAPE_NAMES, make_synthetic, rasterize

TOLERANCES = (0.0, 0.1, 0.15, 0.2, 0.3, 0.4)
THRESHOLDS = (0.005, 0.01, 0.02)


def protrusion_tips(s):
    tips = []
    for p in s.protrusions:
        pix = rasterize(p, shape=s.clean_mask.shape) & ~s.clean_mask
        if pix.sum() >= 3:
            rows, cols = np.nonzero(pix)
            far = np.argmax(shapely.distance(s.clean, shapely.points(np.c_[cols, rows])))
            tips.append((rows[far], cols[far]))
    return np.array(tips).reshape(-1, 2)


def main():
    methods = ["prune-only", *(f"tolerance {t}" for t in TOLERANCES)]
    reach = {m: [] for m in methods}
    kept_tips = dict.fromkeys(methods, 0)
    n_tips = 0
    for name in SHAPE_NAMES:
        for seed in range(1, 6):
            s = make_synthetic(name, resolution=256, count=10, size=(3, 6), rng=seed)
            tips = protrusion_tips(s)
            axis = md.build_axis(s.noisy_mask)
            for threshold in THRESHOLDS:
                kept = md.prune(axis, threshold=threshold)
                n_tips += len(tips)
                for m in methods:
                    sel = kept
                    if m != "prune-only":
                        tol = float(m.split()[1])
                        sel = kept | md.restore_features(axis, kept, tolerance=tol)
                    geom = reconstruct_geometry(axis, sel)
                    mask = reconstruct_mask(axis, sel)
                    reach[m] += [geom.distance(shapely.Point(c)) for c in s.corners]
                    kept_tips[m] += int(mask[tips[:, 0], tips[:, 1]].sum())
    print(f"{len(reach['prune-only'])} corners, {n_tips} protrusion tips")
    print("| method | median px | p90 px | within 2 px | protrusion tips kept |")
    print("|---|---|---|---|---|")
    for m in methods:
        r = np.array(reach[m])
        print(
            f"| {m} | {np.median(r):.2f} | {np.percentile(r, 90):.2f} | "
            f"{np.mean(r <= 2):.0%} | {kept_tips[m]} |"
        )


if __name__ == "__main__":
    main()

"""Unpruned fidelity: IoU of the threshold-0 reconstruction against each MPEG-7 silhouette.

With the whole axis kept, the union of circles should give back the input (method.md asks
IoU >= 0.99 on real shapes). Run from the repository root:

    python benchmarks/fidelity.py [--every K]

It prints the number of shapes, the minimum, 1st percentile and median IoU, the worst five
shapes, and the shapes whose axis is not one tree per object.
"""

import argparse
import time

import numpy as np

import medial_denoise as md
from medial_bench.data import MPEG7 as DATA
from medial_bench.data import load_gif


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--every", type=int, default=1, help="use every K-th file")
    args = parser.parse_args()
    files = sorted(DATA.glob("*.gif"))[:: args.every]
    if not files:
        raise SystemExit(f"no MPEG-7 GIFs under {DATA}")
    scores, split, t0 = {}, [], time.perf_counter()
    for f in files:
        mask = load_gif(f)
        res = md.denoise(mask, threshold=0.0)
        scores[f.name] = (res.mask & mask).sum() / (res.mask | mask).sum()
        if (res.parents < 0).sum() != res.n_objects - len(res.unprocessed):
            split.append(f.name)
    elapsed = time.perf_counter() - t0
    v = np.array(list(scores.values()))
    print(
        f"{len(v)} shapes in {elapsed:.1f} s: IoU min {v.min():.4f}, "
        f"1st percentile {np.percentile(v, 1):.4f}, median {np.median(v):.4f}, "
        f"{(v >= 0.99).mean():.1%} at or above 0.99"
    )
    for name in sorted(scores, key=scores.get)[:5]:
        print(f"  {name}: {scores[name]:.4f}")
    print(f"axis split into several trees in {len(split)} shapes: {split[:10]}")


if __name__ == "__main__":
    main()

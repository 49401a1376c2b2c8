"""What pruning alone leaves: the floor under any restoration rule's noise and protrusions.

Run from the repository root (the MPEG-7 half needs ``../shared/data``):

    python benchmarks/quality/floors.py [--per-class 3]

Restoration only adds nodes to the kept ones, and the reconstruction is the union of the
selected circles, so a restored shape holds every pixel of the pruned shape: what prune-only
leaves of the noise is left by every rule. For the quality benchmark's cases (``run.py``'s
synthetic shapes and MPEG-7 silhouettes, same seeds, threshold 0.5 %) this prints, per set:

- the pixels of the prune-only mask that a restoring rule's mask lacks (0 when the floor
  holds), for the default, the paper's rule and ``chains='all'``;
- the protrusions prune-only leaves (at least half their pixels in the mask, as
  ``protrusions_remaining`` counts them), with their size in pixels and the shape;
- the noise pixels prune-only leaves, and how many of them lie within 1.5 px of the clean
  outline (the caps of the kept circles at a pruned bump's base).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy import ndimage

if __package__ in (None, ""):  # run as a script: make ``medial_bench`` and ``run`` importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    sys.path.insert(0, str(Path(__file__).resolve().parent))

from run import MAIN_THRESHOLD, mpeg7_case, mpeg7_files, synthetic_case  # noqa: E402

import medial_denoise as md  # noqa: E402
from medial_denoise.synthetic import SHAPE_NAMES  # noqa: E402

RULES = {"default": {}, "paper": {"restoration": "paper"}, "chains=all": {"chains": "all"}}


def floors(name, case, totals):
    """Add one case's figures to `totals` (a dict of counters and lists)."""
    pruned = md.denoise(case.noisy_mask, threshold=MAIN_THRESHOLD, restore=False).mask
    for rule, opts in RULES.items():
        mask = md.denoise(case.noisy_mask, threshold=MAIN_THRESHOLD, **opts).mask
        totals["lost " + rule] += int((pruned & ~mask).sum())
    labels = case.protrusion_labels
    sizes = np.bincount(labels.ravel(), minlength=labels.max() + 1)
    left = np.bincount(labels[pruned], minlength=labels.max() + 1)
    present = (sizes > 0) & (left >= 0.5 * sizes)
    present[0] = False  # label 0 is not a protrusion
    for k in np.flatnonzero(present):
        totals["protrusions left"].append((name, int(sizes[k])))
    totals["protrusions"] += int((sizes[1:] > 0).sum())
    noise = pruned & (labels > 0)
    near = ndimage.distance_transform_edt(~case.clean_mask) <= 1.5
    totals["noise px"] += int(noise.sum())
    totals["noise px near the outline"] += int((noise & near).sum())


def report(title, totals):
    print(f"## {title}: {totals['cases']} cases, threshold {100 * MAIN_THRESHOLD:g} %")
    for rule in RULES:
        print(f"pixels of the prune-only mask missing from {rule}: {totals['lost ' + rule]}")
    left = totals["protrusions left"]
    sizes = sorted(size for _, size in left)
    shapes = sorted({name for name, _ in left})
    print(
        f"protrusions prune-only leaves: {len(left)} of {totals['protrusions']}"
        f" ({100 * len(left) / max(totals['protrusions'], 1):.1f} % pooled), sizes {sizes} px,"
        f" on {', '.join(shapes) or '-'}"
    )
    print(
        f"noise pixels prune-only leaves: {totals['noise px']}, of which"
        f" {totals['noise px near the outline']} within 1.5 px of the clean outline"
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--data",
        default=str(Path(__file__).resolve().parents[2].parent / "shared" / "data" / "mpeg7"),
    )
    ap.add_argument("--per-class", type=int, default=3)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--resolution", type=int, default=256)
    ap.add_argument("--max-side", type=int, default=400)
    args = ap.parse_args(argv)

    def new():
        return {"cases": 0, "protrusions left": []} | dict.fromkeys(
            ["protrusions", "noise px", "noise px near the outline"]
            + ["lost " + rule for rule in RULES],
            0,
        )

    synthetic = new()
    for name in SHAPE_NAMES:
        for seed in range(args.seeds):
            floors(f"{name}-{seed}", synthetic_case(name, seed, args.resolution), synthetic)
            synthetic["cases"] += 1
    report("synthetic", synthetic)
    if not Path(args.data).is_dir():
        print(f"no MPEG-7 data at {args.data}", file=sys.stderr)
        return
    mpeg7 = new()
    for i, path in enumerate(mpeg7_files(args.data, args.per_class)):
        case = mpeg7_case(str(path), 1000 + i, args.max_side)
        if case is not None:
            floors(path.stem, case, mpeg7)
            mpeg7["cases"] += 1
    report("mpeg7", mpeg7)


if __name__ == "__main__":
    main(sys.argv[1:])

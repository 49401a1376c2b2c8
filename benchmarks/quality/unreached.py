"""Where the corners the default restoration misses hang from: an end node or a side branch.

Run from the repository root (needs ``../shared/data``):

    python benchmarks/quality/unreached.py [--per-class 1]

For each MPEG-7 case of the quality benchmark (``run.py``'s cases, threshold 0.5 %), every
corner not reached within 2 px is traced to the axis node whose circle comes nearest it. If
that node is pruned, its *anchor* is the kept node its pruned subtree hangs from: an end node
of the pruned axis (the paper's rule can regrow from it) or a node with kept children (a side
branch, which only ``chains='all'`` regrows). Prints the counts.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: make ``medial_bench`` and ``run`` importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    sys.path.insert(0, str(Path(__file__).resolve().parent))

from run import MAIN_THRESHOLD, REACHED, mpeg7_case, mpeg7_files  # noqa: E402

import medial_denoise as md  # noqa: E402
from medial_bench import score  # noqa: E402


def classify(case, threshold=MAIN_THRESHOLD):
    """Counter of 'reached', 'kept nearest', 'end node', 'side branch' for one case."""
    res = md.denoise(case.noisy_mask, threshold=threshold)
    axis, kept = res.axis, res.status == md.KEPT
    shortfall = score(res.mask, case).tip_shortfall
    ends = kept & (axis.children_counts(kept) == 0)
    out = Counter()
    for corner, short in zip(case.corners, shortfall, strict=True):
        if short <= REACHED:
            out["reached"] += 1
            continue
        v = int(np.argmin(np.hypot(*(axis.centers - corner).T) - axis.radii))
        if res.status[v] != md.PRUNED:
            out["nearest circle kept or restored"] += 1
            continue
        while not kept[v]:
            v = int(axis.parents[v])
        out["anchor is an end node" if ends[v] else "anchor is a side branch"] += 1
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--data",
        default=str(Path(__file__).resolve().parents[2].parent / "shared" / "data" / "mpeg7"),
    )
    ap.add_argument("--per-class", type=int, default=1)
    ap.add_argument("--max-side", type=int, default=400)
    args = ap.parse_args(argv)
    total = Counter()
    for i, path in enumerate(mpeg7_files(args.data, args.per_class)):
        case = mpeg7_case(str(path), 1000 + i, args.max_side)
        if case is not None:
            total += classify(case)
    corners = sum(total.values())
    for key, n in total.most_common():
        print(f"{key}: {n} of {corners} corners ({100 * n / max(corners, 1):.0f} %)")


if __name__ == "__main__":
    main(sys.argv[1:])

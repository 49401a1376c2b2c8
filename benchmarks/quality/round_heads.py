"""Restored nodes, growing chains and longest restored reach on round-headed shapes.

Run from the repository root (needs ../shared/data/mpeg7 and scikit-image's sample data):

    python benchmarks/quality/round_heads.py

For octopus-1, octopus-2, spring-1 (full-size MPEG-7 silhouettes) and Otsu-thresholded
``skimage.data.coins()``, prints per restoration variant: restored nodes / restored chains
whose circles grow again (``medial_bench.growing_chains``) / the largest distance in pixels
from a restored node to the kept node its chain hangs from.
"""

from __future__ import annotations

import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: make ``medial_bench`` importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import medial_denoise as md  # noqa: E402
from medial_bench import growing_chains, longest_reach  # noqa: E402
from medial_bench.data import MPEG7, load_gif  # noqa: E402

VARIANTS = {
    "default": {},
    "spread_at=head": {"spread_at": "head"},
    "turn=60": {"min_turn": 60.0},
    "spread=50": {"min_spread": 50.0},
    "chains=all": {"chains": "all"},
    "chains=all turn=60": {"chains": "all", "min_turn": 60.0},
    "chains=all spread=60 turn=15": {"chains": "all", "min_spread": 60.0, "min_turn": 15.0},
}


def inputs():
    from skimage import data, filters

    out = {n: load_gif(MPEG7 / f"{n}.gif") for n in ("octopus-2", "spring-1", "octopus-1")}
    im = data.coins()
    out["Otsu coins"] = im > filters.threshold_otsu(im)
    return out


def main():
    print("| input | " + " | ".join(VARIANTS) + " |")
    print("|---|" + "---|" * len(VARIANTS))
    for name, mask in inputs().items():
        cells = []
        for kw in VARIANTS.values():
            r = md.denoise(mask, **kw)
            n = int((r.status == md.RESTORED).sum())
            cells.append(f"{n} / {growing_chains(r)} / {longest_reach(r):.0f}")
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()

"""Quality benchmark: our medial-axis denoising against prune-only, unpruned and skan peers.

Run from the repository root:

    python benchmarks/quality/run.py            # full run, rewrites BENCHMARKS.md (quality)
    python benchmarks/quality/run.py --quick    # a few shapes, prints only

Inputs: the built-in synthetic shapes (``medial_denoise.synthetic``, several noise seeds) and
MPEG-7 silhouettes from ``../shared/data/mpeg7`` with injected protrusions, the original
silhouette as ground truth. Every method sees the same noisy masks. Outputs: a markdown
table on stdout, ``benchmarks/quality/figures/*.png``, ``benchmarks/quality/results.json``
and the section of BENCHMARKS.md between the quality markers.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import re
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: make ``medial_bench`` importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import medial_denoise as md  # noqa: E402
from medial_bench import (  # noqa: E402
    axis_ends,
    growing_chains,
    length_for_threshold,
    prune_skeleton,
    reconstruct_from_skeleton,
    score,
    skeleton_ends,
    skeletonize_mask,
    synthetic_from_mask,
    tip_reach,
)
from medial_bench.data import MPEG7  # noqa: E402
from medial_denoise.errors import InputError  # noqa: E402
from medial_denoise.synthetic import SHAPE_NAMES, make_synthetic  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
FIGURES = HERE / "figures"
MAIN_THRESHOLD = 0.005
THRESHOLDS = (0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05)
NOISE_COUNT = 10
NOISE_SCALE = (0.025, 0.05)  # protrusion height as a fraction of sqrt(object area)
REACHED = 2.0  # a corner counts as reached when its tip shortfall is at most this (px)

# name -> keyword arguments of md.denoise (the threshold is added per run). Each variant
# pins the rules its name stands for: _ENDS are the defaults of 2026-12-13 (chains from end
# nodes only, tolerance 0.1, no slope ceiling, no spread test); the spread tests of the
# research rows are at the chain's head (the rule they were measured with, 2026-12-14).
_OLD = {"limb_length": None}  # every rule before the limb test (2026-12-19)
_HEAD = {"spread_at": "head", **_OLD}
_ENDS = {"chains": "ends", "max_slope": None, "tolerance": 0.1, "min_spread": 0.0, **_HEAD}
_DEP = {"chains": "departure", "max_slope": 0.9, "tolerance": 0.1, "min_spread": 0.0, **_HEAD}
OURS = {
    "unpruned": {"restore": False, "fixed_threshold": 0.0},
    "prune-only": {"restore": False},
    "paper": {"restoration": "paper"},
    "segment tol=0.2 (0.1.0 default)": {**_ENDS, "restoration": "segment", "tolerance": 0.2},
    "average tol=0": {**_ENDS, "tolerance": 0.0},
    "average tol=0.1 (2026-12-13 default)": {**_ENDS},
    "average tol=0.2": {**_ENDS, "tolerance": 0.2},
    "average tol=0.1 min_gain=1": {**_ENDS, "min_gain": 1.0},
    "average tol=0.1 chains=all": {**_ENDS, "chains": "all"},
    # restoration research (qa): side chains tested on how they leave the kept axis, and a
    # ceiling on the slope of any chain (the scale axis's test)
    "average tol=0.1 chains=departure": {**_DEP, "max_slope": None},
    "average tol=0.1 max_slope=0.9": {**_ENDS, "max_slope": 0.9},
    "departure max_slope=0.9 tol=0.1": {**_DEP},
    "departure max_slope=0.95 tol=0.1": {**_DEP, "max_slope": 0.95},
    "departure max_slope=0.85 tol=0.15": {**_DEP, "max_slope": 0.85, "tolerance": 0.15},
    "departure max_slope=0.9 tol=0.1 min_gain=1": {**_DEP, "min_gain": 1.0},
    "departure max_slope=0.9 tol=0.1 ligature=0.9": {**_DEP, "ligature": 0.9},
    # boundary-scale chain tests (min_turn, min_spread: "Restoration research: qb")
    "average tol=0.1 turn=60": {**_ENDS, "min_turn": 60.0},
    "average tol=0.1 spread=50": {**_ENDS, "min_spread": 50.0},
    "average tol=0.1 chains=all spread=60 turn=15": {
        **_ENDS,
        "chains": "all",
        "min_spread": 60.0,
        "min_turn": 15.0,
    },
    "departure max_slope=0.9 tol=0.1 spread=50": {**_DEP, "min_spread": 50.0},
    "departure max_slope=0.9 tol=0.15 spread=50 (2026-12-14 default)": {**_HEAD},
    "departure max_slope=0.9 tol=0.2 spread=50": {**_HEAD, "tolerance": 0.2},
    # the spread test at every link of a chain (session 4): spread_at='links'
    "links spread=40": {"min_spread": 40.0, **_OLD},
    "links spread=50 (2026-12-19 morning default)": {**_OLD},
    "links spread=60": {"min_spread": 60.0, **_OLD},
    "links spread=50 tol=0.25": {"tolerance": 0.25, **_OLD},
    "links spread=50 max_slope=none": {"max_slope": None, **_OLD},
    # whole chains that reach beyond limb_length * sqrt(threshold area) (2026-12-19), and
    # (session 6) beyond limb_ratio times their anchor's radius
    "limbs 0.75 ratio=0": {"limb_length": 0.75, "limb_ratio": 0.0},
    "limbs 1 ratio=0 (previous default)": {"limb_ratio": 0.0},
    "limbs 1.5 ratio=0": {"limb_length": 1.5, "limb_ratio": 0.0},
    "limbs 1 ratio=0.25": {"limb_ratio": 0.25},
    "limbs 1 ratio=0.5 (default)": {},
    "limbs 0.75 ratio=0.5": {"limb_length": 0.75},
    "segment stretch-gradient tol=0.2": {
        **_ENDS,
        "restoration": "segment",
        "gradient": "stretch",
        "tolerance": 0.2,
    },
}
PEERS = ("skan skeletonize", "skan medial_axis")
# what md.denoise does (checked in main())
DEFAULT = "limbs 1 ratio=0.5 (default)"
PREVIOUS = "limbs 1 ratio=0 (previous default)"
SWEPT = ("prune-only", DEFAULT, PREVIOUS, "paper", "segment tol=0.2 (0.1.0 default)", *PEERS)


# ----------------------------------------------------------------------------- inputs
def noise_size(mask):
    s = np.sqrt(np.count_nonzero(mask))
    return max(2.0, NOISE_SCALE[0] * s), max(2.5, NOISE_SCALE[1] * s)


def synthetic_case(name, seed, resolution):
    area = make_synthetic(name, resolution=resolution, count=0).clean_mask
    return make_synthetic(
        name, resolution=resolution, count=NOISE_COUNT, size=noise_size(area), rng=seed
    )


def load_silhouette(path, max_side):
    from PIL import Image

    img = Image.open(path).convert("L")
    if max(img.size) > max_side:  # keep the benchmark fast; the downscaled mask is the truth
        f = max_side / max(img.size)
        img = img.resize((max(1, round(img.width * f)), max(1, round(img.height * f))))
    mask = np.asarray(img) > 127
    pad = int(np.ceil(4 * noise_size(mask)[1]))  # room for protrusions at the image border
    return np.pad(mask, pad)


def mpeg7_case(path, seed, max_side):
    """The silhouette with noise; fewer, then smaller protrusions where they do not fit."""
    mask = load_silhouette(path, max_side)
    lo, hi = noise_size(mask)
    for count, shrink in ((NOISE_COUNT, 1), (NOISE_COUNT // 2, 1), (NOISE_COUNT // 2, 2)):
        try:
            return synthetic_from_mask(
                mask,
                name=Path(path).stem,
                count=count,
                size=(max(2.0, lo / shrink), max(2.5, hi / shrink)),
                corner_scale=max(4.0, 0.03 * np.sqrt(mask.sum())),
                rng=seed,
            )
        except InputError:
            continue
    return None


def mpeg7_files(data_dir, per_class):
    by_class = {}
    for p in sorted(Path(data_dir).glob("*.gif")):
        by_class.setdefault(p.stem.rsplit("-", 1)[0], []).append(p)
    key = lambda p: int(re.sub(r"\D", "", p.stem.rsplit("-", 1)[1]) or 0)  # noqa: E731
    return [p for cls in sorted(by_class) for p in sorted(by_class[cls], key=key)[:per_class]]


# ----------------------------------------------------------------------------- methods
def run_ours(mask, threshold, options):
    opts = dict(options)
    threshold = opts.pop("fixed_threshold", threshold)
    t = time.perf_counter()
    res = md.denoise(mask, threshold=threshold, **opts)
    seconds = time.perf_counter() - t
    return res.mask, axis_ends(res), seconds, growing_chains(res)


class Peer:
    """A scikit-image skeleton computed once per case, pruned with skan per threshold."""

    def __init__(self, mask, method):
        t = time.perf_counter()
        self.skeleton, self.distance = skeletonize_mask(mask, method=method, rng=0)
        self.seconds = time.perf_counter() - t
        self.area = np.count_nonzero(mask)

    def run(self, threshold):
        t = time.perf_counter()
        sk = prune_skeleton(self.skeleton, min_length=length_for_threshold(threshold, self.area))
        rec = reconstruct_from_skeleton(sk, self.distance)
        ends = skeleton_ends(sk, self.distance)
        return rec, ends, self.seconds + time.perf_counter() - t, None


def large_corners(case):
    """Which true corners are features larger than the largest protrusion the noise can have.

    A corner's *prominence* is how far it lies outside what pruning alone (at
    ``MAIN_THRESHOLD``) keeps of the clean shape, beyond the clean mask's own shortfall: the
    height of the feature that pruning removes there. It is computed once, on the clean
    mask, so every method is scored on the same corners. A corner is *large* when its
    prominence exceeds the largest injected height (:func:`noise_size`): no protrusion of the
    noise stands out that far.
    """
    clean = case.clean_mask
    pruned = md.denoise(clean, threshold=MAIN_THRESHOLD, restore=False).mask
    prominence = tip_reach(pruned, case.corners) - tip_reach(clean, case.corners)
    return prominence > noise_size(clean)[1]


def evaluate_case(args):
    """All methods on one case: every threshold for the swept ones, MAIN for the others."""
    kind, spec, sweep = args
    case = synthetic_case(*spec) if kind == "synthetic" else mpeg7_case(*spec)
    if case is None:
        return []
    rows = []
    large = [bool(v) for v in large_corners(case)]

    def record(method, threshold, run, *args):
        try:
            rec, ends, seconds, growing = run(*args)
        except Exception as exc:  # a crash is a result too: count it, keep going
            rows.append(
                {
                    "set": kind,
                    "case": case.name,
                    "method": method,
                    "threshold": threshold,
                    "failed": f"{type(exc).__name__}: {exc}"[:200],
                }
            )
            return
        full = score(rec, case, ends=ends, seconds=seconds)
        raw = full.tip_shortfall
        sc = full.as_dict()
        sc.update(
            set=kind,
            case=case.name,
            method=method,
            threshold=threshold,
            clean_area=int(case.clean_mask.sum()),
            shortfalls=[float(v) for v in raw],
            reached=int(np.count_nonzero(raw <= REACHED)),
            large=large,
            growing=growing,
        )
        rows.append(sc)

    thresholds = THRESHOLDS if sweep else (MAIN_THRESHOLD,)
    for name, options in OURS.items():
        ts = thresholds if name in SWEPT else (MAIN_THRESHOLD,)
        for t in ts:
            record(name, t, run_ours, case.noisy_mask, t, options)
    for name in PEERS:
        peer = Peer(case.noisy_mask, name.split()[-1])
        for t in thresholds:
            record(name, t, peer.run, t)
    return rows


# ----------------------------------------------------------------------------- summary
def summarise(rows, kind, threshold):
    out = {}
    for method in [*OURS, *PEERS]:
        sel = [
            r
            for r in rows
            if r["set"] == kind
            and r["method"] == method
            and (r["threshold"] == threshold or method == "unpruned")
        ]
        failed = sum("failed" in r for r in sel)
        sel = [r for r in sel if "failed" not in r]
        if not sel:
            continue
        short = np.concatenate([r["shortfalls"] for r in sel]) if sel else np.empty(0)
        large = np.concatenate([r["large"] for r in sel]).astype(bool) if sel else short > 0
        corners = sum(r["corners"] for r in sel)
        out[method] = {
            "cases": len(sel),
            "failed": failed,
            "iou": float(np.median([r["iou"] for r in sel])),
            "symdiff_pct": float(
                np.median([100 * r["symmetric_difference"] / r["clean_area"] for r in sel])
            ),
            "hausdorff": float(np.median([r["hausdorff"] for r in sel])),
            "noise_pct": float(100 * np.mean([r["noise_remaining"] for r in sel])),
            "protrusions_pct": float(100 * np.mean([r["protrusions_remaining"] for r in sel])),
            "corners": corners,
            "shortfall_median": float(np.median(short)) if len(short) else None,
            "shortfall_p90": float(np.percentile(short, 90)) if len(short) else None,
            "reached_pct": float(100 * np.mean(short <= REACHED)) if len(short) else None,
            "corners_large": int(large.sum()),
            "reached_large_pct": (
                float(100 * np.mean(short[large] <= REACHED)) if large.any() else None
            ),
            "reached_small_pct": (
                float(100 * np.mean(short[~large] <= REACHED)) if (~large).any() else None
            ),
            "spurious": float(np.mean([r["spurious_ends"] for r in sel])),
            "missing_pct": (
                float(100 * sum(r["missing_corners"] for r in sel) / corners) if corners else None
            ),
            "ms": float(1000 * np.median([r["seconds"] for r in sel])),
            "growing": (
                None
                if any(r.get("growing") is None for r in sel)
                else int(sum(r["growing"] for r in sel))
            ),
        }
    return out


def fmt(v, spec):
    return "–" if v is None else format(v, spec)


def markdown_table(summary):
    head = (
        "| method | IoU | sym. diff. % | Hausdorff px | noise left % | protrusions left % "
        "| tip shortfall px (median / p90) | corners reached % | spurious ends | "
        "missing corners % | growing chains | time ms | failed runs |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    lines = []
    for m, s in summary.items():
        lines.append(
            f"| {m} | {s['iou']:.4f} | {s['symdiff_pct']:.2f} | {s['hausdorff']:.2f} | "
            f"{s['noise_pct']:.1f} | {s['protrusions_pct']:.1f} | "
            f"{fmt(s['shortfall_median'], '.2f')} / {fmt(s['shortfall_p90'], '.2f')} | "
            f"{fmt(s['reached_pct'], '.1f')} | {s['spurious']:.1f} | "
            f"{fmt(s['missing_pct'], '.1f')} | {fmt(s['growing'], 'd')} | {s['ms']:.0f} | "
            f"{s['failed']} |"
        )
    return head + "\n".join(lines) + "\n"


def size_table(summary):
    """Markdown table of corners reached, split at the largest height the noise can have."""
    lines = [
        "| method | corners reached % | of corners larger than any protrusion | "
        "of corners at most a protrusion's size |",
        "|---|---|---|---|",
    ]
    any_row = next(iter(summary.values()))
    n_large = any_row["corners_large"]
    n_small = any_row["corners"] - n_large
    for m in (DEFAULT, PREVIOUS, "paper", "segment tol=0.2 (0.1.0 default)", "prune-only", *PEERS):
        if m not in summary:
            continue
        s = summary[m]
        lines.append(
            f"| {m} | {fmt(s['reached_pct'], '.1f')} | {fmt(s['reached_large_pct'], '.1f')} | "
            f"{fmt(s['reached_small_pct'], '.1f')} |"
        )
    head = (
        f"Corners by size ({n_large} larger than the largest injected protrusion, {n_small} "
        "not; prominence: how far a corner lies outside the clean shape pruned alone)\n\n"
    )
    return head + "\n".join(lines) + "\n"


def per_class_table(rows, methods):
    """Markdown table of corners reached and noise left per MPEG-7 class, at MAIN."""
    sel = [
        r
        for r in rows
        if r["set"] == "mpeg7" and r["threshold"] == MAIN_THRESHOLD and "failed" not in r
    ]
    classes = sorted({r["case"].rsplit("-", 1)[0] for r in sel})
    head = "| class | shapes | corners | " + " | ".join(
        f"{m}: reached % / noise %" for m in methods
    )
    lines = [head + " |", "|---|---|---|" + "---|" * len(methods)]
    for cls in classes:
        cells = []
        count = corners = 0
        for m in methods:
            rs = [r for r in sel if r["method"] == m and r["case"].rsplit("-", 1)[0] == cls]
            count, corners = len(rs), sum(r["corners"] for r in rs)
            reached = sum(r["reached"] for r in rs)
            noise = 100 * np.mean([r["noise_remaining"] for r in rs]) if rs else float("nan")
            cells.append(
                f"{fmt(100 * reached / corners if corners else None, '.0f')} / {noise:.1f}"
            )
        lines.append(f"| {cls} | {count} | {corners} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------- plots
def save_small(fig, path, dpi=72):
    """Save a figure as a palette PNG (a few tens of kB, fit to commit)."""
    import matplotlib.pyplot as plt
    from PIL import Image

    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    Image.open(path).convert("RGB").quantize(colors=64).save(path, optimize=True)


def plot_sweep(rows, kind, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [
        ("protrusions_pct", "protrusions left (%)"),
        ("reached_pct", f"corners reached within {REACHED:g} px (%)"),
        ("iou", "IoU with the clean shape (median)"),
    ]
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.7), constrained_layout=True)
    xs = [100 * t for t in THRESHOLDS]
    main = THRESHOLDS.index(MAIN_THRESHOLD)
    for method in SWEPT:
        stats = [summarise(rows, kind, t).get(method) for t in THRESHOLDS]
        if not all(stats):
            continue
        style = "--" if method in PEERS else "-"
        for ax, (key, _) in zip(axes, panels, strict=False):
            ax.plot(xs, [s[key] for s in stats], style, marker="o", ms=3, label=method)
        noise = [s["protrusions_pct"] for s in stats]
        reach = [s["reached_pct"] for s in stats]
        (line,) = axes[3].plot(noise, reach, style, marker="o", ms=3)
        axes[3].plot(noise[main], reach[main], "*", ms=10, color=line.get_color())
    for ax, (_, label) in zip(axes, panels, strict=False):
        ax.set_xscale("log")
        ax.set_xlabel("threshold (% of object area)")
        ax.set_title(label, fontsize=10)
        ax.axvline(100 * MAIN_THRESHOLD, color="0.8", lw=0.8, zorder=0)
    axes[3].set_xlabel("protrusions left (%)")
    axes[3].set_ylabel("corners reached (%)")
    axes[3].set_title("trade-off over the sweep (star: 0.5 %)", fontsize=10)
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    n = sum(
        r["set"] == kind and r["method"] == "prune-only" and r["threshold"] == THRESHOLDS[0]
        for r in rows
    )
    fig.suptitle(
        f"Threshold sensitivity, {kind} set ({n} shapes); peers: branch length sqrt(t A)",
        fontsize=11,
    )
    save_small(fig, path)


def plot_examples(path, resolution):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = ("pencil", "animal", "neck")
    cols = ("noisy input", "prune-only", DEFAULT, "skan medial_axis")
    fig, axes = plt.subplots(len(names), len(cols), figsize=(11, 7), constrained_layout=True)
    for i, name in enumerate(names):
        case = synthetic_case(name, 0, resolution)
        outs = [case.noisy_mask]
        outs.append(run_ours(case.noisy_mask, MAIN_THRESHOLD, OURS["prune-only"])[0])
        outs.append(run_ours(case.noisy_mask, MAIN_THRESHOLD, OURS[DEFAULT])[0])
        outs.append(Peer(case.noisy_mask, "medial_axis").run(MAIN_THRESHOLD)[0])
        rows_, cols_ = np.nonzero(case.noisy_mask)
        for ax, col, rec in zip(axes[i], cols, outs, strict=True):
            img = np.ones(case.shape + (3,))
            img[rec & case.clean_mask] = (0.6, 0.6, 0.6)
            img[rec & case.noise_mask] = (0.85, 0.1, 0.1)  # noise still there
            img[~rec & case.clean_mask] = (0.2, 0.4, 1.0)  # clean shape lost
            ax.imshow(img, interpolation="nearest")
            ax.plot(*case.corners.T, "k+", ms=7, mew=0.8)
            ax.set_xlim(cols_.min() - 4, cols_.max() + 4)
            ax.set_ylim(rows_.max() + 4, rows_.min() - 4)
            ax.set_xticks([]), ax.set_yticks([])
            if i == 0:
                ax.set_title(col, fontsize=9)
    fig.suptitle(
        f"threshold {100 * MAIN_THRESHOLD:g} %: grey kept, red noise left, blue shape lost, "
        "+ true corners",
        fontsize=9,
    )
    save_small(fig, path)


# ----------------------------------------------------------------------------- report
def machine():
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        model = re.search(r"Model name:\s*(.+)", out).group(1).strip()
    except (OSError, subprocess.CalledProcessError, AttributeError):
        model = platform.processor() or "unknown CPU"
    return f"{model}, {os.cpu_count()} cores, Python {platform.python_version()}"


def verdict(summary, ours=DEFAULT):
    """Sentences naming the metrics on which a peer or prune-only beats ours."""
    higher = {
        "iou": True,
        "symdiff_pct": False,
        "hausdorff": False,
        "noise_pct": False,
        "protrusions_pct": False,
        "shortfall_median": False,
        "shortfall_p90": False,
        "reached_pct": True,
        "spurious": False,
        "missing_pct": False,
    }
    s0 = summary[ours]
    out = []
    for other in ("prune-only", *PEERS):
        s = summary.get(other)
        for key, up in higher.items():
            a, b = s0[key], s[key]
            if a is None or b is None:
                continue
            margin = 0.02 * max(abs(a), abs(b)) + 0.01  # ignore ties and rounding
            if (b > a + margin) if up else (b < a - margin):
                out.append(f"{other} beats ours on {key} ({b:.3g} vs {a:.3g})")
    return out


def headline(summary, label):
    parts = []
    for m in (DEFAULT, PREVIOUS, "paper", "segment tol=0.2 (0.1.0 default)", "prune-only", *PEERS):
        s = summary[m]
        parts.append(
            f"{m}: median tip shortfall {fmt(s['shortfall_median'], '.2f')} px, "
            f"{fmt(s['reached_pct'], '.0f')} % of corners reached "
            f"({fmt(s['reached_large_pct'], '.0f')} % of those larger than any protrusion), "
            f"noise left {s['noise_pct']:.1f} %"
        )
    return f"- **{label}** at {100 * MAIN_THRESHOLD:g} %: " + "; ".join(parts) + "."


def update_benchmarks_md(section):
    path = ROOT / "BENCHMARKS.md"
    text = path.read_text()
    start, end = "<!-- quality:start -->", "<!-- quality:end -->"
    if start not in text or end not in text:
        raise SystemExit(f"{path}: quality markers not found; not rewriting it")
    pre, rest = text.split(start, 1)
    _, post = rest.split(end, 1)
    tmp = path.with_suffix(".md.tmp")
    tmp.write_text(pre + start + "\n" + section.strip() + "\n" + end + post)
    tmp.replace(path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="few shapes; print, write nothing")
    ap.add_argument("--data", default=str(MPEG7))
    ap.add_argument("--per-class", type=int, default=3, help="MPEG-7 shapes per class")
    ap.add_argument("--sweep-per-class", type=int, default=1, help="of those, swept")
    ap.add_argument("--seeds", type=int, default=3, help="noise seeds per synthetic shape")
    ap.add_argument("--resolution", type=int, default=256)
    ap.add_argument("--max-side", type=int, default=400, help="MPEG-7 images downscaled to")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--records", help="also write every run's figures to this JSON file")
    ap.add_argument(
        "--holdout",
        action="store_true",
        help="the next silhouettes of each class and the next noise seeds (shapes the "
        "defaults were not chosen on), no sweep, no peers; print, write nothing",
    )
    ap.add_argument("--methods", help="comma-separated names of OURS to run (default: all)")
    args = ap.parse_args(argv)
    global PEERS  # noqa: PLW0603 - a hold-out or filtered run skips the peers
    if args.methods:
        names = [m.strip() for m in args.methods.split(",")]
        unknown = [m for m in names if m not in OURS]
        if unknown:
            raise SystemExit(f"unknown methods {unknown}; known: {list(OURS)}")
        for name in list(OURS):
            if name not in names:
                del OURS[name]
        PEERS = ()
    if DEFAULT in OURS and md.DenoiseOptions(**OURS[DEFAULT]) != md.DenoiseOptions():
        raise SystemExit(f"DEFAULT={DEFAULT!r} no longer matches md.denoise's defaults")
    if args.quick:
        args.seeds, args.per_class = 1, 0

    first_seed = args.seeds if args.holdout else 0
    tasks = [
        ("synthetic", (n, s, args.resolution), not args.holdout)
        for n in SHAPE_NAMES
        for s in range(first_seed, first_seed + args.seeds)
    ]
    files = mpeg7_files(args.data, args.per_class) if Path(args.data).is_dir() else []
    if args.holdout:
        PEERS = ()
        seen = set(map(str, files))
        more = mpeg7_files(args.data, 2 * args.per_class) if files else []
        files = [p for p in more if str(p) not in seen]
    if args.per_class and not files:
        print(f"warning: no MPEG-7 data at {args.data}; synthetic set only", file=sys.stderr)
    for i, p in enumerate(files):
        sweep = (i % args.per_class) < args.sweep_per_class and not args.holdout
        seed = (5000 if args.holdout else 1000) + i
        tasks.append(("mpeg7", (str(p), seed, args.max_side), sweep))

    t0 = time.perf_counter()
    rows = []
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        for out in pool.map(evaluate_case, tasks, chunksize=2):
            rows.extend(out)
    wall = time.perf_counter() - t0

    sets = [k for k in ("synthetic", "mpeg7") if any(r["set"] == k for r in rows)]
    n_mpeg7 = sum(r["set"] == "mpeg7" and r["method"] == "unpruned" for r in rows)
    skipped = (
        f" MPEG-7: the first {args.per_class} silhouettes of each class, {n_mpeg7} of "
        f"{len(files)} used ({len(files) - n_mpeg7} skipped: no room for protrusions away "
        f"from their detected corners), downscaled to at most {args.max_side} px; corners "
        "detected on the clean outline (angle at most 100 degrees at a scale of "
        "max(4, 0.03 sqrt(A)) px); one shape per class swept."
        if files
        else ""
    )
    tables, summaries = {}, {}
    for kind in sets:
        summaries[kind] = summarise(rows, kind, MAIN_THRESHOLD)
        first = next(iter(OURS))  # one row per shape at the main threshold
        n = sum(
            r["set"] == kind
            and r["method"] == first
            and (r["threshold"] == MAIN_THRESHOLD or first == "unpruned")
            for r in rows
        )
        tables[kind] = (
            f"**{kind}** ({n} shapes, threshold {100 * MAIN_THRESHOLD:g} % of each object's "
            f"area; peers prune end branches shorter than sqrt(t A))\n\n"
            + markdown_table(summaries[kind])
            + "\n"
            + size_table(summaries[kind])
        )
        print(tables[kind])
    print(f"wall time {wall:.0f} s with {args.jobs} processes, {len(rows)} runs")
    if args.quick or args.holdout or args.methods:
        return

    FIGURES.mkdir(exist_ok=True)
    for kind in sets:
        plot_sweep(rows, kind, FIGURES / f"sweep_{kind}.png")
    plot_examples(FIGURES / "examples.png", args.resolution)
    if "mpeg7" in sets:
        methods = (DEFAULT, "paper", "prune-only", "skan skeletonize")
        (HERE / "per_class.md").write_text(
            "# Quality per MPEG-7 class\n\nWritten by `python benchmarks/quality/run.py` "
            f"({dt.date.today().isoformat()}), threshold {100 * MAIN_THRESHOLD:g} %: corners "
            "reached within 2 px and noise pixels left, per class of the MPEG-7 set.\n\n"
            + per_class_table(rows, methods)
        )
    summary = {k: {str(t): summarise(rows, k, t) for t in THRESHOLDS} for k in sets}
    (HERE / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    if args.records:
        Path(args.records).write_text(json.dumps(rows) + "\n")

    command = "python benchmarks/quality/run.py" + (" " + " ".join(argv) if argv else "")
    notes = [headline(summaries[k], k) for k in sets]
    losses = [f"- {k}: " + "; ".join(verdict(summaries[k])) for k in sets if verdict(summaries[k])]
    figs = "\n".join(
        f"![{k} threshold sweep](benchmarks/quality/figures/sweep_{k}.png)" for k in sets
    )
    section = f"""
Date {dt.date.today().isoformat()}; machine {machine()}; command `{command}`
(wall time {wall:.0f} s, {args.jobs} processes). Noise: {NOISE_COUNT} protrusions (triangle,
spike, bump) of height {NOISE_SCALE[0]:g}-{NOISE_SCALE[1]:g} x sqrt(area) (at least 2 px) per
shape, away from the true corners. Tip shortfall: distance from a true corner to the
reconstruction minus that of the clean mask; a corner is reached within {REACHED:g} px.
IoU, Hausdorff and sym. diff. are medians over shapes; noise and protrusion fractions means;
'unpruned' is the whole axis (threshold 0). Definitions: `benchmarks/medial_bench/metrics.py`.
Synthetic: {len(SHAPE_NAMES)} shapes x {args.seeds} noise seeds at {args.resolution} px.{skipped}

{tables.get("synthetic", "")}
{tables.get("mpeg7", "")}
{figs}

![examples](benchmarks/quality/figures/examples.png)

Per MPEG-7 class: [benchmarks/quality/per_class.md](benchmarks/quality/per_class.md).

Headline numbers:
{chr(10).join(notes)}

Where ours loses:
{chr(10).join(losses) or "- nowhere on these metrics."}
{NOTE}
"""
    update_benchmarks_md(section)


NOTE = """
Why, as far as we can tell:
- **Peers and noise.** Branch-length pruning cannot tell a noise branch from a feature: a
  protrusion on a wide part of a shape grows a branch as long as the local radius, so at
  `L = sqrt(t A)` the skan peers keep most protrusions. To remove them `L` must exceed the local
  radius, and then the corner branches go too (the trade-off panel: no threshold gives a peer
  both). Where a peer beats ours on tip reach or missing corners at 0.5 %, it is because it
  keeps nearly everything, noise included.
- **The end-node rules lie on one trade-off curve.** Every end-node variant measured here
  (the paper's per-segment test with tolerance 0 to 0.2, the chain-averaged gradient with 0
  to 0.2, the heaviest instead of the smoothest child) trades MPEG-7 corners reached against
  noise left along roughly one curve: about 40 % of corners at 9-10 % noise, 53-55 % at
  15-17 %; `chains='all'` extends it to 65 % at 27 %. The injected protrusions (triangles,
  spikes and bumps of 2.5-5 % of sqrt(area)) are sharp features of the same size as the
  claws, toes and feather tips that make up most unreached MPEG-7 corners; the gradient
  test sees the same thing in both.
- **Where the unreached MPEG-7 corners are.** Of the corners the end-node rule misses, about
  three in four hang from a pruned side branch off a kept branch, not from an end node (83
  of the 106 unreached corners of the first silhouette of each class:
  `python benchmarks/quality/unreached.py`).
- **What the 2026-12-14 default changed (session 3).** `chains='departure'`
  regrows side chains but
  tests each on the slope of its first stretch against `gmax` scaled by the angle at which
  it leaves the kept axis (the paper's branch-node scaling, applied at the departure: a
  bump on a flat side leaves at about 90 degrees and must be nearly flat); `max_slope=0.9`
  caps every chain's limit (the scale axis's test: circles shrinking faster than 0.9 slide
  along a flat side into noise; a right angle shrinks at 0.71); `min_spread=50` keeps a
  chain only where the spokes from its anchor's centre to the two samples its subtree
  hangs from spread by 50 degrees or more (a rounded cap, not a bump on a side); the
  tolerance is 0.15. They were the first rule off the curve in the right direction on
  MPEG-7: 58.1 % of corners at 12.9 % noise, against 53.4 % at 15.3 % for the 2026-12-13
  default.
- **What the previous default changed (2026-12-14, session 4): the spread test at every link.**
  With `spread_at='links'` the chain stops before the first node whose chord (the triangle
  edge it shares with its parent) spreads by less than `min_spread` seen from its parent's
  centre: a rounded end is still regrown (seen from circles inside it, its chords span the
  end), a bump on that end is not (its base is a short chord seen from a large circle).
  Against the previous default on MPEG-7: noise left 11.4 % against 12.9 %, protrusions
  left 4.1 % against 5.9 %, spurious ends 0.31 against 0.46 a shape, Hausdorff 4.12 against
  4.24; it costs 0.8 points of corners (57.3 % against 58.1 %: 5 of 616 corners) and 0.0003
  of median IoU. The synthetic set is unchanged (all corners, prune-only's noise). The
  held-out set (`--holdout`) moves the same way (BENCHMARKS.md, "Restoration research:
  session 4"). With it the slope ceiling no longer matters (`max_slope=None` gives the same
  figures), and a larger tolerance buys corners back only with synthetic noise above
  prune-only's (tolerance 0.25: 58.9 % of MPEG-7 corners at 12.2 % noise, but 15.2 % of
  synthetic noise against 14.8 %).
- **What the default changes (2026-12-19, session 5): the limb test.** The tests above
  judge a chain by its slope and by how its base looks from the circle it hangs from, so
  they also reject a thin prong, toe or antenna leaving a wide body through a narrow base
  (the deer's antler prongs, the butterflies' antennae and tails). With `limb_length=1` a
  pruned branch whose whole chain (to where its circles grow again, no other test) reaches
  farther beyond its anchor's circle than sqrt(threshold area) is restored whole: it is
  smaller than the threshold but longer than it is wide. Against the previous default on
  MPEG-7: 58.9 % of corners against 57.3 % (84.8 % against 80.8 % of the corners larger
  than any protrusion), the same noise (11.4 %), 0.1 point more protrusions, median IoU
  0.9893 against 0.9889, p90 tip shortfall 6.54 against 6.96 px; the synthetic set is
  unchanged, and so is the count of growing chains (0: a limb's chain stops where its
  circles grow). `limbs 0.75` shows the rule's edge: at 0.75 sqrt(t A) = 0.053 sqrt(A) the
  limb length meets the injected heights (up to 0.05 sqrt(A)) and noise comes back (12.7 %);
  a thin spur of real noise longer than sqrt(t A) is a limb by this rule.
- **What the default changes (2026-12-19, session 6): the limb ratio.** Below the noise's
  scale sqrt(t A) is shorter than the injected spikes and the limb test regrew them (at
  0.1 %: 80.0 % of the MPEG-7 noise left against 62.9 % without it). With
  `limb_ratio=0.5` a limb must also reach farther than half its anchor's radius: a spike off
  a wide body is short beside the body's circle. Against the previous default every figure
  at 0.5 % is the same on both sets; over the sweep the MPEG-7 noise left falls from 80.0 to
  66.7 % at 0.1 % and from 35.9 to 33.5 % at 0.2 % (synthetic 82.7 to 73.8 % at 0.1 %), at
  0.4 points fewer corners there and one corner fewer at 1 % (BENCHMARKS.md, "Restoration
  research: limb ratio").
- **The goal is still far, and why.** The issue asks for 80 % of MPEG-7 corners with no more
  noise than prune-only (6.9 %) and at most 2 % of protrusions: the default is 21.1 points
  of corners, 4.5 points of noise and 2.2 points of protrusions away. By size it is met for
  the features larger than the noise (84.8 % of the 198 corners that stand farther outside
  the clean shape pruned alone than the largest protrusion can be high), and far for the
  418 noise-sized ones (46.7 %).
  `python benchmarks/quality/oracle.py` shows where the gap is. Restoring exactly the
  candidate chains (every pruned subtree under a kept node, followed to its end) that reach a
  corner would reach 91.9 % of the corners and add no noise pixel: the chains are there, the
  test cannot tell them from the noise. Of the 263 corners the 2026-12-14 default misses
  (before the limb test), 118 are the
  saw teeth along the petals of the three serrated classes device0-2 (every tooth is a
  corner), and 85 % of the missed corners' chains stand out of their anchor's circle by no
  more than 0.05 sqrt(A), the height of the largest injected protrusion. Feature by feature
  (ROC AUC of 13 chain measures: slopes, spreads, turns, gains, radii, chord, area), none
  separates corner chains from noise chains better than 0.86, and gradient boosting on all
  of them, cross-validated by class, needs 10 % added noise for 80 % of the corners
  (`benchmarks/quality/separability.py`, "Restoration research: separability").
- **Floors under every restoration rule.** Restored nodes only join the kept ones and the
  shape is the union of the selected circles, so a restored shape holds every pixel of the
  pruned one: over the 21 synthetic and 209 MPEG-7 cases, 0 pixels of the prune-only masks
  are missing from the default's, the paper's rule's or `chains='all'`'s
  (`python benchmarks/quality/floors.py`, 21 s; `tests/test_core_restoration.py` checks it).
  What pruning leaves is therefore left by every rule. "Noise left no more than
  prune-only's" asks a rule to restore no noise pixel at all. "At most 2 % of protrusions
  left" is below the synthetic set's floor: prune-only already leaves 4.9 % there (9 of 203
  protrusions, pooled 4.4 %). They are remnants of 1-10 pixels on the thin pencil, leaf
  and star, half of whose pixels lie under the caps of the kept circles at their base; of
  the 318 noise pixels prune-only leaves there, 306 lie within 1.5 px of the clean outline
  (MPEG-7: 3144 of 3715). No rule on top of this pruning can meet that goal, on that set.
- **IoU.** The median MPEG-7 IoU (0.9893) is 0.0002 below that of 0.1.0's default (segment
  test, tolerance 0.2: 0.9896), and lower on 102 of the 209 shapes (higher on 85, equal on
  22). The largest losses (frog-2, pocket-1 to -3, children-3, truck-01: 0.004-0.006) are
  the rims of round parts, which 0.1.0 filled with long chains across the round region (the
  9 growing chains of its row, the radial stars of the issue; the defaults grow none). The
  thin tips the previous default stopped short of win most of it back with the limb test:
  butterfly-3 0.9693 -> 0.9786 (tails, antennae), fish-3 0.9798 -> 0.9838 (fin), against
  0.9791 and 0.9852 for 0.1.0.
- **Shapes without corners keep restored noise** (heart, brick, bell in `per_class.md`):
  a protrusion on the continuation of a rounded or blunt end has the end's own taper, so it
  passes the gradient test. The paper's rule (tolerance 0) re-adds less there, and stops short
  of more corners elsewhere.
- **`direction`** ('stretch' vs 'segment') changes almost nothing on these sets: the
  branch-angle scaling rarely decides whether a chain is extended here.
- Thin shapes (pencil, leaf) keep some noise at 0.5 %: their area is small, so the same
  pixel-size protrusion is a larger fraction of it.
"""


if __name__ == "__main__":
    main(sys.argv[1:])

"""threshold='auto' against the oracle (the best swept threshold per shape) and the 0.5 % default.

Run from the repository root:

    python benchmarks/auto_threshold.py            # quality benchmark's cases (~10 min, 2 jobs)
    python benchmarks/auto_threshold.py --quick    # synthetic shapes, one seed (~1 min)

Cases are those of ``benchmarks/quality/run.py``: the synthetic shapes with known noise
(``--seeds`` noise seeds each) and the MPEG-7 silhouettes with injected protrusions (the first
``--per-class`` of each class, from ``../shared/data/mpeg7``). Each noisy mask is denoised
with the default options at every threshold of the quality sweep (``THRESHOLDS``, 0.05 % to
5 % of the object's area) and with ``threshold='auto'``.

The *oracle* of a shape is the swept threshold with the highest IoU with the clean shape
(the lowest such threshold on ties). For the oracle, the 0.5 % default and auto the script
prints the median IoU, the mean IoU gap to the oracle (oracle minus method), the share of
shapes within 0.001 IoU of the oracle, noise and protrusions left and corners reached within
2 px (definitions: the quality benchmark). For auto, also the chosen relative threshold
against the oracle's. The window and penalty of auto were tuned on the synthetic shapes
(seeds 0-2) and the first silhouette of every other MPEG-7 class (odd class indices): the
MPEG-7 rows are also given for the other classes alone ("held out").
"""

from __future__ import annotations

import argparse
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import medial_denoise as md  # noqa: E402
from quality import run as quality  # noqa: E402  (the quality benchmark's cases and metrics)

NEAR = 0.001  # IoU within this of the oracle counts as matching it
DEFAULT = md.DenoiseOptions().threshold


def _scores(case, res):
    s = quality.score(res.mask, case, ends=quality.axis_ends(res))
    short = np.asarray(s.tip_shortfall, dtype=float)
    return {
        "iou": float(s.iou),
        "noise": float(s.noise_remaining),
        "protrusions": float(s.protrusions_remaining),
        "corners": int(len(short)),
        "reached": int(np.count_nonzero(short <= quality.REACHED)),
    }


def evaluate_case(task):
    """Every swept threshold and 'auto' on one case; None if the case cannot be made."""
    kind, spec, held_out = task
    case = quality.synthetic_case(*spec) if kind == "synthetic" else quality.mpeg7_case(*spec)
    if case is None:
        return None
    sweep = [_scores(case, md.denoise(case.noisy_mask, threshold=t)) for t in quality.THRESHOLDS]
    t0 = time.perf_counter()
    res = md.denoise(case.noisy_mask, threshold="auto")
    seconds = time.perf_counter() - t0
    auto = _scores(case, res)
    big = int(np.argmax(res.object_areas))
    auto["relative"] = float(res.object_thresholds[big] / res.object_areas[big])
    auto["seconds"] = seconds
    best = int(np.argmax([s["iou"] for s in sweep]))  # first maximum: the lowest threshold
    oracle = dict(sweep[best], relative=quality.THRESHOLDS[best])
    default = sweep[quality.THRESHOLDS.index(DEFAULT)]
    return {
        "set": kind,
        "held_out": held_out,
        "case": case.name,
        "oracle": oracle,
        "default": default,
        "auto": auto,
    }


def summarise(rows):
    """Summary lines of one group of cases, as markdown table rows."""
    out = []
    oracle = np.array([r["oracle"]["iou"] for r in rows])
    for method in ("oracle", "default", "auto"):
        sel = [r[method] for r in rows]
        iou = np.array([s["iou"] for s in sel])
        corners = sum(s["corners"] for s in sel)
        reached = sum(s["reached"] for s in sel)
        out.append(
            f"| {method if method != 'default' else f'{100 * DEFAULT:g} % (default)'} | "
            f"{np.median(iou):.4f} | {np.mean(oracle - iou):.4f} | "
            f"{100 * np.mean(oracle - iou <= NEAR):.0f} | "
            f"{100 * np.mean([s['noise'] for s in sel]):.1f} | "
            f"{100 * np.mean([s['protrusions'] for s in sel]):.1f} | "
            f"{100 * reached / corners if corners else float('nan'):.1f} |"
        )
    ratio = np.log10([r["auto"]["relative"] / r["oracle"]["relative"] for r in rows])
    rel = [100 * r["auto"]["relative"] for r in rows]
    note = (
        f"auto's threshold: median {np.median(rel):.2f} % of the area (range {min(rel):.2f}-"
        f"{max(rel):.2f} %), median |log10(auto / oracle)| {np.median(np.abs(ratio)):.2f}; "
        f"auto beats 0.5 % on {sum(r['auto']['iou'] > r['default']['iou'] + 1e-4 for r in rows)}"
        f" shapes, loses on {sum(r['auto']['iou'] < r['default']['iou'] - 1e-4 for r in rows)}"
        f" (IoU by more than 1e-4) of {len(rows)}"
    )
    return out, note


HEAD = (
    "| threshold | IoU (median) | IoU gap to oracle (mean) | within 0.001 of oracle % | "
    "noise left % | protrusions left % | corners reached % |\n|---|---|---|---|---|---|---|"
)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="synthetic shapes, one seed")
    ap.add_argument("--data", default=str(quality.ROOT.parent / "shared" / "data" / "mpeg7"))
    ap.add_argument("--per-class", type=int, default=3, help="MPEG-7 shapes per class")
    ap.add_argument("--seeds", type=int, default=3, help="noise seeds per synthetic shape")
    ap.add_argument("--resolution", type=int, default=256)
    ap.add_argument("--max-side", type=int, default=400, help="MPEG-7 images downscaled to")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args(argv)
    if args.quick:
        args.seeds, args.per_class = 1, 0
    tasks = [
        ("synthetic", (name, seed, args.resolution), False)
        for name in quality.SHAPE_NAMES
        for seed in range(args.seeds)
    ]
    files = quality.mpeg7_files(args.data, args.per_class) if Path(args.data).is_dir() else []
    classes = sorted({p.stem.rsplit("-", 1)[0] for p in files})
    tuned = set(classes[1::2])
    for i, p in enumerate(files):  # seeds as in the quality benchmark
        held_out = p.stem.rsplit("-", 1)[0] not in tuned
        tasks.append(("mpeg7", (str(p), 1000 + i, args.max_side), held_out))
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        rows = [r for r in pool.map(evaluate_case, tasks, chunksize=2) if r is not None]
    wall = time.perf_counter() - t0
    groups = [
        ("synthetic", [r for r in rows if r["set"] == "synthetic"]),
        ("MPEG-7", [r for r in rows if r["set"] == "mpeg7"]),
        ("MPEG-7, held-out classes", [r for r in rows if r["set"] == "mpeg7" and r["held_out"]]),
    ]
    for label, sel in groups:
        if not sel:
            continue
        lines, note = summarise(sel)
        print(f"\n**{label}** ({len(sel)} shapes)\n\n{HEAD}\n" + "\n".join(lines) + f"\n\n{note}.")
    seconds = [r["auto"]["seconds"] for r in rows]
    print(f"\nmedian time of a denoise with 'auto' {1000 * np.median(seconds):.0f} ms")
    print(f"wall time {wall:.0f} s with {args.jobs} processes, {len(rows)} shapes")


if __name__ == "__main__":
    main(sys.argv[1:])

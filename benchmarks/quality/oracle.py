"""How far any chain-by-chain restoration rule can go: an oracle over candidate chains.

Run from the repository root (needs ``../shared/data``):

    python benchmarks/quality/oracle.py [--per-class 3] [--holdout] [--dump chains.npz]

For each MPEG-7 case of the quality benchmark (``run.py``'s cases, threshold 0.5 %), every
pruned subtree hanging from a kept node is a *candidate chain*: from its first pruned node,
the smoothest children down to where the circles grow again (the default's test with no
gradient limit, no slope ceiling and no spread test). Each candidate is reconstructed on top
of the pruned axis alone, and labelled by what it adds: the true corners it newly reaches
within 2 px (*corner chain*) and the noise pixels it brings back (*noise chain*).

Prints (1) the oracle: restoring exactly the chains that reach a corner and add no noise
pixel, an upper bound for any rule that restores or rejects whole candidate chains; (2) the
same accounting for the default rule; (3) how well each chain feature separates corner
chains from noise chains (ROC AUC, 0.5 is chance). With ``--dump`` the per-chain table is
saved for further study.
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: make ``medial_bench`` and ``run`` importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    sys.path.insert(0, str(Path(__file__).resolve().parent))

from run import MAIN_THRESHOLD, REACHED, mpeg7_case, mpeg7_files  # noqa: E402

import medial_denoise as md  # noqa: E402
from medial_bench import tip_reach  # noqa: E402
from medial_denoise._chains import restore_chains  # noqa: E402
from medial_denoise._excursion import _chords, chord_spreads, stretch_turns  # noqa: E402
from medial_denoise._side import departure_scales, first_stretch  # noqa: E402
from medial_denoise.reconstruction import reconstruct_mask  # noqa: E402
from medial_denoise.restoration import _axial_gradients, _gmax  # noqa: E402

FEATURES = (
    "end",  # anchor has no kept child
    "gmax",  # gmax of the anchor (defaults' gradient and direction)
    "first_slope",  # slope of the chain's first stretch
    "tip_slope",  # (r_e - r_tip) / |c_tip - c_e|, tip: the node of largest gain
    "departure",  # (90 - theta) / 90 at the anchor
    "spread",  # degrees between the spokes to the chord's ends
    "turn",  # degrees the boundary turns across the stretch
    "gain_s",  # largest |c - c_e| + r - r_e over the chain, / sqrt(object area)
    "gain_r",  # the same, / r_e
    "anchor_r_s",  # r_e / sqrt(object area)
    "chord_s",  # chord length / sqrt(object area)
    "aspect",  # gain / chord
    "area_frac",  # pruned subtree area / object area
    "tip_r_h",  # smallest radius over the chain, in sample spacings
    "tip_r_e",  # smallest radius over the chain / r_e
)


def _chain_heads(parents, kept, nodes):
    """Head (first pruned node below a kept node) of each of `nodes`."""
    head = nodes.copy()
    for _ in range(100000):
        up = ~kept[parents[head]]
        if not up.any():
            return head
        head[up] = parents[head[up]]
    raise RuntimeError("chain too long")


def chains_of_case(case, threshold=MAIN_THRESHOLD):
    """Per-candidate-chain features and labels for one case (dict of equal-length arrays)."""
    res = md.denoise(case.noisy_mask, threshold=threshold)
    axis = res.axis
    kept = res.status == md.KEPT
    default = res.status == md.RESTORED
    shape = case.noisy_mask.shape
    g = _axial_gradients(axis, "segment")
    gmax = _gmax(axis, kept, "stretch", g)
    cand = restore_chains(
        axis, kept, gmax, g, starts="all", tolerance=1e9, max_slope=None, min_spread=0.0
    )
    nodes = np.flatnonzero(cand)
    empty = {k: np.zeros(0) for k in (*FEATURES, "corners", "noise", "default", "case")}
    base_rec = reconstruct_mask(axis, kept, image_shape=shape)
    base = tip_reach(case.clean_mask, case.corners)
    base_short = tip_reach(base_rec, case.corners) - base
    todo = base_short > REACHED
    # what the default rule itself adds (its chains may stop partway)
    own = {
        "corners": int(np.count_nonzero(tip_reach(res.mask, case.corners) - base <= REACHED))
        - int(np.count_nonzero(~todo)),
        "noise": int(np.count_nonzero(res.mask & case.noise_mask & ~base_rec)),
        "name": case.name,
    }
    if len(nodes) == 0:
        return empty, int(todo.sum()), len(case.corners), own
    heads_of = _chain_heads(axis.parents, kept, nodes)
    heads, inv = np.unique(heads_of, return_inverse=True)
    anchors = axis.parents[heads]
    obj = axis.objects[heads]
    areas = np.asarray(axis.object_areas, dtype=float)
    s = np.sqrt(areas[obj])
    c, r = axis.centers, axis.radii
    e = anchors[inv]
    gain = np.hypot(*(c[nodes] - c[e]).T) + r[nodes] - r[e]
    best = np.full(len(heads), -np.inf)
    np.maximum.at(best, inv, gain)
    rmin = np.full(len(heads), np.inf)
    np.minimum.at(rmin, inv, r[nodes])
    tip = np.zeros(len(heads), dtype=np.int64)
    is_best = gain >= best[inv]
    tip[inv[is_best]] = nodes[is_best]
    dtip = np.hypot(*(c[tip] - c[anchors]).T)
    tip_slope = np.where(dtip > 0, (r[anchors] - r[tip]) / np.maximum(dtip, 1e-12), 0.0)
    step = -np.ones(axis.n_nodes, dtype=np.int64)
    ch = nodes[cand[axis.parents[nodes]]]
    step[axis.parents[ch]] = ch
    last, first = first_stretch(axis, heads, anchors, step)
    dep = departure_scales(axis, anchors, last)
    spread = np.degrees(chord_spreads(axis, anchors, heads))
    turn = np.degrees(stretch_turns(axis, anchors, heads))
    ca, cb, _, has_chord = _chords(axis, anchors, heads)
    chord = np.where(has_chord, np.hypot(*(axis.samples[ca] - axis.samples[cb]).T), np.nan)
    corners = np.zeros(len(heads), dtype=np.int64)
    noise = np.zeros(len(heads), dtype=np.int64)
    default_on = np.zeros(len(heads), dtype=bool)
    np.logical_or.at(default_on, inv, default[nodes])
    nkids = axis.children_counts(kept)
    noise_new = case.noise_mask & ~base_rec
    for i in range(len(heads)):
        sel = kept.copy()
        sel[nodes[inv == i]] = True
        rec = reconstruct_mask(axis, sel, image_shape=shape)
        noise[i] = np.count_nonzero(rec & noise_new)
        if todo.any():
            short = tip_reach(rec, case.corners[todo]) - base[todo]
            corners[i] = np.count_nonzero(short <= REACHED)
    out = {
        "end": (nkids[anchors] == 0).astype(float),
        "gmax": gmax[anchors],
        "first_slope": first,
        "tip_slope": tip_slope,
        "departure": dep,
        "spread": spread,
        "turn": turn,
        "gain_s": best / s,
        "gain_r": best / np.maximum(r[anchors], 1e-12),
        "anchor_r_s": r[anchors] / s,
        "chord_s": chord / s,
        "aspect": best / np.maximum(chord, 1e-12),
        "area_frac": axis.subtree_areas[heads] / areas[obj],
        "tip_r_h": rmin / axis.boundary.spacings[obj],
        "tip_r_e": rmin / np.maximum(r[anchors], 1e-12),
        "corners": corners.astype(float),
        "noise": noise.astype(float),
        "default": default_on.astype(float),
    }
    return out, int(todo.sum()), len(case.corners), own


def _one(args):
    i, path, seed, max_side = args
    case = mpeg7_case(str(path), seed, max_side)
    if case is None:
        return None
    table, todo, total, own = chains_of_case(case)
    table["case"] = np.full(len(table["end"]), i, dtype=float)
    return table, todo, total, int(np.count_nonzero(case.noise_mask)), own


def auc(pos, neg):
    """ROC AUC of a score: the chance a random positive scores above a random negative."""
    pos, neg = pos[np.isfinite(pos)], neg[np.isfinite(neg)]
    if not len(pos) or not len(neg):
        return float("nan")
    allv = np.concatenate([pos, neg])
    ranks = np.argsort(np.argsort(allv, kind="stable"), kind="stable") + 1.0
    # average ranks of ties
    order = np.argsort(allv, kind="stable")
    sv = allv[order]
    _, start, counts = np.unique(sv, return_index=True, return_counts=True)
    avg = start + (counts + 1) / 2.0
    ranks[order] = np.repeat(avg, counts)
    return float((ranks[: len(pos)].sum() - len(pos) * (len(pos) + 1) / 2) / (len(pos) * len(neg)))


DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "mpeg7"


def chain_table(data=DATA, *, per_class=3, holdout=False, max_side=400, jobs=2):
    """The per-chain table of the main (or hold-out) MPEG-7 cases, with its totals.

    Returns ``(table, todo, total, noise_px, names, shapes)``: ``table`` maps each of
    `FEATURES`, ``corners``, ``noise``, ``default`` and ``case`` to one value per candidate
    chain; ``names[int(table["case"][k])]`` is the case (file stem) of chain ``k``; `todo`,
    `total` and `noise_px` are the corners not reached by the pruned axis, all corners and
    all noise pixels of the shapes that could be made; `shapes` has one dict per such shape:
    its ``name``, ``todo`` and what the default rule adds as it restores (``corners``,
    ``noise``).
    """
    files = mpeg7_files(data, 2 * per_class if holdout else per_class)
    if holdout:
        by = {}
        for p in files:
            by.setdefault(p.stem.rsplit("-", 1)[0], []).append(p)
        files = [p for v in by.values() for p in v[per_class:]]
    seed0 = 5000 if holdout else 1000  # run.py's noise seeds
    work = [(i, p, seed0 + i, max_side) for i, p in enumerate(files)]
    with ProcessPoolExecutor(jobs) as ex:
        parts = [p for p in ex.map(_one, work, chunksize=2) if p is not None]
    table = {k: np.concatenate([p[0][k] for p in parts]) for k in parts[0][0]}
    todo = sum(p[1] for p in parts)
    total = sum(p[2] for p in parts)
    noise_px = sum(p[3] for p in parts)
    shapes = [{**p[4], "todo": p[1]} for p in parts]
    return table, todo, total, noise_px, [p.stem for p in files], shapes


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(DATA))
    ap.add_argument("--per-class", type=int, default=3)
    ap.add_argument("--holdout", action="store_true", help="silhouettes 4-6 of each class")
    ap.add_argument("--max-side", type=int, default=400)
    ap.add_argument("--dump", help="save the per-chain table (.npz)")
    ap.add_argument("-j", "--jobs", type=int, default=2)
    args = ap.parse_args(argv)
    table, todo, total, noise_px, names, shapes = chain_table(
        args.data,
        per_class=args.per_class,
        holdout=args.holdout,
        max_side=args.max_side,
        jobs=args.jobs,
    )
    if args.dump:
        np.savez(
            args.dump,
            **table,
            todo=todo,
            total=total,
            noise_px=noise_px,
            names=np.array(names),
            n_shapes=len(shapes),
            default_corners=sum(p["corners"] for p in shapes),
            default_noise=sum(p["noise"] for p in shapes),
        )
    corner = table["corners"] > 0
    noisy = table["noise"] > 0
    print(f"{len(shapes)} shapes, {total} corners, {todo} not reached by the pruned axis alone;")
    print(f"{len(corner)} candidate chains: {corner.sum()} reach a corner,")
    print(f"{noisy.sum()} add noise, {(corner & noisy).sum()} do both.")

    def account(sel, name):
        # corners: summed per chain (a corner reached by two chains counts twice: an upper bound)
        print(
            f"{name}: {sel.sum()} chains, corners newly reached <= "
            f"{100 * table['corners'][sel].sum() / total:.1f} % of all corners, "
            f"noise pixels added {100 * table['noise'][sel].sum() / noise_px:.1f} % of all noise"
        )

    account(corner & ~noisy, "oracle (corner chains adding no noise)")
    account(corner, "every corner chain")
    account(table["default"] > 0, "chains the default rule starts, whole")
    own = {k: sum(p[k] for p in shapes) for k in ("corners", "noise")}
    print(
        f"default rule, as it restores: corners newly reached {100 * own['corners'] / total:.1f} "
        f"% of all corners, noise pixels added {100 * own['noise'] / noise_px:.1f} % of all noise"
    )
    account(np.ones(len(corner), dtype=bool), "every candidate")
    missed_by_class = {}
    for p in shapes:
        cls = p["name"].rsplit("-", 1)[0]
        missed = p["todo"] - p["corners"]
        missed_by_class[cls] = missed_by_class.get(cls, 0) + missed
    n_missed = sum(missed_by_class.values())
    worst = sorted(missed_by_class.items(), key=lambda kv: -kv[1])[:8]
    print(
        f"corners the default misses: {n_missed}; most in "
        + ", ".join(f"{k} {v}" for k, v in worst)
    )
    lost = corner & (table["default"] == 0)
    for cap in (0.025, 0.05):
        share = np.mean(table["gain_s"][lost] <= cap) if lost.any() else float("nan")
        print(
            f"  corner chains the default does not start whose tip stands out at most {cap:g} "
            f"sqrt(A) beyond the anchor circle (the injected heights: 0.025-0.05): "
            f"{100 * share:.0f} %"
        )
    print("\nfeature AUC, corner chains (no noise) vs noise chains (no corner):")
    pos, neg = corner & ~noisy, noisy & ~corner
    for f in FEATURES:
        a = auc(table[f][pos], table[f][neg])
        qp, qn = (np.round(np.nanpercentile(table[f][m], [25, 50, 75]), 3) for m in (pos, neg))
        print(f"  {f:12s} AUC {a:.3f}  corner q25/50/75 {qp}  noise {qn}")


if __name__ == "__main__":
    main(sys.argv[1:])

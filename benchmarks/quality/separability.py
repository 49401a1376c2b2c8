"""How well can any whole-chain rule on the oracle's chain features separate corners from noise?

Run from the repository root (needs ``../shared/data`` and the ``bench`` extra, for
scikit-learn):

    python benchmarks/quality/separability.py [--holdout] [--cache DIR] [--forward 3]

The per-chain table is ``oracle.py``'s (every pruned subtree under a kept node of each MPEG-7
case, followed to its end, labelled by the corners it newly reaches and the noise pixels it
adds, 13 geometric features). A flexible learned classifier is fitted to predict "corner
chain" (reaches a corner) from the features, with sample weights that make the trade-off about
noise pixels: a negative chain weighs its noise pixels plus ``--floor`` (a chain adding
neither still costs a spurious end), the positives are scaled to the same total weight. The
models are scored out of fold, with folds GROUPED BY MPEG-7 CLASS (5-fold GroupKFold), so a
model is never scored on a class it saw. Sweeping the decision threshold over the out-of-fold
scores gives the Pareto curve: corners newly reached (% of all corners) against noise pixels
added (% of all noise pixels), with ``oracle.py``'s accounting (a corner reached by two chains
counts twice). Models: logistic regression (standardised features; the simple baseline),
gradient boosting (HistGradientBoostingClassifier; the flexible bound), a depth-3 decision
tree (a rule a person can read) and, fitting nothing, a single threshold on ``gain_r``.

With ``--holdout`` the models fitted on the whole main set score the hold-out set
(silhouettes 4-6 of each class, seeds 5000+), at thresholds chosen on the main set's
out-of-fold curve for each noise budget (the honest point) and by a sweep on the hold-out
set itself (its own best curve). Permutation importance (per fold, on the fold's test chains)
says which features carry the signal; ``--forward K`` adds a greedy forward selection of K
features (most corners at low added noise), ``--sensitivity`` the boosting curve under other
weights, parameters and per-case context features. The tables take ~30 s each on 2 cores;
``--cache DIR`` keeps them (same .npz as ``oracle.py --dump``).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: make ``oracle`` and ``run`` importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    sys.path.insert(0, str(Path(__file__).resolve().parent))

from oracle import DATA, FEATURES, chain_table  # noqa: E402

BUDGETS = (0.0, 0.5, 1.0, 2.0, 5.0)  # noise added, % of all noise pixels
FOLDS = 5
FIGURE = Path(__file__).resolve().parent / "figures" / "separability.png"


# ----------------------------------------------------------------------------- data
def load_table(path=None, *, holdout=False, per_class=3, jobs=2, data=DATA):
    """The chain table (dict of arrays plus totals), from `path` if it exists, else computed."""
    if path is not None and Path(path).exists():
        z = np.load(path)
        d = {k: z[k] for k in z.files}
    else:
        table, todo, total, noise_px, names, shapes = chain_table(
            data, per_class=per_class, holdout=holdout, jobs=jobs
        )
        d = {**table, "todo": todo, "total": total, "noise_px": noise_px}
        d["names"], d["n_shapes"] = np.array(names), len(shapes)
        d["default_corners"] = sum(p["corners"] for p in shapes)
        d["default_noise"] = sum(p["noise"] for p in shapes)
        if path is not None:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            np.savez(path, **d)
    names = np.asarray(d["names"]).astype(str)
    d["cls"] = np.array([n.rsplit("-", 1)[0] for n in names])[d["case"].astype(int)]
    d["X"] = np.column_stack([d[f] for f in FEATURES])
    d["y"] = (d["corners"] > 0).astype(int)
    return d


def weights(d, floor):
    """Negatives weigh noise pixels + floor; positives (by corners) rescaled to the same total."""
    neg = np.where(d["y"] == 0, d["noise"] + floor, 0.0)
    pos = np.where(d["y"] == 1, d["corners"], 0.0)
    return neg + pos * neg.sum() / max(pos.sum(), 1e-12)


# ----------------------------------------------------------------------------- models
def make_model(kind, **boost):
    """A fresh, deterministic scikit-learn classifier of the given kind.

    ``boost`` overrides HistGradientBoostingClassifier parameters of ``"boosting"``;
    ``"boosting-small"`` is a cheaper, shallower boosting (forward selection, sensitivity).
    """
    from sklearn.ensemble import HistGradientBoostingClassifier
    from sklearn.impute import SimpleImputer
    from sklearn.linear_model import LogisticRegression
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.tree import DecisionTreeClassifier

    if kind == "logistic":
        return make_pipeline(
            SimpleImputer(strategy="median"), StandardScaler(), LogisticRegression(max_iter=5000)
        )
    if kind == "boosting-small":
        kind, boost = "boosting", {"max_iter": 150, "max_leaf_nodes": 7, "min_samples_leaf": 80}
    if kind == "boosting":
        params = {
            "max_iter": 300,
            "learning_rate": 0.05,
            "max_leaf_nodes": 15,
            "min_samples_leaf": 40,
            "l2_regularization": 1.0,
            **boost,
        }
        return HistGradientBoostingClassifier(**params, early_stopping=False, random_state=0)
    if kind == "tree3":
        return make_pipeline(
            SimpleImputer(strategy="median"),
            DecisionTreeClassifier(max_depth=3, min_samples_leaf=30, random_state=0),
        )
    raise KeyError(kind)


MODELS = ("logistic", "boosting", "tree3")


def folds(d):
    """(train, test) index pairs of a 5-fold cross-validation grouped by MPEG-7 class."""
    from sklearn.model_selection import GroupKFold

    return list(GroupKFold(n_splits=FOLDS).split(d["X"], d["y"], groups=d["cls"]))


def oof_scores(d, w, kind, cols=None, splits=None, X=None, **boost):
    """Out-of-fold scores of one model kind (on columns `cols` of `X`), and the fold models."""
    cols = slice(None) if cols is None else list(cols)
    X = (d["X"] if X is None else X)[:, cols]
    s = np.full(len(X), np.nan)
    fitted = []
    for tr, te in splits if splits is not None else folds(d):
        m = make_model(kind, **boost).fit(X[tr], d["y"][tr], **_fit_w(kind, w[tr]))
        s[te] = m.predict_proba(X[te])[:, 1]
        fitted.append((m, te))
    return s, fitted


def _fit_w(kind, w):
    """The ``fit`` keyword passing sample weights `w` to a model of `kind`."""
    step = {"logistic": "logisticregression__", "tree3": "decisiontreeclassifier__"}
    return {step.get(kind, "") + "sample_weight": w}


# ----------------------------------------------------------------------------- curves
def pareto(score, d):
    """Selecting chains with score >= t for every t: corners %, noise %, neither, thresholds.

    Ties are taken together (one point per distinct score), from the highest score down;
    the first point (nothing selected) is (0, 0).
    """
    order = np.argsort(-score, kind="stable")
    s = score[order]
    last = np.r_[np.flatnonzero(np.diff(s) != 0), len(s) - 1]
    corners = np.r_[0.0, np.cumsum(d["corners"][order])[last]] * 100 / d["total"]
    noise = np.r_[0.0, np.cumsum(d["noise"][order])[last]] * 100 / d["noise_px"]
    neither = (d["corners"] == 0) & (d["noise"] == 0)
    nn = np.r_[0, np.cumsum(neither[order])[last]]
    return corners, noise, nn, np.r_[np.inf, s[last]]


def best_at(curve, budget):
    """(corners %, noise %, neither, threshold) of the most corners at noise <= budget %."""
    c, n, nn, t = curve
    ok = np.flatnonzero(n <= budget + 1e-9)
    i = ok[np.argmax(c[ok])]  # first of the maxima: the least noise among them
    return c[i], n[i], int(nn[i]), t[i]


def at_threshold(score, d, t):
    """(corners %, noise %, neither) selecting chains with score >= t."""
    sel = score >= t
    nn = int((sel & (d["corners"] == 0) & (d["noise"] == 0)).sum())
    return (
        100 * d["corners"][sel].sum() / d["total"],
        100 * d["noise"][sel].sum() / d["noise_px"],
        nn,
    )


def rule_point(sel, d):
    """(corners %, noise %, neither) of a fixed selection of chains."""
    return at_threshold(sel.astype(float), d, 0.5)


def weighted_auc(d, w, score):
    from sklearn.metrics import roc_auc_score

    return float(roc_auc_score(d["y"], score, sample_weight=w))


# ----------------------------------------------------------------------------- report
def reference_points(d):
    """The default rule (whole chains it starts; as it restores) and the oracle, as points."""
    whole = rule_point(d["default"] > 0, d)
    own = (100 * d["default_corners"] / d["total"], 100 * d["default_noise"] / d["noise_px"], -1)
    oracle = rule_point((d["corners"] > 0) & (d["noise"] == 0), d)
    return [
        ("default, the whole chains it starts", whole, "ks"),
        ("default as it restores", own, "kD"),
        ("oracle", oracle, "k*"),
    ]


def print_budgets(name, curve, d, refs):
    pts = [best_at(curve, b) for b in BUDGETS]
    cells = "  ".join(
        f"<={b:g}%: {p[0]:5.1f} ({p[2]:4d} n.)" for b, p in zip(BUDGETS, pts, strict=True)
    )
    print(f"  {name:9s} corners % at noise added {cells}")
    c, n = curve[0], curve[1]
    for goal in (70.0, 80.0):
        ok = c >= goal
        need = f"{n[ok].min():.1f} % noise added" if ok.any() else "never (every candidate)"
        print(f"  {'':9s} {goal:g} % of the corners needs {need}")
    for label, (c_def, n_def, _), _ in refs[:2]:
        ok = c >= c_def - 1e-9
        n_at = n[ok].min() if ok.any() else float("nan")
        print(
            f"  {'':9s} vs {label}: at its noise ({n_def:.1f} %) {best_at(curve, n_def)[0]:.1f} "
            f"% corners; at its corners ({c_def:.1f} %) {n_at:.1f} % noise"
        )
    return pts


def print_refs(refs):
    for label, (c, n, nn), _ in refs:
        extra = f", {nn} neither" if nn >= 0 else ""
        print(f"  {label}: {c:.1f} % corners, {n:.1f} % noise added{extra}")


def permutation(d, w, fitted, base_curve, reps, rng):
    """Mean drop (over `reps` shuffles within each test fold) of corners at <= 1 % and AUC."""
    base1 = best_at(base_curve, 1.0)[0]
    score0 = np.full(len(d["y"]), np.nan)
    for m, te in fitted:
        score0[te] = m.predict_proba(d["X"][te])[:, 1]
    auc0 = weighted_auc(d, w, score0)
    out = {}
    for j, f in enumerate(FEATURES):
        drops = []
        for _ in range(reps):
            s = np.full(len(d["y"]), np.nan)
            for m, te in fitted:
                Xp = d["X"][te].copy()
                Xp[:, j] = Xp[rng.permutation(len(te)), j]
                s[te] = m.predict_proba(Xp)[:, 1]
            drops.append((base1 - best_at(pareto(s, d), 1.0)[0], auc0 - weighted_auc(d, w, s)))
        out[f] = np.mean(drops, axis=0)
    return out


def _key(curve):
    """Mean corners % at noise added <= 0.5, 1, 2 and 5 %: one number for a curve's low end."""
    return float(np.mean([best_at(curve, b)[0] for b in BUDGETS[1:]]))


def forward(d, w, k, splits):
    """Greedy forward selection of `k` features (small boosting) by `_key` of the OOF curve."""
    chosen, rows = [], []
    for _ in range(k):
        best = None
        for j in range(len(FEATURES)):
            if j in chosen:
                continue
            s, _ = oof_scores(d, w, "boosting-small", cols=[*chosen, j], splits=splits)
            cur = pareto(s, d)
            key = (_key(cur), best_at(cur, 1.0)[0], best_at(cur, 5.0)[0])
            if best is None or key[0] > best[0][0]:
                best = (key, j)
        chosen.append(best[1])
        rows.append(([FEATURES[i] for i in chosen], *best[0]))
    return rows


def case_ranks(d):
    """Each feature's percentile rank among the candidate chains of the same case."""
    R = np.zeros_like(d["X"])
    case = d["case"].astype(int)
    order = np.lexsort((np.arange(len(case)), case))
    starts = np.r_[0, np.flatnonzero(np.diff(case[order])) + 1, len(case)]
    for a, b in zip(starts[:-1], starts[1:], strict=True):  # one loop per case, not per chain
        i = order[a:b]
        R[i] = (np.argsort(np.argsort(d["X"][i], axis=0, kind="stable"), axis=0) + 0.5) / len(i)
    return R


def sensitivity(d, splits):
    """Boosting's OOF low end under other weights, parameters and per-case context features."""
    w1 = weights(d, 1.0)
    small = {"max_iter": 150, "max_leaf_nodes": 7, "min_samples_leaf": 80}
    big = {"max_iter": 600, "max_leaf_nodes": 31, "min_samples_leaf": 20}
    runs = [(f"floor {f:g}", weights(d, f), {}, None) for f in (0.0, 0.1, 1.0, 10.0)]
    runs += [
        ("no weights", np.ones(len(d["y"])), {}, None),
        ("150 iterations, 7 leaves, >= 80 per leaf", w1, small, None),
        ("600 iterations, 31 leaves, >= 20 per leaf", w1, big, None),
        (
            f"+ per-case percentile ranks ({2 * len(FEATURES)} features)",
            w1,
            {},
            np.hstack([d["X"], case_ranks(d)]),
        ),
    ]
    from sklearn.model_selection import KFold

    everything = np.arange(len(d["y"]))
    other = [
        ("ungrouped 5-fold (a class on both sides)", KFold(FOLDS, shuffle=True, random_state=0)),
        ("in sample (fitted on the chains scored)", [(everything, everything)]),
    ]
    for name, w, boost, X in runs + [(n, w1, {}, None) for n, _ in other]:
        sp = dict(other).get(name, splits)
        sp = list(sp.split(d["X"])) if hasattr(sp, "split") else sp
        s, _ = oof_scores(d, w, "boosting", splits=sp, X=X, **boost)
        cur = pareto(s, d)
        cells = "  ".join(f"<={b:g}%: {best_at(cur, b)[0]:5.1f}" for b in BUDGETS)
        print(f"  {name:42s} {cells}", flush=True)


def pair_rule(d, w, splits, pair=("gain_r", "departure"), budgets=(1.0, 5.0)):
    """A two-feature boosting read as a rule: least first feature selected per second's bin.

    The thresholds are those of the budgets on the pair's out-of-fold curve; the model read is
    the one fitted on the whole main set (its scores are close to, not equal to, the folds').
    Returns what the figure needs: the model, the thresholds and the OOF curve.
    """
    cols = [FEATURES.index(f) for f in pair]
    s, _ = oof_scores(d, w, "boosting-small", cols=cols, splits=splits)
    cur = pareto(s, d)
    ts = [best_at(cur, b)[3] for b in budgets]
    m = make_model("boosting-small").fit(d["X"][:, cols], d["y"], sample_weight=w)
    xs = np.geomspace(0.01, 20, 400)
    edges = np.linspace(0, 1, 11)
    print(
        f"\n{pair[0]} + {pair[1]} (small boosting) read as a rule: least {pair[0]} selected "
        f"for {pair[1]} in each bin (at the threshold of each budget on the OOF curve):"
    )
    for b, t in zip(budgets, ts, strict=True):
        c, n, nn = at_threshold(s, d, t)
        cells = []
        for lo, hi in zip(edges[:-1], edges[1:], strict=True):
            mid = 0.5 * (lo + hi)
            grid = np.column_stack([xs, np.full_like(xs, mid)])
            on = m.predict_proba(grid)[:, 1] >= t
            cells.append(f"{xs[on].min():5.2f}" if on.any() else "  -  ")
            cells[-1] += "*" if on.any() and not on[np.argmax(on) :].all() else " "
        print(f"  noise <= {b:g} % (OOF {c:.1f} % corners at {n:.1f} % noise, {nn} neither):")
        heads = (f"{lo:.1f}-{hi:.1f}" for lo, hi in zip(edges[:-1], edges[1:], strict=True))
        print("    " + " ".join(heads))
        print("    " + " ".join(f"{x:>7s}" for x in cells))
    print("  (* not monotone: some larger values in the bin are not selected; - none selected)")
    return m, ts, cur, pair


RULES = (0.5, 0.64, 0.8, 1.0)  # gain_r floors of the fixed two-feature rules printed


def print_rules(d, name):
    """Fixed rules read off the pair: restore when gain_r >= a, or >= 1.3 if departure < 0.3."""
    for a in RULES:
        sel = (d["gain_r"] >= a) & ((d["departure"] >= 0.3) | (d["gain_r"] >= 1.3))
        c, n, nn = rule_point(sel, d)
        print(
            f"  {name}: gain_r >= {a:g} and (departure >= 0.3 or gain_r >= 1.3): "
            f"{c:5.1f} % corners, {n:4.1f} % noise added, {nn} neither"
        )


def pair_figure(path, d, rule):
    """Corner, noise and 'neither' chains in the pair's plane, with the rule's boundaries."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m, ts, _, pair = rule
    x, y = d[pair[0]], d[pair[1]]
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    nn = (d["corners"] == 0) & (d["noise"] == 0)
    ax.scatter(x[nn], y[nn], s=2, c="0.8", label="neither", rasterized=True)
    no = d["noise"] > 0
    ax.scatter(
        x[no], y[no], s=2 + d["noise"][no] / 5, c="C3", alpha=0.4, lw=0, label="noise chains"
    )
    co = d["corners"] > 0
    ax.scatter(x[co], y[co], s=8, c="C0", marker="^", label="corner chains")
    gx, gy = np.meshgrid(np.geomspace(0.01, 20, 300), np.linspace(0, 1, 200))
    z = m.predict_proba(np.column_stack([gx.ravel(), gy.ravel()]))[:, 1].reshape(gx.shape)
    budgets = (1.0, 5.0)[: len(ts)]
    for t, b, col in zip(ts, budgets, ("k", "0.5"), strict=True):
        cs = ax.contour(gx, gy, z, levels=[t], colors=[col])
        ax.clabel(cs, fmt={t: f"<= {b:g} %"}, fontsize=7)
    ax.set_xscale("log")
    ax.set_xlim(0.01, 20)
    ax.set_xlabel(f"{pair[0]} (largest reach beyond the anchor's circle / anchor radius)")
    ax.set_ylabel(f"{pair[1]} ((90 - theta) / 90 at the anchor)")
    ax.set_title(
        "main set chains; lines: 2-feature boosting at the thresholds of <= 1 % and <= 5 % "
        "noise (OOF)",
        fontsize=9,
    )
    ax.legend(loc="upper left", fontsize=8, markerscale=2)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def figure(path, curves, points, titles):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(curves), figsize=(6.2 * len(curves), 4.8), squeeze=False)
    styles = {"logistic": "C0", "boosting": "C3", "tree3": "C2", "gain_r": "C1"}
    for ax, cur, pts, title in zip(axes[0], curves, points, titles, strict=True):
        for name, (c, n, _, _) in cur.items():
            # Pareto envelope: most corners at noise <= x
            env = np.maximum.accumulate(c[np.argsort(n, kind="stable")])
            ax.step(np.sort(n), env, where="post", color=styles[name], label=name)
        for label, (c, n, _), mk in pts:
            ax.plot(n, c, mk, ms=9, label=f"{label} ({c:.1f} %, {n:.1f} %)")
        for b in BUDGETS[1:]:
            ax.axvline(b, color="0.85", lw=0.8, zorder=0)
        ax.axhline(80, color="0.5", ls=":", lw=1)
        ax.set_xlim(-0.3, 15)
        ax.set_ylim(0, 100)
        ax.set_xlabel("noise pixels added, % of all noise pixels")
        ax.set_ylabel("corners newly reached, % of all corners")
        ax.set_title(title, fontsize=10)
        ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(DATA))
    ap.add_argument("--per-class", type=int, default=3)
    ap.add_argument("--holdout", action="store_true", help="also score the hold-out set")
    ap.add_argument("--cache", help="directory for the chain tables (.npz), reused if present")
    ap.add_argument("--floor", type=float, default=1.0, help="weight of a chain adding no noise")
    ap.add_argument("--forward", type=int, default=0, help="greedy forward selection of K")
    ap.add_argument("--sensitivity", action="store_true", help="other weights and models")
    ap.add_argument("--reps", type=int, default=3, help="permutation-importance shuffles")
    ap.add_argument("--figure", default=str(FIGURE))
    ap.add_argument("-j", "--jobs", type=int, default=2)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    cache = Path(args.cache) if args.cache else None
    kw = {"per_class": args.per_class, "jobs": args.jobs, "data": args.data}
    d = load_table(cache / f"chains_main_{args.per_class}.npz" if cache else None, **kw)
    w = weights(d, args.floor)
    y = d["y"]
    neither = (d["corners"] == 0) & (d["noise"] == 0)
    print(
        f"main set: {int(d['n_shapes'])} shapes, {len(np.unique(d['cls']))} classes, "
        f"{len(y)} chains ({y.sum()} corner, {(d['noise'] > 0).sum()} noise, "
        f"{neither.sum()} neither), {int(d['total'])} corners, {int(d['noise_px'])} noise px"
    )
    default = reference_points(d)
    print_refs(default)
    splits = folds(d)
    print(
        f"\nout of fold ({FOLDS}-fold GroupKFold by class; corners % of all corners, "
        f"(n.) = 'neither' chains selected):"
    )
    scores, fits, curves = {}, {}, {}
    for kind in MODELS:
        scores[kind], fits[kind] = oof_scores(d, w, kind, splits=splits)
        curves[kind] = pareto(scores[kind], d)
        print_budgets(kind, curves[kind], d, default)
        print(f"  {'':9s} weighted AUC {weighted_auc(d, w, scores[kind]):.3f}")
    curves["gain_r"] = pareto(d["gain_r"], d)  # one threshold, nothing fitted
    print_budgets("gain_r", curves["gain_r"], d, default)
    print(f"  {'':9s} (a single threshold on gain_r: the baseline a person would write)")

    print("\npermutation importance (boosting, out of fold; drop when one feature is shuffled):")
    imp = permutation(
        d, w, fits["boosting"], curves["boosting"], args.reps, np.random.default_rng(0)
    )
    for f, (dc, da) in sorted(imp.items(), key=lambda kv: -kv[1][0] - kv[1][1]):
        print(f"  {f:12s} corners at <=1 % noise {-dc:+5.1f} points   weighted AUC {-da:+.3f}")

    tree = make_model("tree3").fit(d["X"], y, **_fit_w("tree3", w))
    from sklearn.tree import export_text

    print("\ndepth-3 tree fitted on the whole main set (value: weighted class fractions):")
    txt = export_text(tree[-1], feature_names=list(FEATURES), show_weights=False, decimals=3)
    print("\n".join("  " + ln for ln in txt.splitlines()))

    if args.forward:
        print(
            "\ngreedy forward selection (small boosting, out of fold; mean: corners % "
            f"averaged over noise <= 0.5, 1, 2, 5 %), up to {args.forward} features:"
        )
        for feats, c0, c1, c5 in forward(d, w, args.forward, splits):
            print(f"  {' + '.join(feats):50s} mean {c0:5.1f}  <=1 %: {c1:5.1f}  <=5 %: {c5:5.1f}")

    rule = pair_rule(d, w, splits)
    print("fixed rules read off that table (nothing fitted; same on the hold-out set below):")
    print_rules(d, "main")

    if args.sensitivity:
        print("\nsensitivity of boosting (out of fold; corners % at noise added):")
        sensitivity(d, splits)

    panels = [curves]
    pts = [default]
    titles = [f"main set, out of fold by class ({int(d['n_shapes'])} shapes)"]
    if args.holdout:
        h = load_table(
            cache / f"chains_holdout_{args.per_class}.npz" if cache else None, holdout=True, **kw
        )
        hneither = (h["corners"] == 0) & (h["noise"] == 0)
        print(
            f"\nhold-out set: {int(h['n_shapes'])} shapes, {len(h['y'])} chains "
            f"({h['y'].sum()} corner, {(h['noise'] > 0).sum()} noise, {hneither.sum()} neither), "
            f"{int(h['total'])} corners, {int(h['noise_px'])} noise px"
        )
        hdef = reference_points(h)
        print_refs(hdef)
        hw = weights(h, args.floor)
        hcurves = {}
        for kind in MODELS:
            m = make_model(kind).fit(d["X"], y, **_fit_w(kind, w))
            s = m.predict_proba(h["X"])[:, 1]
            hcurves[kind] = pareto(s, h)
            fixed = [at_threshold(s, h, best_at(curves[kind], b)[3]) for b in BUDGETS]
            cells = "  ".join(
                f"{b:g}%: {c:5.1f} @ {n:4.1f}" for b, (c, n, _) in zip(BUDGETS, fixed, strict=True)
            )
            print(
                f"  {kind:9s} thresholds from main OOF budget -> hold-out corners @ noise: {cells}"
            )
            print_budgets("", hcurves[kind], h, hdef)
            print(f"  {'':9s} weighted AUC {weighted_auc(h, hw, s):.3f}")
        hcurves["gain_r"] = pareto(h["gain_r"], h)
        fixed = [at_threshold(h["gain_r"], h, best_at(curves["gain_r"], b)[3]) for b in BUDGETS]
        cells = "  ".join(
            f"{b:g}%: {c:5.1f} @ {n:4.1f}" for b, (c, n, _) in zip(BUDGETS, fixed, strict=True)
        )
        print(f"  {'gain_r':9s} thresholds from main budget -> hold-out corners @ noise: {cells}")
        print_budgets("", hcurves["gain_r"], h, hdef)
        print_rules(h, "hold-out")
        panels.append(hcurves)
        pts.append(hdef)
        titles.append(f"hold-out set, models fitted on the main set ({int(h['n_shapes'])} shapes)")
    figure(args.figure, panels, pts, titles)
    pair_path = Path(args.figure).with_name(Path(args.figure).stem + "_pair.png")
    pair_figure(pair_path, d, rule)
    print(f"figure: {pair_path}")
    print(f"\nfigure: {args.figure}   ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main(sys.argv[1:])

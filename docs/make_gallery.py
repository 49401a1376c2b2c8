"""Make the gallery of the paper's experiments: ``docs/gallery/*.png`` and ``docs/gallery.md``.

Each example is denoised twice at the threshold the paper used for it (Table 1 of Tam and
Heidrich, ECCV 2002): with ``md.denoise``'s current defaults (the page lists them, read from
:class:`medial_denoise.DenoiseOptions` when it is written), and with the paper's restoration
rule (``restoration="paper"``: the settings of ``medial_denoise.options.PAPER_RULE``;
everything else, speck and pinhole removal included, at the defaults, so only the
restoration rule differs). One figure per example shows the unpruned and the pruned axis
(shared by both runs), then the restored axis and the final shape of each run. The page lists
the counts of both runs, and for the synthetic shapes the scores against their ground truth.

Run from the repository root (about 10 s; the MPEG-7 examples are skipped with a
message when ``../shared/data/mpeg7`` is absent)::

    python docs/make_gallery.py                 # every example, page rewritten
    python docs/make_gallery.py --only neck     # one example, into docs/gallery/ only

The captions below say what the figures show; they were written looking at the figures of
this script, so rerun it and read them again after changing the method.
"""

from __future__ import annotations

import argparse
import sys
import textwrap
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT / "benchmarks") not in sys.path:  # data, ground truth and metrics: medial_bench
    sys.path.insert(0, str(ROOT / "benchmarks"))

import medial_denoise as md  # noqa: E402
from medial_bench.data import MPEG7, load_gif  # noqa: E402

__all__ = ["EXAMPLES", "Example", "intro", "main", "make_figure", "run_example", "write_page"]

OUT = ROOT / "docs" / "gallery"
PAGE = ROOT / "docs" / "gallery.md"

#: The two runs of every example: label -> extra keyword arguments of ``md.denoise``
#: ("defaults" is whatever ``md.denoise`` defaults to when the script runs).
RULES = {"defaults": {}, "paper's rule": {"restoration": "paper"}}


# ----------------------------------------------------------------------------- inputs
def mpeg7(stem):
    """Return the MPEG-7 silhouette ``STEM.gif`` as a bool mask, or None when it is absent."""
    path = MPEG7 / f"{stem}.gif"
    return load_gif(path) if path.is_file() else None


def sample(name):
    """Return a shipped sample and its ground truth (``medial_denoise.samples``)."""
    from medial_denoise.samples import sample_synthetic

    s = sample_synthetic(name)
    return s.noisy_mask, s


def synthetic(name, **kwargs):
    """Return a noisy built-in shape (``medial_denoise.synthetic``) and its ground truth."""
    from medial_denoise.synthetic import make_synthetic

    s = make_synthetic(name, resolution=256, **kwargs)
    return s.noisy_mask, s


def phantom_head():
    """The Shepp-Logan head phantom shipped with scikit-image, segmented, with seeded noise.

    Three-class Otsu splits background and ventricles / tissue / skull; the clean mask is
    everything above the lower level: the head with the two dark ventricles as holes. Its
    outline has no noise, so 20 seeded bumps are glued to it
    (``medial_bench.ground_truth.synthetic_from_mask``), and the clean mask is the truth.
    """
    from skimage.data import shepp_logan_phantom
    from skimage.filters import threshold_multiotsu

    from medial_bench.ground_truth import synthetic_from_mask

    im = shepp_logan_phantom()
    clean = im > threshold_multiotsu(im, classes=3)[0]
    s = synthetic_from_mask(clean, name="phantom", count=20, size=(3.0, 6.0), rng=2)
    return s.noisy_mask, s


def coins():
    """Scikit-image's shipped ``coins`` photograph thresholded with Otsu (bright = object)."""
    from skimage.data import coins as load
    from skimage.filters import threshold_otsu

    im = load()
    return im > threshold_otsu(im), None


@dataclass(frozen=True)
class Example:
    """One gallery entry.

    Attributes
    ----------
    name : str
        File stem of the figure.
    title : str
        Heading on the page.
    source : str
        Where the input comes from (shown on the page).
    threshold : float
        Relative pruning threshold (fraction of each object's area).
    threshold_note : str
        Where the threshold comes from.
    load : callable
        Returns ``(mask, truth)``: a bool mask and a ``SyntheticShape`` or None; the mask is
        None when its data set is absent.
    needs_data : bool
        True when the input is read from ``../shared/data``.
    """

    name: str
    title: str
    source: str
    threshold: float
    threshold_note: str
    load: object
    needs_data: bool = False


def _mpeg7_loader(stem):
    return lambda: (mpeg7(stem), None)


EXAMPLES = (
    Example(
        "pencil-2",
        "Pencil (paper, Figs. 1-2)",
        "MPEG-7 `pencil-2.gif` (186 x 487 px), a thin pencil whose tip ends in a small "
        "round point",
        0.005,
        "Table 1 has no pencil: the package default, 0.5 %",
        _mpeg7_loader("pencil-2"),
        needs_data=True,
    ),
    Example(
        "pencil-sample",
        "Pencil, shipped sample with ground truth",
        "`load_sample('pencil')`: a 23 degree tip, 10 seeded bumps all around",
        0.005,
        "the package default, 0.5 %",
        lambda: sample("pencil"),
    ),
    Example(
        "lizzard-9",
        "Lizard (paper, Table 1: 2.0 %)",
        "MPEG-7 `lizzard-9.gif` (248 x 318 px), seen from above, toes spread; it touches "
        "all four image borders (head, tail, feet), where its outline follows the frame",
        0.02,
        "Table 1, lizard: 2.0 %",
        _mpeg7_loader("lizzard-9"),
        needs_data=True,
    ),
    Example(
        "lizzard-19",
        "Lizard, second view (Table 1: 2.0 %)",
        "MPEG-7 `lizzard-19.gif` (774 x 538 px), seen from above, clear of the image border",
        0.02,
        "Table 1, lizard: 2.0 %",
        _mpeg7_loader("lizzard-19"),
        needs_data=True,
    ),
    Example(
        "leaf",
        "Leaf on a thin stem (paper, Table 1: 0.3 %)",
        "`load_sample('leaf')`: a lens-shaped leaf with 70 degree tips on a 6 px stem, "
        "12 seeded bumps",
        0.003,
        "Table 1, leaf: 0.3 %",
        lambda: sample("leaf"),
    ),
    Example(
        "cattle-4",
        "Four-legged animal with horns (paper's goat, Table 1: 0.4 %)",
        "MPEG-7 `cattle-4.gif` (381 x 534 px), a bull with horns (MPEG-7 has no goat); it "
        "touches the bottom and right image borders (hooves, snout)",
        0.004,
        "Table 1, goat: 0.4 %",
        _mpeg7_loader("cattle-4"),
        needs_data=True,
    ),
    Example(
        "animal",
        "Four-legged animal, synthetic with ground truth (goat's threshold 0.4 %)",
        "`make_synthetic('animal', count=12, size=(3, 6), rng=2)`: legs, tail, two ears "
        "(no horns), 12 seeded bumps",
        0.004,
        "Table 1, goat: 0.4 %",
        lambda: synthetic("animal", count=12, size=(3.0, 6.0), rng=2),
    ),
    Example(
        "noisy-rectangle",
        "Rectangle with noise on one side only (paper, Fig. 15; Table 1: 2.0 %)",
        "`load_sample('noisy-rectangle')`: 8 seeded bumps on the bottom long side only",
        0.02,
        "Table 1, rectangle: 2.0 %",
        lambda: sample("noisy-rectangle"),
    ),
    Example(
        "neck",
        "Narrow neck (paper, Fig. 16)",
        "`make_synthetic('neck', count=12, size=(3, 6), rng=2)`: two boxes joined by a "
        "15 px neck, 12 seeded bumps",
        0.02,
        "Fig. 16 gives none: 2.0 %, as for the rectangle",
        lambda: synthetic("neck", count=12, size=(3.0, 6.0), rng=2),
    ),
    Example(
        "phantom",
        "Head slice with two holes (the paper's brain, Table 1: 0.1 %)",
        "`skimage.data.shepp_logan_phantom()` (shipped in the scikit-image wheel, 400 x 400), "
        "above its lower three-class Otsu level: the head with the two ventricles as holes, "
        "plus 20 seeded bumps (`synthetic_from_mask(..., count=20, size=(3, 6), rng=2)`). "
        "A phantom, not a real scan: the scikit-image wheel ships no real brain slice "
        "(`skimage.data.brain()` is downloaded)",
        0.001,
        "Table 1, brain: 0.1 %",
        phantom_head,
    ),
    Example(
        "coins",
        "A real segmentation: Otsu-thresholded coins (many objects, specks and pinholes)",
        "`skimage.data.coins()` (shipped, 303 x 384 photograph) > Otsu level",
        0.005,
        "the package default, 0.5 % (the brain's 0.1 % would prune almost nothing of 50 px coins)",
        coins,
    ),
)


# ----------------------------------------------------------------------------- figures
def _counts(res):
    n = np.bincount(res.status, minlength=3)
    removed = res.removed.as_dict()
    return {
        "objects": int(res.n_objects),
        "nodes": int(len(res.radii)),
        "kept": int(n[1]),
        "restored": int(n[2]),
        "pruned": int(n[0]),
        "specks": removed["specks"],
        "holes_filled": removed["holes"],
        "holes_left": int(len(res.axis.cycle_edges)),
    }


def _scores(res, truth):
    from medial_bench.metrics import iou, noise_remaining, tip_reach

    reach = tip_reach(res.mask, truth.corners)
    corners = f"{int(np.count_nonzero(reach <= 2.0))} / {len(reach)}" if len(reach) else "none"
    return {
        "iou": iou(res.mask, truth.clean_mask),
        "noise_left": noise_remaining(res.mask, truth.noise_mask),
        "corners": corners,
    }


def _style(ax, title):
    ax.set_title(title, fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_color("#cccccc")


def _layout(mask):
    """Return ``(rows, cols, figsize)``: 2 x 3 panels, or 3 x 2 for a wide input."""
    ys, xs = np.nonzero(mask)
    h = ys.max() - ys.min() + 1 if len(ys) else 1
    w = xs.max() - xs.min() + 1 if len(xs) else 1
    rows, cols = (3, 2) if w > 1.6 * h else (2, 3)
    pw = 3.2 if cols == 3 else 4.4
    ph = float(np.clip(pw * h / w, 0.8, 4.5)) + 0.3
    return rows, cols, (cols * pw, rows * ph + 0.4)


def save_small(fig, path, *, dpi=100):
    """Save a figure as a palette PNG (64 colours: a few tens of kB, fit to commit)."""
    import io

    from PIL import Image

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    buf.seek(0)
    with Image.open(buf) as im:
        im.convert("RGB").quantize(colors=64).save(path, optimize=True)


def make_figure(mask, *, threshold, path, title=None):
    """Denoise `mask` with both rules and save the six-panel figure to `path`.

    Parameters
    ----------
    mask : (H, W) ndarray of bool
        The input.
    threshold : float
        Relative pruning threshold.
    path : str or os.PathLike
        Where the palette PNG is written.
    title : str, optional
        Figure title.

    Returns
    -------
    dict
        ``{label: DenoiseResult}`` for each rule of :data:`RULES`.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from medial_denoise.plotting import STATUS_COLORS, plot_axis, plot_shape

    results = {label: md.denoise(mask, threshold=threshold, **kw) for label, kw in RULES.items()}
    base = results["defaults"]
    rows, cols, size = _layout(mask)
    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols)
    if rows == 3:  # (1) (2) on the first row, then one column per rule
        axes = axes.T
    black = dict.fromkeys(STATUS_COLORS, STATUS_COLORS["kept"])
    everything = ("kept", "restored", "pruned")
    n = _counts(base)
    plot_axis(base, ax=axes[0, 0], show=everything, colors=black, linewidth=0.6, background=mask)
    _style(axes[0, 0], f"(1) unpruned axis: {n['nodes']} nodes")
    plot_axis(base, ax=axes[1, 0], show=("kept",), linewidth=0.6, background=mask)
    _style(axes[1, 0], f"(2) pruned at {100 * threshold:g} %: {n['kept']} kept")
    for col, (label, res) in enumerate(results.items(), start=1):
        c = _counts(res)
        plot_axis(res, ax=axes[0, col], show=("kept", "restored"), linewidth=0.6,
                  background=mask)  # fmt: skip
        _style(axes[0, col], f"(3) {label}: {c['restored']} restored (red)")
        plot_shape(res, ax=axes[1, col])
        _style(axes[1, col], f"(4) {label}: final shape")
    if title:
        fig.suptitle(title, fontsize=10)
    save_small(fig, path)
    return results


# ----------------------------------------------------------------------------- page
def run_example(ex, out=OUT):
    """Make one example's figure; return its counts, or None when its data is absent."""
    mask, truth = ex.load()
    if mask is None:
        return None
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{ex.name}.png"
    t0 = time.perf_counter()
    results = make_figure(mask, threshold=ex.threshold, path=path, title=ex.title)
    results["prune only"] = md.denoise(mask, threshold=ex.threshold, restore=False)
    rows = {}
    for label, res in results.items():
        rows[label] = _counts(res)
        if truth is not None:
            rows[label].update(_scores(res, truth))
    return {"path": path, "rows": rows, "seconds": time.perf_counter() - t0}


def _table(rows):
    truth = "iou" in next(iter(rows.values()))
    head = "| run | nodes | kept | restored | pruned | specks removed | holes filled "
    head += "| holes kept |"
    rule = "|---|---:|---:|---:|---:|---:|---:|---:|"
    if truth:
        head += " IoU to clean | noise left | corners within 2 px |"
        rule += "---:|---:|---:|"
    lines = [head, rule]
    for label, r in rows.items():
        line = (
            f"| {label} | {r['nodes']} | {r['kept']} | {r['restored']} | {r['pruned']} | "
            f"{r['specks']} | {r['holes_filled']} | {r['holes_left']} |"
        )
        if truth:
            line += f" {r['iou']:.4f} | {100 * r['noise_left']:.1f} % | {r['corners']} |"
        lines.append(line)
    return "\n".join(lines)


def _settings(options, names):
    """Return ``"`name=value`, ..."`` for the `names` of a ``DenoiseOptions``."""
    return ", ".join(f"`{name}={getattr(options, name)!r}`" for name in names)


def intro():
    """Return the page's introduction, naming the current defaults and the paper's rule.

    The restoration settings are read from :class:`medial_denoise.DenoiseOptions` and
    ``PAPER_RULE`` now, so the page says what the "defaults" run really used.
    """
    from medial_denoise.options import PAPER_RULE

    names = (*PAPER_RULE, "limb_ratio", "spread_at")
    defaults = _settings(md.DenoiseOptions(), names)
    paper = _settings(md.DenoiseOptions(restoration="paper"), PAPER_RULE)
    runs = (
        f"- with `md.denoise`'s **defaults** when this page was written: {defaults};",
        '- with the **paper\'s rule**, `md.denoise(mask, threshold=t, restoration="paper")`, '
        f"which stands for {paper}: the per-segment gradient test, chains from end nodes only, "
        "no slope ceiling, no spread test, no limb test.",
    )
    runs = "\n".join(textwrap.fill(run, width=95, subsequent_indent="  ") for run in runs)
    return INTRO.format(runs=runs)


INTRO = """\
# Gallery: the paper's experiments

The shapes of Tam and Heidrich's experiments (ECCV 2002), or the closest we have, each denoised
at the threshold of the paper's Table 1 (leaf 0.3 %, goat 0.4 %, lizard 2.0 %, brain 0.1 %,
rectangle 2.0 %), twice:

{runs}

Speck and pinhole removal stay on in both runs, so only the restoration rule differs. The
tables also list prune-only (`restore=False`).

The limb test (`limb_length=1.0`, the default since 90b81c8) restores whole a pruned branch
that reaches farther beyond its anchor's circle than the square root of the object's
threshold area and, with `limb_ratio=0.5` (the default since 6c7b87d), than half its anchor's
radius. It changes five of these examples (the two lizards, the leaf, the bull, the coins);
their captions give the difference against `limb_length=None`, the previous default. On the
other six the statuses are the same with and without it. The half-radius floor changes two
of the five, where that square root is shorter than spikes of noise off a wide body: the
leaf (3.5 px) and the coins (2.4 to 2.9 px on the coins concerned). At `limb_ratio=0` (the
previous default) the limb test regrew two spikes on the leaf's lens and three radial spokes
in the coins that it no longer regrows; their captions give the difference. On the other
nine examples the statuses are those of `limb_ratio=0`.

Each figure: (1) the unpruned axis over the input (grey), (2) the axis pruned at the
threshold (the same for both runs), then for each run (3) the pruned axis with the restored
chains in red and (4) the final shape (blue) with the original boundary in orange.
The table under each figure has the counts of both runs (axis nodes kept / restored /
pruned, `res.removed.as_dict()` for specks and holes removed, holes kept as protected
cycles); the synthetic shapes also have their scores against their ground truth (IoU with
the clean shape, the share of noise pixels left, the true corners that the final shape
reaches within 2 px).

Regenerate the figures and this page from the repository root with

```sh
python docs/make_gallery.py
```

(about 10 s; the MPEG-7 figures need `../shared/data/mpeg7` beside the repository
and are skipped with a message without it). The MPEG-7 CE-Shape-1 silhouettes are from
Latecki, Lakämper and Eckhardt (CVPR 2000); cite them with the paper (README, "Citing") when
you reuse these figures. The coins photograph and the Shepp-Logan phantom ship with
scikit-image.
"""


def write_page(entries, path=PAGE, captions=None):
    """Write the gallery page for ``[(Example, counts), ...]``."""
    captions = captions or CAPTIONS
    parts = [intro()]
    for ex, info in entries:
        rel = info["path"].relative_to(path.parent).as_posix()
        parts.append(
            f"## {ex.title}\n\n"
            f"Input: {ex.source}. Threshold: {ex.threshold_note}.\n\n"
            f"![{ex.title}]({rel})\n\n"
            f"{_table(info['rows'])}\n\n"
            f"{captions.get(ex.name, '').strip()}\n"
        )
    path.write_text("\n".join(parts), encoding="utf-8")


#: What each figure shows (written looking at the figures; rerun and reread after changes).
#: "N px" compares two runs' final masks: ``np.count_nonzero(a.mask & ~b.mask)``, ``a`` and
#: ``b`` being ``md.denoise(mask, threshold=ex.threshold, **options)`` with the options named
#: (``limb_length=None``, ``limb_ratio=0``, ``spread_at='head'``, ``min_spread=0``,
#: ``tolerance=0.1``, or ``restoration='paper'``); node counts are
#: ``np.count_nonzero(res.status == 2)``; "N px short of its tip" is the largest distance
#: (``scipy.ndimage.distance_transform_edt`` of ``~res.mask``) from the input pixels of that
#: toe to the final shape; the length a limb must reach is the larger of
#: ``sqrt(res.object_thresholds)`` of its object and ``limb_ratio`` times its anchor's radius
#: (``res.radii`` of the kept node the chain hangs from), and a chain's reach is
#: ``|c_v - c_e| + r_v - r_e`` at its farthest node (as in ``_chains._limb_chains``, read from
#: a run at ``limb_ratio=0``). Last measured after 6c7b87d (``limb_length=1.0``,
#: ``limb_ratio=0.5`` the defaults).
CAPTIONS = {
    "pencil-2": """
Both rules keep the one long axis and regrow a short chain into the tip. At the back the
defaults regrow a chain into each of the two back corners (24 nodes; with `spread_at='head'`
both run 3 to 4 nodes further: 31 nodes, 4 px more shape), the paper's rule only into the lower
one (13), so its final shape misses a few pixels of the upper back corner (11 px fewer than the
defaults', 6 of them at that corner). The tip of this MPEG-7 pencil ends in a small round
point, so there is little to restore there, and the final shapes are nearly the same. The
limb test (a limb must reach at least 7.3 px beyond its anchor's circle here) restores
nothing more: the statuses are those of `limb_length=None`.
""",
    "pencil-sample": """
The defaults reach all 3 true corners within 2 px (the tip and both back corners); the
paper's rule reaches the tip only, stopping 2.5 and 2.9 px short of the back corners, and
prune-only none. The price is visible in the table: restoration brings noise back (44.6 % of
the noise pixels left against 32.3 % for prune-only), the same for both rules, through the
red chain both regrow into the bump below the middle of the pencil. At 0.5 % of this small
(256 px) shape the larger bumps survive pruning anyway (the bumps along the top edge in
panel 4). The limb test restores nothing more: the statuses are those of
`limb_length=None`.
""",
    "lizzard-9": """
At 2 % the toes are pruned. The paper's rule regrows one short chain from each end node (125
restored nodes): into the tail tip, the head and three of the four feet, none into the upper
left foot. The defaults (182 nodes; 199 with `spread_at='head'`, 3 px more shape) regrow the
head to its tip and, with side chains (`chains='departure'`), a second chain on the top, right
and bottom feet, so each of these gets two toes back (panel 4); on the upper left foot they
regrow one chain, into its lower toe (the spread test, `min_spread=50`, drops the chain into
its upper toe: 235 px fewer there than with `min_spread=0`). The other toes are lost with both
rules and those feet end as rounded lobes. The limb test (a limb must reach at least 24 px
beyond its anchor's circle at 2 % of this lizard) brings back none of them: it adds 2 nodes
at the very end of the tail and no pixel of shape against `limb_length=None`.
""",
    "lizzard-19": """
Mixed. On the lower right hind foot the defaults regrow chains into both toes, neither to
its end (the long lower toe through a side chain); the paper's rule regrows only the short
upper toe, but to its tip.
On the left hind foot (middle left) the defaults regrow two long chains. One runs into the
outer toe (pointing up and left) and stops about 12 px short of its tip. The other, new with
the limb test, runs into the toe that points down and restores it to its end (panel 4): 76
nodes and 966 px (965 of them in that toe) more than with `limb_length=None`, which does not
regrow that toe. Here a limb must reach at least 41.6 px beyond its anchor's circle (2 % of
86 600 px); that toe's chain reaches 59.2 px, also beyond half its anchor's 31.0 px radius
(15.5 px), so `limb_ratio=0.5` keeps it. With the limb test the outer toe no longer depends
on the tolerance: `tolerance=0.1` gives the same shape, where with `limb_length=None` it
loses 849 px of that toe. The paper's rule regrows neither toe and ends that foot as a round
stub.
On the front leg at the top left the paper's rule regrows a chain to the end of the middle
toe and the defaults none, so their final shape ends that leg as a round stub: there the
defaults do worse. The defaults restore 358 nodes (282 with `limb_length=None`), the paper's
rule 215; the other toes are lost at 2 % with both rules.
""",
    "leaf": """
At the paper's 0.3 % of this small leaf (a 12 px threshold on 4014 px) most bumps are larger
than the threshold and survive pruning (60.5 % of the noise pixels left even by prune-only).
The square root of that area is only 3.5 px, shorter than the thin spikes of noise: at
`limb_ratio=0` (the previous default) the limb test took three of them for limbs and regrew
them whole, one under the stem and one on each edge of the lens near the stem (63 nodes,
noise left 83.7 %, IoU 0.9599). A limb must now also reach beyond half its anchor's radius.
The two spikes on the lens hang from circles of 9.5 px (upper edge) and 14.9 px (lower edge)
and reach 3.6 and 3.8 px beyond them, short of 4.8 and 7.5 px, so they are no longer
regrown: 19 nodes and 14 px fewer. The spike under the stem hangs from the stem's 3.2 px
circle and reaches 4.4 px beyond it, farther than both 3.5 and 1.6 px, so it is still
regrown whole: 10 nodes and 5 px (all noise) more than with `limb_length=None` (noise left
72.7 % -> 75.6 %, IoU 0.9645 -> 0.9632). On this leaf the limb test still makes the result
a little worse, but the defaults now leave the same share of noise as the paper's rule
(75.6 %) at a higher IoU (0.9632 against 0.9627). Only 9 px of the paper's rule's final
shape are missing from the defaults': a bump on the upper edge that the defaults regrow only
with both `max_slope=None` and `min_spread=0` (either alone is not enough). The defaults
reach all 3 true corners (the far lens tip and both corners of the stem's end), with or
without the limb test; the paper's rule stops 2.0 px short of the lens tip (2 of 3), and
prune-only 2.5 px. The thin stem survives pruning at this threshold.
""",
    "cattle-4": """
Both rules restore the horns to their tips and the end of the tail. The defaults regrow 295
nodes against 249 (321 with `spread_at='head'`, whose longer chains add 13 px, 7 of them at
the rump's corner): their final shape keeps the top corner of the rump and a front hoof
that the paper's rule rounds off. Where the bull touches the image border (hooves, snout)
the outline follows the frame. The limb test (a limb must reach at least 21.5 px beyond its
anchor's circle here) adds one node at the tip of each horn and no pixel of shape against
`limb_length=None`.
""",
    "animal": """
Both rules restore the ears and the snout, and regrow one chain from each leg's end node,
so with the paper's rule each square foot gets one of its two corners back (7 of the 12 true
corners reached). The defaults also regrow the other corner of each foot as a side chain
(`chains='departure'`): 11 of 12 corners, IoU 0.9892 against 0.9868. The tail's chain stops
3.2 px short of its tip in every run; prune-only reaches no corner. The bumps on the legs
are above the threshold and stay in every run (32.8 % of the noise left). The limb test
restores nothing more: the statuses are those of `limb_length=None`.
""",
    "noisy-rectangle": """
The paper's Fig. 15 point: noise on one side only must not stop the far corners from being
restored. With the defaults all 4 corners are reached (IoU 0.9945). The paper's rule, as
implemented here with single-segment gradients on pixel data, reaches only the bottom left:
its top left chain stops 3.8 px short, on the right one chain stops halfway and the other
is not regrown, so the final shape has rounded right corners (9 and 11 px short). The limb
test restores nothing more: the statuses are those of `limb_length=None`.
""",
    "neck": """
The paper's Fig. 16 warns that a narrow neck inflates `gmax` on its far side and lets
branches over-extend there; this does not show here with either rule (noise left is the same
8.4 % as prune-only). Instead the paper's rule stops short on all four corners of the far
(right) box, rounding two of them off by about 10 px and missing the other two by 2.4 and
2.5 px (4 of 8 corners reached, those of the left box); the defaults reach all 8. The bumps
on the neck survive pruning at 2 % in every run. The limb test restores nothing more: the
statuses are those of `limb_length=None`.
""",
    "phantom": """
At the brain's 0.1 % the bumps on the head and on the ventricles are pruned (1.1 % of the
noise pixels left) and the two holes are kept as protected cycles. No chain is restored, by
either rule, from an end node or from the side, nor by the limb test: the outline is smooth,
so there is no corner to bring back, and the three runs are the same.
""",
    "coins": """
Speck and pinhole removal cleans most of this mask: 72 specks dropped and 509 pinholes filled;
the 24 holes at or above 0.5 % of their coin keep their cycles. The defaults restore 190 nodes
(207 with `spread_at='head'`, 13 px more shape), the paper's rule 173, but not in the same
places. The limb test accounts for 31 of the defaults' nodes (159 with `limb_length=None`)
and 20 px of shape, all in one short chain on the upper edge of the top band: it reaches
12.5 px beyond its anchor's circle, farther than both the square root of the band's threshold
area (6.7 px) and half its anchor's radius (2.1 px). Without the limb test that chain does
not come back even with both `max_slope=None` and `min_spread=0` (18 of its 20 px are still
missing with `chains='all'` as well). On a coin of 1100 to 1700 px the square root is only
2.4 to 2.9 px, and at `limb_ratio=0` (the previous default) the limb test also regrew three
radial spokes to a coin's edge, in the second and third coins of the top row and the
rightmost coin of the second row (31 nodes, 3 to 5 px of shape each). They hang from the
coins' wide circles (12.2 to 13.6 px radius) and reach only 2.7 to 3.7 px beyond them, short
of half that radius (6.1 to 6.8 px), so they are no longer regrown.
The other red chains of the defaults are short stubs at the ends of the pruned axes, in the
top band and on a few coins (the slope ceiling and the spread test stop most radial spokes
inside the round coins: 325 nodes at `min_spread=0`, 294 at `min_spread=0` without the limb
test). The paper's rule regrows chains in 16 of the 24 objects, the defaults in 9 (the same 9
without the limb test). The final shapes differ little (44 px only in the defaults', 43 px
only in the paper's rule's), since the chains run inside round regions the kept circles
already cover.
""",
}


def main(argv=None):
    """Command line: make every figure (or those named by ``--only``) and the page."""
    import matplotlib

    matplotlib.use("Agg")
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", nargs="+", metavar="NAME", help="example names to redo")
    parser.add_argument("--out", type=Path, default=OUT, help="folder of the figures")
    args = parser.parse_args(argv)
    names = [ex.name for ex in EXAMPLES]
    bad = sorted(set(args.only or ()) - set(names))
    if bad:
        parser.error(f"--only: unknown example(s) {', '.join(bad)}; choose from {names}")
    entries = []
    for ex in EXAMPLES:
        if args.only and ex.name not in args.only:
            continue
        info = run_example(ex, args.out)
        if info is None:
            print(f"skipped {ex.name}: {MPEG7} is absent", file=sys.stderr)
            continue
        kb = info["path"].stat().st_size / 1024
        print(f"{info['path']} ({kb:.0f} kB, {info['seconds']:.1f} s)")
        entries.append((ex, info))
    if not args.only and len(entries) == len(EXAMPLES):
        write_page(entries)
        print(PAGE)
    elif not args.only:
        print(f"{PAGE} not rewritten: some examples were skipped", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

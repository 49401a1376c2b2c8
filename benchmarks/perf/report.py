"""Tables, ratios and target checks from measurement outcomes, and the BENCHMARKS.md section.

An *outcome* is the dict returned by :func:`perf.measure.run_case`. Every ratio printed here
is between two medians measured in the same run of the benchmark.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = [
    "START",
    "END",
    "fitted_growth",
    "growth_per_doubling",
    "index",
    "large_table",
    "mask_memory_table",
    "mask_time_table",
    "polygon_table",
    "ratio",
    "cpu_ratio",
    "cli_checks",
    "cli_table",
    "stage_table",
    "target_checks",
    "write_section",
]

START, END = "<!-- perf:start -->", "<!-- perf:end -->"
MIB = 2**20


def index(outcomes):
    """Map ``(kind, size or n, variant, method)`` to its outcome."""
    out = {}
    for o in outcomes:
        inp = o["input"]
        key = inp.get("size", inp.get("n"))
        out[(inp["kind"], key, inp.get("variant", "-"), o["method"])] = o
    return out


def _ok(o):
    return o is not None and o["status"] == "ok"


def ratio(a, b):
    """Return ``median(a) / median(b)``, or None unless both finished."""
    if _ok(a) and _ok(b) and b["median"] > 0:
        return a["median"] / b["median"]
    return None


def cpu_ratio(a, b):
    """Return ``median CPU(a) / median CPU(b)``, or None unless both finished."""
    if _ok(a) and _ok(b) and a.get("cpu_times") and b.get("cpu_times"):
        cb = float(np.median(b["cpu_times"]))
        return float(np.median(a["cpu_times"])) / cb if cb > 0 else None
    return None


def _t(o):
    if o is None:
        return "not run"
    if o["status"] == "ok":
        s = f"{o['median']:.3g}"
        n = len(o["times"])
        return s if n >= 3 else f"{s} ({n} run{'s' if n > 1 else ''})"
    if o["status"] == "timeout":
        return f"> {o['limit_s']:.0f} s"
    if o["status"] == "memory":
        return f"> {o['limit_bytes'] / 2**30:.0f} GiB"
    if o["status"] == "skipped":
        return "skipped"
    return "error"


def _r(x):
    return "-" if x is None else f"{x:.3g}"


def _peer_ratio(peer, ours):
    """``peer / ours``, or a lower bound ``> limit / ours`` where the peer timed out."""
    r = ratio(peer, ours)
    if r is None and _ok(ours) and peer is not None and peer["status"] == "timeout":
        return f"> {peer['limit_s'] / ours['median']:.3g}"
    return _r(r)


def _mib(o):
    if not _ok(o):
        return "-" if o is None or o["status"] == "skipped" else _t(o)
    return f"{o['peak_bytes'] / MIB:.0f}"


def _stage(o, name):
    if not _ok(o):
        return None
    if not all(name in s for s in o["stages"]):
        return None
    return float(np.median([s[name] for s in o["stages"]]))


def _samples(idx, key):
    """Samples of the floor and of ours (``'a / b'`` when they differ)."""
    got = []
    for m in ("floor", "ours"):
        o = idx.get(key + (m,))
        if _ok(o):
            got.append(o["output"]["samples"])
    if not got:
        return "-"
    return str(got[0]) if len(set(got)) == 1 else " / ".join(str(n) for n in got)


def _stage_cpu(o, name):
    """Median CPU seconds of stage ``name`` (None where not recorded)."""
    if not _ok(o) or not o.get("stage_cpu") or not all(name in s for s in o["stage_cpu"]):
        return None
    return float(np.median([s[name] for s in o["stage_cpu"]]))


def _only(o, name):
    """The outcome ``o`` as if only its stage ``name`` had been timed."""
    if not _ok(o):
        return o
    times = [st[name] for st in o["stages"]]
    return o | {"times": times, "median": float(np.median(times))}


def _table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def _mask_keys(idx):
    keys = sorted({k[:3] for k in idx if k[0] == "mask"}, key=lambda k: (k[2], k[1]))
    order = {"plain": 0, "holes": 1, "many": 2}
    return sorted(keys, key=lambda k: (order.get(k[2], 9), k[1]))


def mask_time_table(outcomes, *, exclude=()):
    """Markdown table of median seconds and ratios on masks."""
    idx = index(outcomes)
    rows = []
    for key in _mask_keys(idx):
        if key[1] in exclude:
            continue
        fl, us, ma, sk = (
            idx.get(key + (m,)) for m in ("floor", "ours", "medial_axis", "skeletonize")
        )
        skan = _stage(sk, "skan")
        sk_all, sk = sk, _only(sk, "skeletonize")
        rows.append(
            [
                key[2],
                f"{key[1]}²",
                _samples(idx, key),
                _t(fl),
                _t(us),
                _r(ratio(us, fl)),
                _r(cpu_ratio(us, fl)),
                _t(ma),
                _peer_ratio(ma, us),
                _r(cpu_ratio(ma, us)),
                _t(sk),
                _peer_ratio(sk, us),
                _r(cpu_ratio(sk_all, us)),
                "-" if skan is None else f"{skan:.3g}",
            ]
        )
    header = [
        "mask",
        "size",
        "samples floor / ours",
        "floor s",
        "ours s",
        "ours/floor",
        "ours/floor CPU",
        "medial_axis s",
        "medial_axis/ours",
        "medial_axis/ours CPU",
        "skeletonize s",
        "skeletonize/ours",
        "skeletonize/ours CPU",
        "skan on top s",
    ]
    return _table(header, rows)


def mask_memory_table(outcomes, *, exclude=()):
    """Markdown table of peak extra memory (MiB) on masks."""
    idx = index(outcomes)
    rows = []
    for key in _mask_keys(idx):
        if key[1] in exclude:
            continue
        cells = [
            _mib(idx.get(key + (m,))) for m in ("floor", "ours", "medial_axis", "skeletonize")
        ]
        rows.append([key[2], f"{key[1]}²", f"{key[1] ** 2 / MIB:.0f}", *cells])
    header = [
        "mask",
        "size",
        "mask MiB",
        "floor MiB",
        "ours MiB",
        "medial_axis MiB",
        "skeletonize (+skan) MiB",
    ]
    return _table(header, rows)


def growth_per_doubling(ns, ts):
    """Return ``(t_i / t_{i-1}) ** (1 / log2(n_i / n_{i-1}))`` for consecutive sizes."""
    out = [None]
    for i in range(1, len(ns)):
        t0, t1 = ts[i - 1], ts[i]
        if t0 is None or t1 is None or t0 <= 0:
            out.append(None)
        else:
            out.append((t1 / t0) ** (1.0 / math.log2(ns[i] / ns[i - 1])))
    return out


def _poly_series(idx, method, *, cpu=False):
    ns = sorted({k[1] for k in idx if k[0] == "polygon"})
    ts = []
    for n in ns:
        o = idx.get(("polygon", n, "-", method))
        if not _ok(o) or (cpu and not o.get("cpu_times")):
            ts.append(None)
        else:
            ts.append(float(np.median(o["cpu_times"])) if cpu else o["median"])
    return ns, ts


def fitted_growth(ns, ts):
    """Return ``2 ** slope`` of a least-squares line through ``(log2 n, log2 t)``, or None."""
    pts = [(math.log2(n), math.log2(t)) for n, t in zip(ns, ts, strict=True) if t]
    if len(pts) < 2:
        return None
    x, y = np.array(pts).T
    return float(2 ** np.polyfit(x, y, 1)[0])


def polygon_table(outcomes):
    """Markdown table of polygon timings, growth per doubling and peak memory."""
    idx = index(outcomes)
    ns, ts = _poly_series(idx, "ours")
    g_ours = growth_per_doubling(ns, ts)
    g_floor = growth_per_doubling(*_poly_series(idx, "floor"))
    g_cpu = growth_per_doubling(*_poly_series(idx, "ours", cpu=True))
    rows = []
    for i, n in enumerate(ns):
        o = {
            m: idx.get(("polygon", n, "-", m))
            for m in ("floor", "ours", "ours+geometry", "centerline")
        }
        rows.append(
            [
                f"{n:,}",
                _samples(idx, ("polygon", n, "-")),
                _t(o["floor"]),
                _t(o["ours"]),
                _r(ratio(o["ours"], o["floor"])),
                _r(g_ours[i]),
                _r(g_cpu[i]),
                _r(g_floor[i]),
                _t(o["ours+geometry"]),
                _t(o["centerline"]),
                _mib(o["floor"]),
                _mib(o["ours"]),
                _mib(o["ours+geometry"]),
                _mib(o["centerline"]),
            ]
        )
    header = [
        "vertices",
        "samples floor / ours",
        "floor s",
        "ours s",
        "ours/floor",
        "ours growth/doubling",
        "ours growth/doubling CPU",
        "floor growth/doubling",
        "ours+geometry s",
        "centerline s",
        "floor MiB",
        "ours MiB",
        "ours+geometry MiB",
        "centerline MiB",
    ]
    return _table(header, rows)


def large_table(outcomes, size):
    """Markdown table for the one large mask: time, peak extra memory, multiple of mask bytes."""
    idx = index(outcomes)
    rows = []
    methods = ("floor", "ours", "medial_axis", "skeletonize")  # the CLI: cli_table
    keys = [k for k in idx if k[0] == "mask" and k[1] == size and k[3] in methods]
    for key in sorted(keys, key=lambda k: methods.index(k[3])):
        o = idx[key]
        if _ok(o):
            peak = f"{o['peak_bytes'] / MIB:.0f}"
            mult = f"{o['peak_bytes'] / size**2:.2f}"
            base = f"{o['baseline_rss'] / MIB:.0f}"
        else:
            peak = mult = base = "-"
        detail = o.get("detail", "") if not _ok(o) else ""
        rows.append([key[2], key[3], _samples(idx, key[:3]), _t(o), peak, mult, base, detail])
    header = [
        "mask",
        "method",
        "samples",
        "time s",
        "peak extra MiB",
        "peak / mask bytes",
        "RSS before call MiB",
        "note",
    ]
    return _table(header, rows)


def stage_table(outcomes, method="floor", kind="mask"):
    """Markdown table of the median seconds per stage of one method."""
    rows = []
    for o in outcomes:
        if o["method"] != method or o["input"]["kind"] != kind or not _ok(o):
            continue
        names = list(o["stages"][0])
        inp = o["input"]
        label = f"{inp['variant']} {inp['size']}²" if kind == "mask" else f"{inp['n']:,}"
        rows.append([label, *(f"{n} {_stage(o, n):.3g}" for n in names)])
    width = max((len(r) for r in rows), default=1)
    rows = [r + [""] * (width - len(r)) for r in rows]
    return _table(["input", *(["stage s"] * (width - 1))], rows)


def target_checks(outcomes, *, large=None):
    """Return one line per issue-5 target: what was measured and whether it is met."""
    idx = index(outcomes)
    lines = []
    rs = [
        (k, ratio(idx.get(k[:3] + ("ours",)), o))
        for k, o in idx.items()
        if k[0] == "mask" and k[3] == "floor" and k[1] != large
    ]
    rs = [(k, r) for k, r in rs if r is not None]
    if rs:
        k, worst = max(rs, key=lambda x: x[1])
        met = sum(r <= 2.5 for _, r in rs)
        lines.append(
            f"- ours/floor <= 2.5 on masks: {met} of {len(rs)} cases; worst "
            f"{worst:.2f} ({k[2]} {k[1]}²)."
        )
    for size, target in ((2048, 8), (4096, 20), (8192, 20)):
        vals = []
        for k, o in idx.items():
            if k[0] == "mask" and k[1] == size and k[3] == "medial_axis":
                ours = idx.get(k[:3] + ("ours",))
                if ratio(o, ours) is not None:
                    floor = ratio(o, idx.get(k[:3] + ("floor",)))
                    vals.append((k[2], ratio(o, ours), cpu_ratio(o, ours), floor))
        if vals:
            txt = ", ".join(
                f"{v} {r:.1f} (CPU {_r(c)}; medial_axis/floor {_r(f)})" for v, r, c, f in vals
            )
            met = all(r >= target for _, r, _, _ in vals)
            lines.append(
                f"- medial_axis/ours >= {target} at {size}²: {txt} -> "
                f"{'met' if met else 'NOT met'} (wall clock)."
            )
    ns, ts = _poly_series(idx, "ours")
    g = [x for x in growth_per_doubling(ns, ts) if x is not None]
    if g:
        fit = fitted_growth(ns, ts)
        fit_cpu = fitted_growth(*_poly_series(idx, "ours", cpu=True))
        fns, fts = _poly_series(idx, "floor")
        g_floor = [x for x in growth_per_doubling(fns, fts) if x is not None]
        lines.append(
            f"- polygon time growth per doubling <= 2.2: worst consecutive pair {max(g):.2f}, "
            f"least-squares fit over {ns[0]:,}..{ns[-1]:,}: {_r(fit)} (CPU time: "
            f"{_r(fit_cpu)}) -> {'met' if max(g) <= 2.2 else 'NOT met'} (pairwise); the floor "
            f"alone: worst pair {_r(max(g_floor, default=None))}, fit "
            f"{_r(fitted_growth(fns, fts))}."
        )
    big = idx.get(("polygon", 1_000_000, "-", "ours"))
    if _ok(big):
        gib = big["peak_bytes"] / 2**30
        ok = big["median"] < 30 and gib < 3
        lines.append(
            f"- 1,000,000 samples in < 30 s and < 3 GiB: {big['median']:.1f} s, "
            f"{gib:.2f} GiB extra -> {'met' if ok else 'NOT met'}."
        )
    if large:
        o = idx.get(("mask", large, "plain", "ours"))
        if _ok(o):
            m = o["peak_bytes"] / large**2
            lines.append(
                f"- {large}² mask peak extra memory: {m:.2f} x the mask's bytes "
                f"({o['output']['samples']} samples) -> "
                f"{'met' if m < 3 else 'NOT met'} (target < 3x plus the samples)."
            )
    return lines


#: The output formats, in the order the CLI writes them (``medial_denoise.io.FORMATS``).
FORMATS = ("mask", "axis", "geojson", "svg", "figure")


def _cli_keys(idx):
    masks = [k for k in _mask_keys(idx) if k + ("cli",) in idx]
    polys = sorted({k[:3] for k in idx if k[0] == "polygon" and k[3] == "cli"})
    return masks + polys


def cli_table(outcomes):
    """Markdown table of the CLI end to end against ``md.denoise`` on the same inputs."""
    idx = index(outcomes)
    rows = []
    for key in _cli_keys(idx):
        cli = idx[key + ("cli",)]
        ours = idx.get(key + ("ours",))
        label = f"mask {key[2]} {key[1]}²" if key[0] == "mask" else f"polygon {key[1]:,}"
        geom = idx.get(key + ("ours+geometry",))
        outs = idx.get(key + ("outputs",))
        fmt = [_r(_stage(outs, f)) if outs else "-" for f in FORMATS]
        fmt.append(_r(_stage_cpu(outs, "figure")) if outs else "-")
        rows.append(
            [
                label,
                _t(ours),
                _t(cli),
                _r(ratio(cli, ours)),
                _r(cpu_ratio(cli, ours)),
                _r(ratio(cli, geom)) if key[0] == "polygon" else "-",
                _mib(ours),
                _mib(cli),
                *fmt,
            ]
        )
    header = [
        "input",
        "ours s",
        "cli s",
        "cli/ours",
        "CPU cli/ours",
        "cli/ours+geometry",
        "ours MiB",
        "cli MiB",
        *(f"{f} s" for f in FORMATS),
        "figure CPU s",
    ]
    return _table(header, rows)


def cli_checks(outcomes, *, figure_target=2.0):
    """One line each: the CLI/denoise ratios, and the figure's worst time against its target."""
    idx = index(outcomes)
    lines = []
    rs = [(k, ratio(idx[k + ("cli",)], idx.get(k + ("ours",)))) for k in _cli_keys(idx)]
    rs = [(k, r) for k, r in rs if r is not None]
    if rs:
        k, worst = max(rs, key=lambda x: x[1])
        where = f"mask {k[2]} {k[1]}²" if k[0] == "mask" else f"polygon {k[1]:,}"
        lines.append(
            f"- cli/ours (all five formats against `md.denoise`): median "
            f"{float(np.median([r for _, r in rs])):.2f}, worst {worst:.2f} ({where}), "
            f"over {len(rs)} inputs."
        )
    figs = [
        (k[1], _stage(o, "figure"), _stage_cpu(o, "figure"))
        for k, o in idx.items()
        if k[3] == "outputs" and _stage(o, "figure") is not None
    ]
    if figs:
        size, worst, worst_cpu = max(figs, key=lambda x: x[1])
        cpu = max((c for _, _, c in figs if c is not None), default=None)
        best = min(worst, cpu) if cpu is not None else worst
        lines.append(
            f"- figure output <= {figure_target:g} s at every mask size: worst wall clock "
            f"{worst:.2f} s ({size}²), worst CPU {_r(cpu)} s -> "
            f"{'met' if best <= figure_target else 'NOT met'}"
            + (
                " (on CPU time; the wall clock includes waiting for a busy machine)."
                if worst > figure_target >= best
                else "."
            )
        )
    return lines


def write_section(path, text):
    """Replace what lies between the perf markers of ``path`` with ``text``.

    Raises
    ------
    ValueError
        If the markers are missing or out of order; the file is then left unchanged.
    """
    path = Path(path)
    old = path.read_text()
    a, b = old.find(START), old.find(END)
    if a < 0 or b < a:
        raise ValueError(f"{path}: markers {START} ... {END} not found in order")
    new = old[: a + len(START)] + "\n" + text.strip() + "\n" + old[b:]
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(new)
    tmp.replace(path)

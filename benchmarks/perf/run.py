"""Performance benchmark of medial-denoise (issue 5): ``python benchmarks/perf/run.py --quick``.

``--quick`` (a few minutes): masks 1024² and 2048², polygons of 10k to 80k samples, noise
masks (checkerboard 256², salt-and-pepper 512²). ``--full`` (under about 30 minutes): masks
512² to 8192², polygons of 10k to 1M samples, noise masks (checkerboard 256² and 512²,
salt-and-pepper 1024² and 2048²) and a 16384² mask; writes the perf section of
``BENCHMARKS.md``. ``--profile`` writes pyinstrument profiles of ours on the 8192² plain mask
and the 1M-sample polygon. Every case runs in a fresh
subprocess (see :mod:`perf.child`); timings are medians of up to 3 (5 for cheap cases) runs.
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
from pathlib import Path

if __package__ in (None, ""):  # run as a script: make ``perf`` importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from perf import report
from perf.inputs import MASK_KINDS
from perf.measure import BENCH_DIR, SRC, child_env, mask_input, polygon_input, run_case, spec

__all__ = ["FULL", "QUICK", "build_plan", "import_time", "machine", "main", "render", "run_plan"]

REPO = BENCH_DIR.parent
GIB = 2**30

QUICK = {
    "name": "quick",
    "mask_sizes": (1024, 2048),
    "variants": MASK_KINDS,
    "skan_sizes": (2048,),
    "polygon_sizes": (10_000, 20_000, 40_000, 80_000),
    "noise_sizes": {"checker": (256,), "salt": (512,)},
    "large": None,
    "peer_limit": 30.0,
    "peer_budget": 15.0,
    "centerline_limit": 10.0,
    "mem_limit": 8 * GIB,
}
FULL = {
    "name": "full",
    "mask_sizes": (512, 1024, 2048, 4096, 8192),
    "variants": MASK_KINDS,
    "skan_sizes": (2048, 4096, 8192, 16384),
    "polygon_sizes": (10_000, 20_000, 40_000, 80_000, 160_000, 320_000, 640_000, 1_000_000),
    "noise_sizes": {"checker": (256, 512), "salt": (1024, 2048)},
    "large": 16384,
    "peer_limit": 60.0,
    "peer_budget": 40.0,
    "large_peer_limit": 120.0,
    "centerline_limit": 60.0,
    "mem_limit": 8 * GIB,
}


def build_plan(cfg, *, methods=None):
    """Return the measurements of a configuration as ``(series, spec, limits)`` tuples.

    ``series`` groups one method on one input family in increasing size: once a case of a
    series hits a limit, the larger ones are skipped. skan runs on top of skeletonize only
    at ``cfg['skan_sizes']`` (each skan process spends about 5 s compiling with numba).
    """
    plan = []

    def add(series, method, inp, repeats, budget, limit, options=None):
        if methods is None or method in methods:
            sp = spec(method, inp, repeats=repeats, budget=budget, options=options)
            plan.append((series, sp, {"time_limit": limit, "mem_limit": cfg["mem_limit"]}))

    def mask_case(variant, size, *, repeats=None, peer_limit=None, budget=None):
        inp = mask_input(size, variant)
        reps = repeats or (5 if size <= 2048 else 3)
        for m in ("floor", "ours", "cli"):
            add((m, variant), m, inp, reps, budget or 60, 300.0)
        if variant == "plain":
            add(("outputs", variant), "outputs", inp, reps, budget or 60, 300.0)
        peer = (peer_limit or cfg["peer_limit"], budget or cfg["peer_budget"])
        add(("medial_axis", variant), "medial_axis", inp, repeats or 3, peer[1], peer[0])
        add(
            ("skeletonize", variant),
            "skeletonize",
            inp,
            repeats or 3,
            peer[1],
            peer[0],
            {"skan": size in cfg["skan_sizes"]},
        )

    for variant in cfg["variants"]:
        for size in cfg["mask_sizes"]:
            mask_case(variant, size)
    keep = {"remove_specks": False, "fill_holes": False}  # the whole axis of the noise
    for variant, sizes in cfg.get("noise_sizes", {}).items():  # floor and ours only
        for size in sizes:
            for m in ("floor", "ours"):
                opts = keep if m == "ours" else None
                add((m, variant), m, mask_input(size, variant), 3, 60, 600.0, opts)
    for n in cfg["polygon_sizes"]:
        inp = polygon_input(n)
        reps = 5 if n <= 100_000 else 3
        add(("floor", "polygon"), "floor", inp, reps, 60, 300.0)
        add(("ours", "polygon"), "ours", inp, reps, 90, 300.0)
        add(("ours+geometry", "polygon"), "ours+geometry", inp, 3, 30, 120.0)
        add(("cli", "polygon"), "cli", inp, 3, 30, 120.0)
        limit = cfg["centerline_limit"]
        add(("centerline", "polygon"), "centerline", inp, 3, limit, limit)
    if cfg.get("large"):
        # the same series as the plain blob: a peer that failed at 8192² is skipped here
        mask_case("plain", cfg["large"], repeats=1, peer_limit=cfg["large_peer_limit"], budget=1)
    return plan


def _label(sp):
    inp = sp["input"]
    what = (
        f"mask {inp['variant']} {inp['size']}²"
        if inp["kind"] == "mask"
        else (f"polygon {inp['n']:,}")
    )
    return f"{what} {sp['method']}"


def run_plan(plan, *, runner=run_case, log=sys.stderr):
    """Run every measurement of ``plan`` in order; return the outcomes."""
    failed = {}
    outcomes = []
    for i, (series, sp, limits) in enumerate(plan, 1):
        if series in failed:
            o = {
                "method": sp["method"],
                "input": sp["input"],
                "status": "skipped",
                "detail": f"{failed[series]} at a smaller size",
            }
        else:
            o = runner(sp, **limits)
            if o["status"] in ("timeout", "memory"):
                failed[series] = o["detail"]
        outcomes.append(o)
        if log is not None:
            if o["status"] == "ok":
                msg = (
                    f"{o['median']:.3g} s ({len(o['times'])} runs), "
                    f"{o['peak_bytes'] / 2**20:.0f} MiB"
                )
            else:
                msg = f"{o['status']}: {o.get('detail', '')}"
            print(f"[{i}/{len(plan)}] {_label(sp)}: {msg}", file=log, flush=True)
    return outcomes


def machine():
    """Describe the machine: CPU model and count, memory, Python, library versions, load."""
    info = {"python": platform.python_version(), "platform": platform.platform()}
    try:
        lscpu = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        fields = dict(re.findall(r"^([^:\n]+):\s*(.*)$", lscpu, flags=re.M))
        for k in ("Model name", "CPU(s)", "Thread(s) per core", "Hypervisor vendor"):
            if k in fields:
                info[k] = fields[k]
    except (OSError, subprocess.CalledProcessError):
        pass
    try:
        mem = Path("/proc/meminfo").read_text().split("\n", 1)[0].split()[1]
        info["memory GiB"] = f"{int(mem) / 2**20:.1f}"
    except (OSError, IndexError):
        pass
    from importlib import metadata

    for pkg in (
        "numpy",
        "scipy",
        "shapely",
        "scikit-image",
        "skan",
        "centerline",
        "medial-denoise",
    ):
        try:
            info[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            info[pkg] = "not installed"
    try:
        info["git"] = subprocess.run(
            ["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    try:
        dirty = subprocess.run(
            ["git", "-C", str(REPO), "status", "--porcelain", "--", "src"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        if dirty:
            info["git"] = info.get("git", "?") + f" + {len(dirty.splitlines())} changed src files"
    except (OSError, subprocess.CalledProcessError):
        pass
    info["load average"] = " ".join(f"{x:.2f}" for x in os.getloadavg())
    return info


def _import_tree(stderr):
    """Parse ``-X importtime`` output into ``(name, parent, cumulative seconds)`` rows."""
    rows = re.findall(r"import time:\s+\d+ \|\s+(\d+) \|( +)(\S+)", stderr)
    out, stack = [], []
    for cum, ind, name in reversed(rows):  # the output is post-order: parents come last
        depth = len(ind)
        while stack and stack[-1][0] >= depth:
            stack.pop()
        out.append((name, stack[-1][1] if stack else None, int(cum) / 1e6))
        stack.append((depth, name))
    return out


def import_time(repeats=5):
    """Time ``import medial_denoise`` in fresh interpreters (``python -X importtime``).

    Returns
    -------
    dict
        ``median`` and ``max`` seconds of the package's cumulative import time, and
        ``heaviest``: the costliest third-party imports made directly by medial_denoise
        modules (``'module -> import'``), with their median cumulative seconds.
    """
    totals, heavy = [], {}
    for _ in range(repeats):
        p = subprocess.run(
            [sys.executable, "-X", "importtime", "-c", "import medial_denoise"],
            capture_output=True,
            text=True,
            env=child_env(),
        )
        if p.returncode != 0:
            return {"error": p.stderr.strip().splitlines()[-1:]}
        tree = _import_tree(p.stderr)
        totals += [c for n, parent, c in tree if n == "medial_denoise" and parent is None]
        for name, parent, cum in tree:
            if parent and parent.startswith("medial_denoise") and "medial_denoise" not in name:
                heavy.setdefault(f"{parent} -> {name}", []).append(cum)
    totals.sort()
    med = {k: sorted(v)[len(v) // 2] for k, v in heavy.items()}
    worst = sorted(med.items(), key=lambda kv: -kv[1])[:8]
    return {"median": totals[len(totals) // 2], "max": totals[-1], "heaviest": worst}


def render(outcomes, meta, cfg):
    """Return the markdown of the perf section."""
    large = cfg.get("large")
    parts = [
        f"Date: {meta['date']}. Command: `{meta['command']}` ({meta['elapsed']:.0f} s).",
        "",
        "Machine: " + ", ".join(f"{k} {v}" for k, v in meta["machine"].items()) + ".",
        "",
        "Times are wall-clock medians of the runs made (3 or 5; fewer where marked, when "
        "more runs would exceed the case's budget), each case in a fresh subprocess after a "
        "warm-up on a tiny input; every ratio is between medians of this one run. `CPU` "
        "columns use the process CPU time instead, less sensitive to other load on the "
        "machine (for skeletonize it includes skan where skan ran, about 1 %). Memory is the "
        "peak resident set size of the call above the resident size just before it (Linux "
        "`VmHWM`, reset through `/proc/self/clear_refs`): the memory the method needs beyond "
        "its input and the interpreter. Inputs: `benchmarks/perf/inputs.py` (seeded noisy "
        "blobs with 1 px jitter and 3-12 px spikes; noisy star polygons). `> x s` / "
        "`> x GiB`: killed at that limit; larger sizes of the same method and input family "
        "are then skipped.",
        "",
        "### Targets",
        "",
        *report.target_checks(outcomes, large=large),
        "",
        "### Masks: time",
        "",
        "Floor: `find_contours` + 1 px resampling + Delaunay + `shapely.contains_xy` + "
        "circumcircles. Ours: `md.denoise(mask, threshold=0.005)` including `.mask`. "
        "skeletonize: `skimage.morphology.skeletonize` alone; skan on top: then "
        "`skan.Skeleton` and `skan.summarize` (only at "
        + ", ".join(f"{n}²" for n in cfg["skan_sizes"])
        + "; numba compiles for ~5 s per process, outside the timing).",
        "",
        report.mask_time_table(outcomes, exclude=(large,)),
        "",
        "### Masks: peak extra memory",
        "",
        report.mask_memory_table(outcomes, exclude=(large,)),
        "",
        "### Polygons",
        "",
        "Noisy star polygon with n vertices. Ours: `md.denoise(polygon, threshold=0.005)`: "
        "its default spacing keeps the n vertices as the samples; the floor samples the "
        "same way. ours+geometry adds `res.geometry`. centerline: PyPI `centerline` "
        "(scipy Voronoi of the boundary densified at `perimeter / n`, ridges clipped to "
        f"the polygon), limit {cfg['centerline_limit']:.0f} s per run.",
        "",
        report.polygon_table(outcomes),
    ]
    if large:
        parts += [
            "",
            f"### A {large}² mask ({large**2 / 2**20:.0f} MiB of bool)",
            "",
            f"Peers limited to {cfg['large_peer_limit']:.0f} s and "
            f"{cfg['mem_limit'] / GIB:.0f} GiB resident.",
            "",
            report.large_table(outcomes, large),
        ]
    parts += [
        "",
        "### The command line end to end",
        "",
        "cli: `medial-denoise -q denoise INPUT -o DIR` run in the measuring process (the "
        "`main` of `medial_denoise.cli`, imports warm), every output format: reading the "
        "`.npy` mask or GeoJSON polygon, `denoise` at the default 0.5 %, and writing the mask "
        "PNG, axis JSON, axis GeoJSON, SVG and four-panel figure. ours: `md.denoise` on the "
        "same input in the same run (masks: with `.mask`; polygons: ours+geometry adds "
        "`res.geometry`, which every output but the axis JSON needs). The format columns "
        "(plain masks) are `write_outputs` of one format at a time after the same "
        "`md.denoise`.",
        "",
        *report.cli_checks(outcomes),
        "",
        report.cli_table(outcomes),
    ]
    parts += [
        "",
        "### Where the floor's time goes",
        "",
        report.stage_table(outcomes, "floor", "mask"),
    ]
    it = meta.get("import_time", {})
    if "median" in it:
        heavy = ", ".join(f"{n} {s:.3f}" for n, s in it["heaviest"] if s >= 0.005)
        parts += [
            "",
            f"`import medial_denoise` (`python -X importtime`, 5 fresh runs): median "
            f"{it['median']:.3f} s, max {it['max']:.3f} s (target < 0.3 s); heaviest "
            f"imports made by our modules (cumulative s): {heavy}.",
        ]
    return "\n".join(parts)


def profile(out_dir):
    """Write pyinstrument profiles of ours on the 8192² plain mask and the 1M polygon."""
    from pyinstrument import Profiler

    import medial_denoise as md
    from perf.inputs import blob_mask, noisy_polygon

    md.denoise(blob_mask(128), threshold=0.005)  # warm-up: lazy imports
    poly, spacing = noisy_polygon(1_000_000)
    cases = {
        "mask-8192": (blob_mask(8192), {}),
        "polygon-1M": (poly, {"spacing": spacing}),
    }
    paths = []
    for name, (data, options) in cases.items():
        prof = Profiler(interval=0.001)
        prof.start()
        res = md.denoise(data, threshold=0.005, **options)
        _ = res.mask
        prof.stop()
        path = out_dir / f"profile-{name}.txt"
        path.write_text(prof.output_text(unicode=False, color=False))
        paths.append(path)
        print(f"profile of ours on {name}: {path}", file=sys.stderr)
    return paths


def main(argv=None):
    """Parse the command line and run the benchmark."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true", help="small sizes, under 2 minutes")
    mode.add_argument("--full", action="store_true", help="all sizes, under ~30 minutes")
    ap.add_argument("--profile", action="store_true", help="only write pyinstrument profiles")
    ap.add_argument("--methods", nargs="+", help="only these methods (floor, ours, ...)")
    ap.add_argument("--noise", action="store_true", help="only the noise-mask families")
    ap.add_argument(
        "--write",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="write the perf section of BENCHMARKS.md (default: with --full)",
    )
    ap.add_argument(
        "--out",
        type=Path,
        default=REPO / "out" / "perf",
        help="folder for the JSON results and profiles",
    )
    ap.add_argument(
        "--from-json",
        type=Path,
        help="re-render (and with --write, write) the tables of an earlier results JSON",
    )
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    if args.from_json:
        saved = json.loads(args.from_json.read_text())
        text = render(saved["outcomes"], saved["meta"], saved["config"])
        print(text)
        if args.write:
            report.write_section(REPO / "BENCHMARKS.md", text)
        return 0
    if args.profile:
        if SRC.is_dir():
            sys.path.insert(0, str(SRC))
        profile(args.out)
        return 0
    cfg = FULL if args.full else QUICK
    if args.noise:
        cfg = dict(cfg, mask_sizes=(), polygon_sizes=(), large=None, name=cfg["name"] + "-noise")
    t0 = time.monotonic()
    meta = {
        "date": dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "command": "python benchmarks/perf/run.py "
        + " ".join(a for a in (argv or sys.argv[1:]) if a not in ("--write", "--no-write")),
        "machine": machine(),
    }
    outcomes = run_plan(build_plan(cfg, methods=args.methods))
    meta["import_time"] = import_time()
    meta["elapsed"] = time.monotonic() - t0
    meta["machine"]["load average"] += (
        " at start, " + " ".join(f"{x:.2f}" for x in os.getloadavg()) + " at end"
    )
    text = render(outcomes, meta, cfg)
    (args.out / f"results-{cfg['name']}.json").write_text(
        json.dumps({"meta": meta, "config": cfg, "outcomes": outcomes}, indent=1)
    )
    print(text)
    if args.write or (args.write is None and args.full and not args.noise):
        report.write_section(REPO / "BENCHMARKS.md", text)
        print(f"wrote the perf section of {REPO / 'BENCHMARKS.md'}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

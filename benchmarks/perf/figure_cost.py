"""Time and peak memory of the four-panel figure alone: ``python benchmarks/perf/figure_cost.py``.

For each size (default 1024, 4096 and 16384) and mask kind, a fresh subprocess builds the
seeded noisy blob of :mod:`perf.inputs`, runs ``md.denoise`` (and ``.mask``), then times
``render_figure(result, original=mask)``, the PNG the CLI writes: wall and CPU seconds, and
the peak resident memory above the resident size just before the call (``VmHWM`` after a
reset, as in :mod:`perf.child`). ``--cap GIB`` limits the child's address space above that
size, so that a figure that would need far more fails with ``MemoryError`` instead of
exhausting the machine. ``--save DIR`` keeps the PNGs to look at.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

if __package__ in (None, ""):  # run as a script: make ``perf`` importable
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from perf.measure import child_env

__all__ = ["main", "measure_figure"]


def measure_figure(size, kind="plain", *, cap_gib=None, save=None):
    """Measure the figure of one input in this process; return a JSON-able dict."""
    import gc
    import resource
    import time

    import medial_denoise as md
    from medial_denoise.plotting import render_figure
    from perf.child import peak_reset, read_status
    from perf.inputs import blob_mask

    render_figure(md.denoise(blob_mask(96), threshold=0.005))  # warm-up: imports, fonts
    mask = blob_mask(size, kind=kind)
    t0 = time.perf_counter()
    res = md.denoise(mask, threshold=0.005)
    _ = res.mask
    denoise_s = time.perf_counter() - t0
    gc.collect()
    resettable = peak_reset()
    rss0 = read_status("VmRSS") or 0
    if cap_gib:
        limit = int(rss0 + cap_gib * 2**30)
        resource.setrlimit(resource.RLIMIT_AS, (limit, resource.RLIM_INFINITY))
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        png = render_figure(res, original=mask)
        status = "ok"
    except MemoryError:
        png, status = None, f"MemoryError (address space capped at {cap_gib:g} GiB more)"
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    peak = (read_status("VmHWM") or 0) - rss0 if resettable else None
    if save and png:
        Path(save).mkdir(parents=True, exist_ok=True)
        (Path(save) / f"figure-{kind}-{size}.png").write_bytes(png)
    return {
        "size": size,
        "kind": kind,
        "nodes": len(res.radii),
        "denoise_s": round(denoise_s, 3),
        "figure_s": round(wall, 3),
        "figure_cpu_s": round(cpu, 3),
        "figure_peak_mib": None if peak is None else round(peak / 2**20),
        "status": status,
    }


def main(argv=None):
    """Run each size and kind in a fresh subprocess and print one line each."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("sizes", nargs="*", type=int, default=[1024, 4096, 16384])
    ap.add_argument("--kinds", nargs="+", default=["plain"])
    ap.add_argument("--cap", type=float, default=6.0, help="address space cap, GiB (0: none)")
    ap.add_argument("--save", help="folder for the PNGs")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.child:
        print(json.dumps(measure_figure(**json.loads(args.child))))
        return 0
    print("| mask | axis nodes | denoise s | figure s | figure CPU s | figure peak MiB | status |")
    print("|---|---|---|---|---|---|---|")
    for kind in args.kinds:
        for size in args.sizes:
            spec = {"size": size, "kind": kind, "cap_gib": args.cap or None, "save": args.save}
            p = subprocess.run(
                [sys.executable, __file__, "--child", json.dumps(spec)],
                capture_output=True,
                text=True,
                env=child_env(),
            )
            if p.returncode != 0:
                print(f"| {kind} {size}² | - | - | - | - | - | error: {p.stderr.strip()[-200:]} |")
                continue
            r = json.loads(p.stdout.strip().splitlines()[-1])
            print(
                f"| {kind} {size}² | {r['nodes']} | {r['denoise_s']:.2f} | {r['figure_s']:.2f} "
                f"| {r['figure_cpu_s']:.2f} | {r['figure_peak_mib']} | {r['status']} |",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())

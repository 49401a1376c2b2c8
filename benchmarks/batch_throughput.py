"""Throughput of ``medial-denoise batch``: -j 1 against -j 2, process pool against Dask.

Runs, side by side in one session (so that the load of a shared machine affects them alike):

1. every MPEG-7 silhouette and every Natural Earth lake (../shared/data) through the
   ``batch`` command in a subprocess with ``-j 1``, ``-j 2`` and ``--scheduler`` on a Dask
   ``LocalCluster`` of 2 one-thread worker processes started beforehand (as an existing
   cluster would be); each run writes into a fresh folder, and the files of the three runs
   are checked to be identical;
2. the cost of the executors themselves: 2000 no-op tasks through the process pool and Dask;
3. one large mask of the perf benchmark's ``many`` family (8 x 8 objects) denoised in one
   process and with :func:`medial_denoise.batch.denoise_split` on 2 workers, checked equal.

Usage::

    python benchmarks/batch_throughput.py            # all 1400 shapes, 412 lakes, 8192^2
    python benchmarks/batch_throughput.py --quick    # 200 shapes, the lakes, 2048^2

Needs ``pip install -e '.[dask]'`` for the Dask rows (else they are skipped).
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
DATA = HERE.parent.parent / "shared" / "data"
sys.path.insert(0, str(HERE.parent))


def _noop(x):
    return x


def _digest(folder):
    h = hashlib.sha256()
    for p in sorted(folder.iterdir()):
        if p.name != "manifest.csv":
            h.update(p.name.encode() + p.read_bytes())
    return h.hexdigest()


def run_batch(inputs, out, formats, extra):
    cmd = [sys.executable, "-m", "medial_denoise.cli", "-q", "batch", *map(str, inputs)]
    cmd += ["-o", str(out), "-f", formats, *extra]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    with open(out / "manifest.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    secs = [float(r["seconds"]) for r in rows if r["status"] == "ok"]
    return {
        "wall": wall,
        "exit": proc.returncode,
        "tasks": len(rows),
        "ok": len(secs),
        "task_sum": sum(secs),
        "task_median": statistics.median(secs) if secs else float("nan"),
        "digest": _digest(out),
    }


def executor_overhead(scheduler, n=2000):
    from medial_denoise.batch import execute

    out = {}
    for name, kw in [("pool", {"jobs": 2}), ("dask", {"scheduler": scheduler})]:
        if name == "dask" and scheduler is None:
            continue
        list(execute(_noop, list(range(50)), **kw))  # start / warm up
        t0 = time.perf_counter()
        got = sorted(o.result() for _, o in execute(_noop, list(range(n)), **kw))
        assert got == list(range(n))
        out[name] = (time.perf_counter() - t0) / n
    return out


def split_bench(size, jobs):
    from benchmarks.perf.inputs import blob_mask

    import medial_denoise as md
    from medial_denoise.batch import denoise_split

    mask = blob_mask(size, kind="many", rng=1)
    t0 = time.perf_counter()
    md.sample_boundary(mask)
    t_sample = time.perf_counter() - t0
    t0 = time.perf_counter()
    one = md.denoise(mask, threshold=0.005)
    t_one = time.perf_counter() - t0
    t0 = time.perf_counter()
    split = denoise_split(mask, jobs=jobs, threshold=0.005)
    t_split = time.perf_counter() - t0
    return {
        "size": size,
        "objects": one.n_objects,
        "nodes": len(one.status),
        "one": t_one,
        "split": t_split,
        "sample": t_sample,
        "equal": bool(split == one),
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="200 shapes and a 2048^2 mask")
    ap.add_argument("--formats", default="mask,axis", help="batch --formats (default mask,axis)")
    ap.add_argument("--split-size", type=int, default=None, help="side of the split mask")
    ap.add_argument("--no-dask", action="store_true")
    ap.add_argument(
        "--parts", default="mpeg7,lakes,overhead,split", help="which parts to run (comma list)"
    )
    args = ap.parse_args(argv)

    shapes = sorted((DATA / "mpeg7").glob("*.gif"))
    if args.quick:
        shapes = shapes[::7][:200]
    lakes = DATA / "gis" / "ne_50m_lakes.geojson"
    split_size = args.split_size or (2048 if args.quick else 8192)
    cluster = None
    if not args.no_dask:
        try:
            import distributed

            cluster = distributed.LocalCluster(
                n_workers=2,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address="127.0.0.1:0",
            )
        except ImportError:
            print("dask not installed: no Dask rows")
    scheduler = cluster.scheduler_address if cluster else None
    print(f"machine: {os.cpu_count()} cores (shared); python {sys.version.split()[0]}")
    print(f"formats: {args.formats}; threshold 0.5 %")
    modes = [("-j 1", ["-j", "1"]), ("-j 2", ["-j", "2"])]
    if scheduler:
        modes.append(("dask 2w", ["--scheduler", scheduler]))
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        sets = [("mpeg7", f"mpeg7 x{len(shapes)}", shapes), ("lakes", "lakes x412", [lakes])]
        for part, label, inputs in sets:
            if part not in args.parts:
                continue
            for mode, extra in modes:
                out = pathlib.Path(tmp) / f"{label}-{mode}".replace(" ", "_")
                r = run_batch(inputs, out, args.formats, extra)
                results[(label, mode)] = r
                print(
                    f"{label:<12} {mode:<8} wall {r['wall']:7.2f} s  tasks {r['ok']}/{r['tasks']}"
                    f"  sum of task s {r['task_sum']:7.2f}"
                    f"  median task {r['task_median'] * 1e3:6.1f} ms  exit {r['exit']}",
                    flush=True,
                )
            base = results[(label, "-j 1")]
            j2 = results[(label, "-j 2")]
            same = all(results[(label, m)]["digest"] == base["digest"] for m, _ in modes)
            print(f"{label:<12} speed-up -j 2 / -j 1: {base['wall'] / j2['wall']:.2f}x")
            if scheduler:
                d = results[(label, "dask 2w")]
                print(
                    f"{label:<12} Dask overhead vs -j 2: "
                    f"{100 * (d['wall'] / j2['wall'] - 1):+.1f} %"
                )
            print(f"{label:<12} files identical across executors: {same}", flush=True)
    over = executor_overhead(scheduler) if "overhead" in args.parts else {}
    for name, sec in over.items():
        print(f"executor overhead per no-op task, {name}: {sec * 1e3:.2f} ms")
    s = split_bench(split_size, 2) if "split" in args.parts else {"equal": True}
    print(
        f"split {s['size']}^2 many ({s['objects']} objects, {s['nodes']} nodes): one process "
        f"{s['one']:.2f} s, denoise_split on 2 workers {s['split']:.2f} s, speed-up "
        f"{s['one'] / s['split']:.2f}x; serial boundary sampling {s['sample']:.2f} s; "
        f"equal {s['equal']}"
    ) if "size" in s else None
    if cluster is not None:
        cluster.close()
    return 0 if all(r["exit"] == 0 for r in results.values()) and s["equal"] else 1


if __name__ == "__main__":
    np.seterr(all="ignore")
    sys.exit(main())

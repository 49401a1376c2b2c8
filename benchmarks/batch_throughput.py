"""Throughput of ``medial-denoise batch``: -j 1 against -j 2, process pool against Dask.

Runs, side by side in one session (so that the load of a shared machine affects them alike):

1. every MPEG-7 silhouette and every Natural Earth lake (../shared/data) through the
   ``batch`` command in a subprocess with ``-j 1``, ``-j 2`` and ``--scheduler`` on a Dask
   ``LocalCluster`` of 2 one-thread worker processes started beforehand (as an existing
   cluster would be); each run writes into a fresh folder, and the files of the three runs
   are checked to be identical. Besides wall-clock times it gives the CPU seconds of each
   mode (the batch process and its workers; for Dask also the cluster's processes and the
   scheduler's threads), which a shared machine's load changes much less;
2. the cost of the executors themselves: 2000 no-op tasks through the process pool and Dask
   (which sends them in chunks, as it does the batch's tasks);
3. one large mask of the perf benchmark's ``many`` family (8 x 8 objects) denoised in one
   process and with :func:`medial_denoise.batch.denoise_split` on 2 workers (a pool kept
   for many inputs, and a pool started for the one call), medians of 3, checked equal.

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


def _tree_cpu(procs, seen):
    """Record in `seen` the CPU seconds (user + system) of `procs` and their descendants."""
    import psutil

    for proc in procs:
        try:
            tree = [proc, *proc.children(recursive=True)]
        except psutil.Error:
            continue
        for p in tree:
            try:
                t = p.cpu_times()
                seen[p.pid] = t.user + t.system
            except psutil.Error:
                pass


def _cluster_cpu(cluster):
    """CPU seconds of this process (the scheduler's threads) and the cluster's processes."""
    if cluster is None:
        return 0.0
    import psutil

    seen = {}
    _tree_cpu(psutil.Process().children(), seen)
    return time.process_time() + sum(seen.values())


def run_batch(inputs, out, formats, extra, cluster=None):
    cmd = [sys.executable, "-m", "medial_denoise.cli", "-q", "batch", *map(str, inputs)]
    cmd += ["-o", str(out), "-f", formats, *extra]
    try:
        import psutil  # comes with dask's distributed
    except ImportError:
        psutil = None
    k0 = _cluster_cpu(cluster)
    t0 = time.perf_counter()
    seen = {}  # CPU seconds of the batch process and its workers, polled while they live
    with tempfile.TemporaryFile("w+") as err:
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err)
        watched = psutil.Process(proc.pid) if psutil else None
        while proc.poll() is None:
            if watched is not None:
                _tree_cpu([watched], seen)
            time.sleep(0.2)
    wall = time.perf_counter() - t0
    cpu = sum(seen.values()) + _cluster_cpu(cluster) - k0 if psutil else float("nan")
    with open(out / "manifest.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    secs = [float(r["seconds"]) for r in rows if r["status"] == "ok"]
    return {
        "wall": wall,
        "cpu": cpu,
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


def _median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), value


def split_bench(size, jobs, repeat=3):
    """One process against denoise_split on `jobs` workers: started per call, and kept."""
    import concurrent.futures as cf
    import multiprocessing

    from benchmarks.perf.inputs import blob_mask

    import medial_denoise as md
    from medial_denoise._contours import contour_loops
    from medial_denoise.batch import denoise_split

    mask = blob_mask(size, kind="many", rng=1)
    md.denoise(mask[:600, :600], threshold=0.005)  # imports, caches
    t_trace, _ = _median_time(lambda: contour_loops(mask), repeat)
    t_sample, _ = _median_time(lambda: md.sample_boundary(mask), repeat)
    t_one, one = _median_time(lambda: md.denoise(mask, threshold=0.005), repeat)
    t_cold, cold = _median_time(lambda: denoise_split(mask, jobs=jobs, threshold=0.005), 1)
    ctx = multiprocessing.get_context("forkserver")
    with cf.ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
        denoise_split(mask[:600, :600], pool=pool, jobs=jobs, threshold=0.005)  # start them
        t_warm, warm = _median_time(
            lambda: denoise_split(mask, pool=pool, jobs=jobs, threshold=0.005), repeat
        )
    return {
        "size": size,
        "objects": one.n_objects,
        "nodes": len(one.status),
        "one": t_one,
        "cold": t_cold,
        "warm": t_warm,
        "trace": t_trace,
        "sample": t_sample,
        "equal": bool(cold == one and warm == one),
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
                r = run_batch(
                    inputs, out, args.formats, extra, cluster if "dask" in mode else None
                )
                results[(label, mode)] = r
                print(
                    f"{label:<12} {mode:<8} wall {r['wall']:7.2f} s  tasks {r['ok']}/{r['tasks']}"
                    f"  sum of task s {r['task_sum']:7.2f}"
                    f"  median task {r['task_median'] * 1e3:6.1f} ms  CPU {r['cpu']:7.2f} s"
                    f"  exit {r['exit']}  load {os.getloadavg()[0]:.1f}",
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
                    f"{100 * (d['wall'] / j2['wall'] - 1):+.1f} % wall, "
                    f"{100 * (d['cpu'] / j2['cpu'] - 1):+.1f} % CPU"
                )
            print(f"{label:<12} files identical across executors: {same}", flush=True)
    over = executor_overhead(scheduler) if "overhead" in args.parts else {}
    for name, sec in over.items():
        print(f"executor overhead per no-op task, {name}: {sec * 1e3:.2f} ms")
    s = split_bench(split_size, 2) if "split" in args.parts else {"equal": True}
    if "size" in s:
        print(
            f"split {s['size']}^2 many ({s['objects']} objects, {s['nodes']} nodes), medians: "
            f"one process {s['one']:.2f} s (sampling {s['sample']:.2f} s, of which contour "
            f"tracing {s['trace']:.2f} s); denoise_split on 2 workers: kept pool "
            f"{s['warm']:.2f} s (speed-up {s['one'] / s['warm']:.2f}x), pool started for "
            f"the call {s['cold']:.2f} s ({s['one'] / s['cold']:.2f}x); equal {s['equal']}"
        )
    print(f"load average at the end: {os.getloadavg()}")
    if cluster is not None:
        cluster.close()
    return 0 if all(r["exit"] == 0 for r in results.values()) and s["equal"] else 1


if __name__ == "__main__":
    np.seterr(all="ignore")
    sys.exit(main())

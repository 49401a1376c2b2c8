"""Polygon centreline peers: ours against pygeoops' ``centerline`` and the ``centerline`` package.

Run from the repository root (peers from ``pip install -e '.[bench]'``):

    python benchmarks/polygon_peers.py            # full: 28 synthetic polygons, 412 lakes
    python benchmarks/polygon_peers.py --quick    # 6 synthetic polygons, 8 lakes

Inputs. (a) The built-in synthetic shapes as exact polygons, in pixel units at 256 px: each
clean shape, and its noisy versions with the protrusions of the raster quality benchmark
(``quality/run.py``: same seeds, same noise, so the same ground truth: true corners,
protrusions). (b) The Natural Earth 1:50m lakes, each projected to metres in a local
azimuthal equidistant projection centred on it (``medial_denoise.geo.crs``).

Methods (every one gets the same polygon, and the centreline it returns is scored the same
way, see ``medial_bench.lines``):

- ``ours``: ``md.denoise(polygon)`` (threshold 0.5 %, restoration on), the kept axis as lines
  (``result.axis_lines()``); ``ours prune-only``: the same with ``restore=False``.
- ``pygeoops default``: ``pygeoops.centerline(polygon)`` with its own automatic parameters
  (densify, branch length and simplification from the average width ``w``: ``-1, -1, -0.25``
  times ``w``); ``pygeoops extend``: the same with ``extend=True`` (lines carried on to the
  boundary, its option for that); ``pygeoops matched``: set like ours, boundary densified at
  our sample spacing ``sqrt(A) / 100`` and end branches shorter than ``sqrt(0.005 A)`` (the
  side of a square of our threshold area, as the skan baseline of the raster benchmark)
  removed, no simplification.
- ``centerline matched``: ``centerline.geometry.Centerline(polygon, interpolation_distance=
  sqrt(A) / 100)``; ``centerline default``: its default ``interpolation_distance=0.5`` (input
  units: 0.5 px on the synthetic shapes, 0.5 m on the lakes, where only a sample of lakes
  spread over the sizes is tried). Both in a worker process with a per-shape timeout; a run
  past it is killed and counted as *did not finish*.

Every shape is run by all methods one after another on the same machine (ours and pygeoops
in this process, ``centerline`` in its worker, timed inside it), so times compare side by
side. Results: markdown tables on stdout, and ``--json PATH`` for every row.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import platform
import sys
import time
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import shapely

if __package__ in (None, ""):  # run as a script: make ``medial_bench`` importable
    sys.path.insert(0, str(Path(__file__).resolve().parent))

import medial_denoise as md  # noqa: E402
from medial_bench.data import LAKES  # noqa: E402
from medial_bench.lines import NOISE, REACH, SIMPLIFY, outline_corners, score_lines  # noqa: E402
from medial_denoise.synthetic import SHAPE_NAMES, make_synthetic  # noqa: E402

THRESHOLD = 0.005  # ours' default, fraction of the area
SPACING = 0.01  # ours' default polygon sample spacing, fraction of sqrt(area)
RESOLUTION = 256
METHODS = (
    "ours",
    "ours prune-only",
    "pygeoops default",
    "pygeoops extend",
    "pygeoops matched",
    "centerline matched",
    "centerline default",
)
WORKER_METHODS = ("centerline matched", "centerline default")


# ----------------------------------------------------------------------------- inputs
@dataclass
class Case:
    """One polygon to run every method on, and what its centrelines are scored against."""

    set: str
    name: str
    polygon: object
    corners: np.ndarray
    clean: object = None
    protrusions: tuple = ()
    try_default_centerline: bool = True
    info: dict = field(default_factory=dict)


def synthetic_cases(names, seeds):
    """Clean and noisy synthetic polygons, noise as in the raster quality benchmark."""
    from quality.run import synthetic_case

    cases = []
    for name in names:
        clean = make_synthetic(name, resolution=RESOLUTION, count=0)
        cases.append(Case("synthetic clean", name, clean.clean, clean.corners, clean=clean.clean))
        for seed in range(seeds):
            s = synthetic_case(name, seed, RESOLUTION)
            cases.append(
                Case(
                    "synthetic noisy",
                    f"{name}-{seed}",
                    s.noisy,
                    s.corners,
                    clean=s.clean,
                    protrusions=tuple(s.protrusions),
                    info={"protrusions": len(s.protrusions)},
                )
            )
    return cases


def lake_cases(path, limit, default_sample):
    """The lakes in local metric projections; `default_sample` of them, spread over the
    perimeters, also get ``centerline default`` (0.5 m spacing)."""
    from shapely.geometry import shape

    from medial_denoise.geo.crs import local_projection

    features = json.loads(Path(path).read_text())["features"]
    if limit is not None:
        features = features[:limit]
    cases = []
    for i, f in enumerate(features):
        lonlat = shape(f["geometry"])
        poly = local_projection(lonlat, "EPSG:4326").forward(lonlat)
        if not poly.is_valid:
            poly = shapely.make_valid(poly)
        name = f"{i}:{(f.get('properties') or {}).get('name') or ''}"
        cases.append(
            Case(
                "lakes",
                name,
                poly,
                outline_corners(poly),
                try_default_centerline=False,
                info={"vertices": int(shapely.get_num_coordinates(poly))},
            )
        )
    if cases and default_sample:
        order = np.argsort([c.polygon.length for c in cases], kind="stable")
        pick = np.unique(np.linspace(0, len(order) - 1, min(default_sample, len(order))).round())
        for j in pick.astype(int):
            cases[order[j]].try_default_centerline = True
    return cases


# ----------------------------------------------------------------------------- methods
def _scale(polygon):
    return float(np.sqrt(polygon.area))


def run_ours(polygon, *, restore):
    res = md.denoise(polygon, restore=restore)
    return res.axis_lines()


def run_pygeoops(polygon, variant):
    import pygeoops

    if variant == "default":
        return pygeoops.centerline(polygon)
    if variant == "extend":
        return pygeoops.centerline(polygon, extend=True)
    s = _scale(polygon)
    return pygeoops.centerline(
        polygon,
        densify_distance=SPACING * s,
        min_branch_length=np.sqrt(THRESHOLD) * s,
        simplifytolerance=0,
    )


def centerline_kwargs(method, polygon):
    if method == "centerline matched":
        return {"interpolation_distance": SPACING * _scale(polygon)}
    return {}


def _serve(conn):
    """Worker loop: ``(wkb, kwargs)`` in, ``(status, wkb or message, seconds)`` out."""
    from centerline.geometry import Centerline

    while True:
        msg = conn.recv()
        if msg is None:
            return
        wkb, kwargs = msg
        poly = shapely.from_wkb(wkb)
        t = time.perf_counter()
        try:
            lines = Centerline(poly, **kwargs).geometry
            conn.send(("ok", shapely.to_wkb(lines), time.perf_counter() - t))
        except Exception as exc:  # the peer's own failures are results
            conn.send(("failed", f"{type(exc).__name__}: {exc}"[:200], time.perf_counter() - t))


class Worker:
    """One process running ``centerline``; killed and replaced when a call times out."""

    def __init__(self):
        self._ctx = mp.get_context("spawn")
        self._proc = None

    def _start(self):
        self._conn, child = self._ctx.Pipe()
        self._proc = self._ctx.Process(target=_serve, args=(child,), daemon=True)
        self._proc.start()
        child.close()

    def call(self, polygon, kwargs, timeout):
        if self._proc is None or not self._proc.is_alive():
            self._start()
        self._conn.send((shapely.to_wkb(polygon), kwargs))
        if self._conn.poll(timeout):
            try:
                return self._conn.recv()
            except EOFError:  # the worker died (out of memory...)
                self.close()
                return "failed", "worker died", None
        self.close()
        return "timeout", f"did not finish in {timeout:g} s", None

    def close(self):
        if self._proc is None:
            return
        if self._proc.is_alive():
            self._proc.kill()
        self._proc.join()
        self._conn.close()
        self._proc = None


def evaluate(case, worker, timeout):
    """Every method on one case, in order; one row per method."""
    rows = []
    for method in METHODS:
        row = {"set": case.set, "case": case.name, "method": method, **case.info}
        rows.append(row)
        if method == "centerline default" and not case.try_default_centerline:
            row["status"] = "skipped"
            continue
        try:
            if method in WORKER_METHODS:
                status, out, seconds = worker.call(
                    case.polygon, centerline_kwargs(method, case.polygon), timeout
                )
                row.update(status=status, seconds=seconds)
                if status != "ok":
                    row["error"] = out
                    continue
                lines = shapely.from_wkb(out)
            else:
                t = time.perf_counter()
                if method.startswith("ours"):
                    lines = run_ours(case.polygon, restore=method == "ours")
                else:
                    lines = run_pygeoops(case.polygon, method.split()[1])
                row.update(status="ok", seconds=time.perf_counter() - t)
            sc = score_lines(
                lines,
                polygon=case.polygon,
                corners=case.corners,
                clean=case.clean if case.set != "lakes" else None,
                protrusions=case.protrusions,
            )
            row.update(asdict(sc))
        except Exception as exc:  # a crash is a result too: count it, keep going
            row.update(status="failed", error=f"{type(exc).__name__}: {exc}"[:200])
            if os.environ.get("POLYGON_PEERS_TRACEBACK"):
                traceback.print_exc()
    return rows


# ----------------------------------------------------------------------------- summary
def summarise(rows):
    """Per set and method: counts, medians and totals (see the table headers)."""
    out = {}
    for kind in dict.fromkeys(r["set"] for r in rows):
        ours_t = {
            r["case"]: r["seconds"]
            for r in rows
            if r["set"] == kind and r["method"] == "ours" and r["status"] == "ok"
        }
        for method in METHODS:
            sel = [r for r in rows if r["set"] == kind and r["method"] == method]
            tried = [r for r in sel if r["status"] != "skipped"]
            ok = [r for r in tried if r["status"] == "ok"]
            if not tried:
                continue
            corners = sum(r["corners"] for r in ok)
            s = {
                "shapes": len(tried),
                "ok": len(ok),
                "failed": sum(r["status"] == "failed" for r in tried),
                "timeouts": sum(r["status"] == "timeout" for r in tried),
            }
            if ok:

                def med(key, rs=ok):
                    vals = [r[key] for r in rs if r.get(key) is not None]
                    return float(np.median(vals)) if vals else None

                ratios = [r["seconds"] / ours_t[r["case"]] for r in ok if r["case"] in ours_t]
                s.update(
                    ends_median=med("ends"),
                    ends_mean=float(np.mean([r["ends"] for r in ok])),
                    off_corner_mean=float(np.mean([r["off_corner"] for r in ok])),
                    off_corner_median=med("off_corner"),
                    corners=corners,
                    reached_pct=100 * sum(r["corners_reached"] for r in ok) / corners
                    if corners
                    else None,
                    gap_median=med("gap_median"),
                    length_median=med("length"),
                    ms_median=1000 * med("seconds"),
                    seconds_total=float(sum(r["seconds"] for r in ok)),
                    time_ratio_median=float(np.median(ratios)) if ratios else None,
                )
                if ok[0].get("noise_ends") is not None:
                    prot = sum(r.get("protrusions", 0) for r in ok)
                    s.update(
                        noise_ends_mean=float(np.mean([r["noise_ends"] for r in ok])),
                        protrusions=prot,
                        protrusions_pct=100 * sum(r["protrusions_reached"] for r in ok) / prot
                        if prot
                        else None,
                    )
            out.setdefault(kind, {})[method] = s
    return out


def _f(v, spec):
    return "–" if v is None else format(v, spec)


def markdown(summary):
    parts = []
    for kind, methods in summary.items():
        noisy = any("noise_ends_mean" in s for s in methods.values())
        head = ["method", "shapes ok / tried", "ends (median / mean)"]
        head.append("spurious ends (off-corner, mean)" if kind == "lakes" else "off-corner ends")
        if noisy:
            head += ["noise ends (mean)", "protrusions reached %"]
        head += [
            f"corners reached % (gap <= {REACH:g} sqrt A)",
            "corner gap median / sqrt A",
            "length / sqrt A (median)",
            "time ms (median)",
            "time / ours (median)",
            "failed / did not finish",
        ]
        lines = [f"**{kind}**", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for m, s in methods.items():
            if not s["ok"]:
                cells = [m, f"0 / {s['shapes']}"] + ["–"] * (len(head) - 3)
                cells.append(f"{s['failed']} / {s['timeouts']}")
                lines.append("| " + " | ".join(cells) + " |")
                continue
            cells = [
                m,
                f"{s['ok']} / {s['shapes']}",
                f"{_f(s['ends_median'], '.0f')} / {s['ends_mean']:.1f}",
                f"{s['off_corner_mean']:.1f}",
            ]
            if noisy:
                cells += [
                    _f(s.get("noise_ends_mean"), ".1f"),
                    _f(s.get("protrusions_pct"), ".0f"),
                ]
            cells += [
                f"{_f(s['reached_pct'], '.0f')} (of {s['corners']})",
                _f(s["gap_median"], ".3f"),
                _f(s["length_median"], ".2f"),
                _f(s["ms_median"], ".1f"),
                _f(s["time_ratio_median"], ".2f"),
                f"{s['failed']} / {s['timeouts']}",
            ]
            lines.append("| " + " | ".join(cells) + " |")
        parts.append("\n".join(lines))
    return "\n\n".join(parts) + "\n"


def _versions():
    from importlib.metadata import PackageNotFoundError, version

    out = {}
    for name in ("medial-denoise", "pygeoops", "centerline", "shapely", "scipy"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = None
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a few shapes and lakes")
    ap.add_argument("--seeds", type=int, default=3, help="noise seeds per synthetic shape")
    ap.add_argument("--lakes", type=int, default=None, help="first N lakes only (default all)")
    ap.add_argument(
        "--default-sample",
        type=int,
        default=20,
        help="lakes that also get 'centerline default' (0.5 m), spread over the perimeters",
    )
    ap.add_argument("--timeout", type=float, default=20.0, help="seconds per centerline run")
    ap.add_argument("--no-lakes", action="store_true", help="synthetic shapes only")
    ap.add_argument("--json", type=Path, default=None, help="write every row and the summary")
    args = ap.parse_args(argv)
    names = SHAPE_NAMES
    if args.quick:
        names, args.seeds = ("star", "rectangle", "leaf"), 1
        args.lakes = 8 if args.lakes is None else args.lakes
        args.default_sample, args.timeout = min(args.default_sample, 2), min(args.timeout, 5.0)
    load0 = os.getloadavg()
    cases = synthetic_cases(names, args.seeds)
    if not args.no_lakes:
        if LAKES.exists():
            cases += lake_cases(LAKES, args.lakes, args.default_sample)
        else:
            print(f"lakes skipped: {LAKES} not found", file=sys.stderr)
    rows = []
    worker = Worker()
    t0 = time.perf_counter()
    try:
        for i, case in enumerate(cases):
            rows += evaluate(case, worker, args.timeout)
            if (i + 1) % 25 == 0:
                print(f"{i + 1} / {len(cases)} shapes", file=sys.stderr, flush=True)
    finally:
        worker.close()
    wall = time.perf_counter() - t0
    summary = summarise(rows)
    meta = {
        "command": "python benchmarks/polygon_peers.py" + (" --quick" if args.quick else ""),
        "load_before": load0,
        "load_after": os.getloadavg(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "versions": _versions(),
        "wall_seconds": wall,
        "tolerances": {"reach": REACH, "noise": NOISE, "simplify": SIMPLIFY},
        "timeout": args.timeout,
    }
    print(markdown(summary))
    print(
        f"{len(cases)} shapes in {wall:.0f} s; load average before {load0[0]:.2f}, "
        f"after {meta['load_after'][0]:.2f} ({meta['cpus']} cpus); {meta['versions']}"
    )
    if args.json:
        args.json.write_text(json.dumps({"meta": meta, "summary": summary, "rows": rows}))
    return summary


if __name__ == "__main__":
    main()

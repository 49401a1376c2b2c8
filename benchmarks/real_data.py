"""Run the command line over every real data set in ../shared/data and assert zero failures.

The data: the 1400 MPEG-7 CE-Shape-1 silhouettes (``mpeg7/*.gif``) and the 412 Natural Earth
1:50m lakes (``gis/ne_50m_lakes.geojson``, one result per feature). Each set is one CLI call
(``python -m medial_denoise.cli denoise ... -f mask,axis``, in a subprocess, as a user runs
it); a second pass writes every format (``-f all``) for a subset (one silhouette per class,
every tenth lake). A failure is a non-zero exit, anything on stderr, or an expected output
file that is missing, empty or unreadable. The lakes are longitude and latitude: the CLI
computes each in metres in a local projection, so their outputs must say so
(:func:`check_lonlat`: ``local_projection`` in every ``STEM.axis.json``, ``_m`` columns and
lon/lat coordinates in the collections).

Run from the repository root (about 10 minutes on a quiet 2-core machine)::

    python benchmarks/real_data.py                  # everything
    python benchmarks/real_data.py --every 10       # every tenth file and feature
    python benchmarks/real_data.py --sets lakes,lakes-all   # the lakes only

The test ``tests/test_real_data.py`` runs the same check on 20 silhouettes and 30 lakes.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import subprocess
import sys
import tempfile
import time

from medial_denoise.io import FORMATS, SUFFIXES

ROOT = pathlib.Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data"
MPEG7 = DATA / "mpeg7"
LAKES = DATA / "gis" / "ne_50m_lakes.geojson"


def mpeg7_files(every=1):
    """The MPEG-7 GIFs in name order, every `every`-th one."""
    return sorted(MPEG7.glob("*.gif"))[::every]


def lake_subset(path, indexes):
    """Write the lakes of `indexes` (feature order) to `path` as a FeatureCollection."""
    data = json.loads(LAKES.read_text(encoding="utf-8"))
    data["features"] = [data["features"][i] for i in indexes]
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


def n_lakes():
    return len(json.loads(LAKES.read_text(encoding="utf-8"))["features"])


def run_cli(inputs, out_dir, formats):
    """Run ``denoise`` on `inputs` in a subprocess; return ``(returncode, stdout, stderr, s)``."""
    cmd = [sys.executable, "-m", "medial_denoise.cli", "-q", "denoise", *map(str, inputs)]
    cmd += ["-o", str(out_dir), "-f", ",".join(formats)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    return proc.returncode, proc.stdout, proc.stderr, time.perf_counter() - t0


#: Formats written once per vector input holding several features (not per feature).
PER_INPUT = {"geojson": (".centerlines.geojson", ".shapes.geojson"), "gpkg": (".gpkg",)}


def check_outputs(out_dir, stems, formats, *, collection=None):
    """Return a list of problems: missing, empty or unreadable output files.

    With `collection` (the stem of a multi-feature vector input), the ``geojson`` and
    ``gpkg`` outputs are expected once for the whole input, as the CLI writes them.
    """
    paths = []
    for fmt in formats:
        if collection is not None and fmt in PER_INPUT:
            paths += [out_dir / f"{collection}{suffix}" for suffix in PER_INPUT[fmt]]
        else:
            paths += [out_dir / f"{stem}{SUFFIXES[fmt]}" for stem in stems]
    problems = []
    for path in paths:
        if not path.is_file() or path.stat().st_size == 0:
            problems.append(f"{path.name}: missing or empty")
        elif path.name.endswith(".json") or path.name.endswith(".geojson"):
            try:
                json.loads(path.read_text(encoding="utf-8"))
            except ValueError as exc:
                problems.append(f"{path.name}: not JSON ({exc})")
    return problems


def check_lonlat(out_dir, stems, formats, *, collection=None):
    """Return the problems of lon/lat outputs that are not in metres (see the docstring)."""
    problems = []
    if "axis" in formats:
        for stem in stems:
            path = out_dir / f"{stem}.axis.json"
            if path.is_file():
                member = json.loads(path.read_text(encoding="utf-8")).get("local_projection")
                if not member or member.get("unit") != "m":
                    problems.append(f"{path.name}: no local_projection in metres")
    if "geojson" in formats and collection is not None:
        for suffix, key in ((".centerlines.geojson", "length_m"), (".shapes.geojson", "area_m2")):
            path = out_dir / f"{collection}{suffix}"
            if not path.is_file():
                continue
            for feature in json.loads(path.read_text(encoding="utf-8"))["features"]:
                name = feature["properties"].get("feature")
                if key not in feature["properties"]:
                    problems.append(f"{path.name} [{name}]: no {key}")
                if not _in_lonlat(feature["geometry"]):
                    problems.append(f"{path.name} [{name}]: coordinates out of lon/lat range")
    return problems


def _in_lonlat(geometry):
    def walk(c):
        if c and isinstance(c[0], (int, float)):
            yield c
        else:
            for item in c:
                yield from walk(item)

    return all(abs(x) <= 180 and abs(y) <= 90 for x, y in walk(geometry["coordinates"]))


def run_set(name, inputs, stems, formats, work, *, collection=None, lonlat=False):
    """One CLI call over a data set; return a summary dict (``failures`` is a list)."""
    out_dir = work / name
    code, _, stderr, seconds = run_cli(inputs, out_dir, formats)
    failures = [line for line in stderr.splitlines() if line.strip()]
    if code != 0:
        failures.insert(0, f"exit status {code}")
    failures += check_outputs(out_dir, stems, formats, collection=collection)
    if lonlat:
        failures += check_lonlat(out_dir, stems, formats, collection=collection)
    return {
        "set": name,
        "shapes": len(stems),
        "formats": ",".join(formats),
        "seconds": seconds,
        "failures": failures,
    }


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--every", type=int, default=1, help="take every n-th file/feature")
    parser.add_argument(
        "--sets",
        default="mpeg7,lakes,mpeg7-all,lakes-all",
        help="comma list of the sets to run (default: all four)",
    )
    args = parser.parse_args(argv)
    sets = {s.strip() for s in args.sets.split(",") if s.strip()}
    if not MPEG7.is_dir() or not LAKES.is_file():
        print(f"real data not found under {DATA}", file=sys.stderr)
        return 2
    quick = ["mask", "axis"]
    everything = list(FORMATS)
    rows = []
    with tempfile.TemporaryDirectory(prefix="real-data-") as tmp:
        work = pathlib.Path(tmp)
        gifs = mpeg7_files(args.every)
        if "mpeg7" in sets:
            rows.append(run_set("mpeg7", gifs, [p.stem for p in gifs], quick, work))
        if "lakes" in sets:
            lakes = range(0, n_lakes(), args.every)
            path = lake_subset(work / "lakes.geojson", lakes)
            stems = [f"lakes.{i}" for i in range(len(lakes))]
            rows.append(
                run_set("lakes", [path], stems, quick, work, collection="lakes", lonlat=True)
            )
        # Every format on a subset: one silhouette per class (the "-1" file), every 10th lake.
        if "mpeg7-all" in sets:
            per_class = [p for p in gifs if p.stem.endswith("-1") or p.stem.endswith("-01")]
            names = [p.stem for p in per_class]
            rows.append(run_set("mpeg7-all", per_class, names, everything, work))
        if "lakes-all" in sets:
            lakes10 = range(0, n_lakes(), max(10, args.every))
            path = lake_subset(work / "lakes10.geojson", lakes10)
            stems = [f"lakes10.{i}" for i in range(len(lakes10))]
            rows.append(
                run_set(
                    "lakes-all", [path], stems, everything, work, collection="lakes10", lonlat=True
                )
            )
    print(f"{'set':10} {'shapes':>6} {'formats':28} {'seconds':>8} {'per shape':>9} failures")
    for r in rows:
        per = r["seconds"] / max(r["shapes"], 1)
        print(
            f"{r['set']:10} {r['shapes']:6} {r['formats']:28} {r['seconds']:8.1f} "
            f"{per:9.3f} {len(r['failures'])}"
        )
    failures = [f"{r['set']}: {f}" for r in rows for f in r["failures"]]
    for line in failures[:50]:
        print("  " + line)
    total = sum(r["shapes"] for r in rows)
    print(f"{total} shapes, {len(failures)} failures")
    assert not failures, f"{len(failures)} failures"
    return 0


if __name__ == "__main__":
    sys.exit(main())

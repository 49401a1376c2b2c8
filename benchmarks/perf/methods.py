"""The methods under test, one function each: ours, the floor, and the peers.

Every method takes the input (a boolean mask, or a ``(polygon, spacing)`` pair), a ``stage``
context-manager factory (``with stage('name'): ...`` times a part of the work) and its
keyword options, and returns a small dict of output sizes, a sanity check that it did the
work.

The *floor* is the least any boundary-based medial axis must do: sub-pixel contours
(``skimage.measure.find_contours``, masks only), resampling of each loop at the spacing,
one scipy Delaunay triangulation of all samples, an exact inside test of the triangle centroids
against the sampled loops (a prepared shapely MultiPolygon and ``shapely.contains_xy``) and the
circumcircles of the interior triangles. It builds no graph and prunes nothing.
"""

from __future__ import annotations

import warnings

import numpy as np

__all__ = [
    "MASK_METHODS",
    "POLYGON_METHODS",
    "METHODS",
    "circumcircles",
    "floor_loops",
    "floor_mask",
    "floor_polygon",
    "medial_axis_peer",
    "ours_geometry",
    "ours_mask",
    "ours_polygon",
    "resample_loop",
    "split_edges",
    "skeletonize_peer",
    "centerline_peer",
    "cli_mask",
    "cli_polygon",
    "outputs_mask",
]

THRESHOLD = 0.005
#: medial-denoise's default polygon sample spacing, as a fraction of sqrt(object area).
DEFAULT_SPACING_FRACTION = 0.01


def resample_loop(xy, spacing):
    """Resample a closed loop at (about) ``spacing`` by arc length.

    Parameters
    ----------
    xy : (M, 2) ndarray of float
        Loop vertices; a repeated closing vertex is allowed.
    spacing : float
        Target distance between samples.

    Returns
    -------
    (n, 2) ndarray of float
        ``n = max(3, round(length / spacing))`` samples, not closed.
    """
    xy = np.asarray(xy, dtype=float)
    if not np.array_equal(xy[0], xy[-1]):
        xy = np.vstack([xy, xy[:1]])
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
    n = max(3, round(s[-1] / spacing))
    t = np.arange(n) * (s[-1] / n)
    return np.column_stack([np.interp(t, s, xy[:, 0]), np.interp(t, s, xy[:, 1])])


def _signed_area(xy):
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * (np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _loops_geometry(loops):
    """Nest loops into a MultiPolygon: outer loops share the largest loop's orientation."""
    import shapely

    areas = np.array([_signed_area(lp) for lp in loops])
    outer_sign = np.sign(areas[np.argmax(np.abs(areas))])
    outer = np.flatnonzero(np.sign(areas) == outer_sign)
    holes = np.flatnonzero(np.sign(areas) != outer_sign)
    shells = [shapely.Polygon(loops[i]) for i in outer]
    owned = [[] for _ in outer]
    if len(holes):
        tree = shapely.STRtree(shells)
        probes = shapely.points(np.array([loops[i].mean(axis=0) for i in holes]))
        hole_ix, shell_ix = tree.query(probes, predicate="within")
        best = {}
        for h, s in zip(hole_ix.tolist(), shell_ix.tolist(), strict=True):
            if h not in best or abs(areas[outer[s]]) < abs(areas[outer[best[h]]]):
                best[h] = s
        for h, s in best.items():
            owned[s].append(loops[holes[h]])
    polys = [shapely.Polygon(loops[i], owned[k]) for k, i in enumerate(outer)]
    return shapely.MultiPolygon(polys)


def circumcircles(p):
    """Return the circumcentres ``(T, 2)`` and radii ``(T,)`` of triangles ``p`` ``(T, 3, 2)``."""
    a, b, c = p[:, 0], p[:, 1], p[:, 2]
    b = b - a
    c = c - a
    d = 2.0 * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0])
    bb = (b * b).sum(1)
    cc = (c * c).sum(1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ux = (c[:, 1] * bb - b[:, 1] * cc) / d
        uy = (b[:, 0] * cc - c[:, 0] * bb) / d
    return np.column_stack([ux, uy]) + a, np.hypot(ux, uy)


def floor_loops(loops, stage):
    """Delaunay, exact inside test and circumcircles of the samples of ``loops``."""
    import shapely
    from scipy.spatial import Delaunay

    with stage("delaunay"):
        pts = np.concatenate(loops)
        tri = Delaunay(pts).simplices
    with stage("inside"):
        geom = _loops_geometry(loops)
        shapely.prepare(geom)
        cen = pts[tri].mean(axis=1)
        inside = shapely.contains_xy(geom, cen[:, 0], cen[:, 1])
    with stage("circles"):
        centres, radii = circumcircles(pts[tri[inside]])
    return {"samples": len(pts), "loops": len(loops), "interior": int(inside.sum())}


def floor_mask(mask, stage):
    """The floor on a mask: find_contours at 0.5 (8-connected objects), 1 px resampling."""
    from skimage.measure import find_contours

    with stage("contours"):
        contours = find_contours(mask, 0.5, fully_connected="high")
        loops = [resample_loop(c[:, ::-1], 1.0) for c in contours]
    return floor_loops(loops, stage)


def split_edges(xy, spacing):
    """Keep every vertex of a closed loop and split each edge into equal parts <= ``spacing``.

    The rule medial-denoise applies to polygon rings (their vertices are corners).
    """
    xy = np.asarray(xy, dtype=float)
    if np.array_equal(xy[0], xy[-1]):
        xy = xy[:-1]
    seg = np.roll(xy, -1, axis=0) - xy
    parts = np.maximum(1, np.ceil(np.hypot(*seg.T) / spacing - 1e-9)).astype(np.int64)
    start = np.repeat(np.arange(len(xy)), parts)
    offset = np.arange(parts.sum()) - np.repeat(np.cumsum(parts) - parts, parts)
    return xy[start] + seg[start] * (offset / np.repeat(parts, parts))[:, None]


def floor_polygon(data, stage):
    """The floor on a polygon: its rings sampled as ours does with its default spacing.

    The default spacing (``sqrt(area) / 100``) is far above the vertex spacing of these
    polygons, so the samples are the polygon's own vertices.
    """
    poly, _ = data
    with stage("resample"):
        rings = [poly.exterior, *poly.interiors]
        h = DEFAULT_SPACING_FRACTION * np.sqrt(poly.area)
        loops = [split_edges(np.asarray(r.coords), h) for r in rings]
    return floor_loops(loops, stage)


def _ours_summary(res):
    return {
        "samples": len(res.samples),
        "nodes": len(res.radii),
        "kept": int(res.kept.sum()),
        "objects": res.n_objects,
    }


def ours_mask(mask, stage, **options):
    """``md.denoise(mask, threshold=0.005, **options)``, the axis and the reconstructed mask."""
    import medial_denoise as md

    with stage("denoise"):
        res = md.denoise(mask, threshold=THRESHOLD, **options)
        out = res.mask
    summary = _ours_summary(res)
    summary["mask_pixels"] = int(np.count_nonzero(out))
    summary["input_pixels"] = int(np.count_nonzero(mask))
    return summary


def ours_polygon(data, stage):
    """``md.denoise(polygon, threshold=0.005)``: the axis, pruned and restored.

    The default spacing keeps every vertex as a sample (see :func:`floor_polygon`).
    """
    import medial_denoise as md

    poly, _ = data
    with stage("denoise"):
        res = md.denoise(poly, threshold=THRESHOLD)
    return _ours_summary(res)


def ours_geometry(data, stage):
    """As :func:`ours_polygon`, then the output polygon ``res.geometry`` (timed apart)."""
    import medial_denoise as md

    poly, _ = data
    with stage("denoise"):
        res = md.denoise(poly, threshold=THRESHOLD)
    with stage("geometry"):
        g = res.geometry
    summary = _ours_summary(res)
    summary["area_ratio"] = float(g.area / poly.area)
    return summary


def medial_axis_peer(mask, stage):
    """``skimage.morphology.medial_axis(mask)``."""
    from skimage.morphology import medial_axis

    with stage("medial_axis"):
        skel = medial_axis(mask)
    return {"skeleton_pixels": int(np.count_nonzero(skel))}


def skeletonize_peer(mask, stage, *, skan=True):
    """``skimage.morphology.skeletonize(mask)``, then (``skan=True``) skan's graph on top.

    skan builds the pixel graph (``skan.Skeleton``) and its branch table (``skan.summarize``);
    each is timed as its own stage, so the skeletonize time is comparable without it.
    """
    from skimage.morphology import skeletonize

    with stage("skeletonize"):
        skel = skeletonize(mask)
    if not skan:
        return {"skeleton_pixels": int(np.count_nonzero(skel))}
    import skan as skan_

    with stage("skan"), warnings.catch_warnings():
        warnings.simplefilter("ignore")  # skan 0.13 + pandas 3 deprecation chatter
        graph = skan_.Skeleton(skel)
        table = skan_.summarize(graph, separator="_")
    return {"skeleton_pixels": int(np.count_nonzero(skel)), "branches": len(table)}


def centerline_peer(data, stage):
    """PyPI ``centerline``: Voronoi of the boundary densified at ``perimeter / n``, clipped."""
    from centerline.geometry import Centerline

    poly, spacing = data
    with stage("centerline"):
        cl = Centerline(poly, interpolation_distance=spacing)
    return {"lines": len(cl.geometry.geoms)}


def _run_cli(path, out_dir, stage, *extra):
    """``medial-denoise -q denoise PATH -o OUT_DIR [EXTRA...]`` in this process (all formats)."""
    from medial_denoise.cli import main

    args = ["-q", "denoise", str(path), "-o", str(out_dir), *extra]
    with stage("cli"):
        code = main(args, standalone_mode=False)
    if code not in (0, None):
        raise RuntimeError(f"medial-denoise exited with {code}")
    files = sorted(out_dir.iterdir())
    return {"files": len(files), "bytes": sum(f.stat().st_size for f in files)}


def cli_mask(mask, stage):
    """The command line end to end on the mask saved as ``.npy``, every output format.

    Reading the file, ``denoise`` with the CLI's defaults (threshold 0.5 %), and writing the
    mask PNG, axis JSON, GeoJSON, SVG and figure; the ``.npy`` is written outside the timing.
    """
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "blob.npy"
        np.save(src, mask)
        out = Path(tmp) / "out"
        return _run_cli(src, out, stage)


def cli_polygon(data, stage):
    """The command line end to end on the polygon saved as GeoJSON (``--planar``), all formats."""
    import tempfile
    from pathlib import Path

    import shapely

    poly, _ = data
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "star.geojson"
        src.write_text(shapely.to_geojson(poly))
        out = Path(tmp) / "out"
        # planar units, not lon/lat (a GeoJSON without crs would be computed in metres)
        return _run_cli(src, out, stage, "--planar")


def outputs_mask(mask, stage):
    """``md.denoise`` then ``write_outputs`` one format at a time, each format its own stage.

    Where the CLI's time goes beyond the library call (the CLI writes them all in one call).
    """
    import tempfile

    import medial_denoise as md
    from medial_denoise.io import DEFAULT_FORMATS, write_outputs
    from medial_denoise.io.inputs import InputShape

    with stage("denoise"):
        res = md.denoise(mask, threshold=THRESHOLD)
        _ = res.mask
    shape = InputShape(name="blob", data=mask, kind="mask")
    sizes = {}
    with tempfile.TemporaryDirectory() as tmp:
        for fmt in DEFAULT_FORMATS:
            with stage(fmt):
                (path,) = write_outputs(res, shape, tmp, formats=[fmt])
            sizes[fmt] = path.stat().st_size
    return {"bytes": sizes}


#: Methods on masks, in table order.
MASK_METHODS = {
    "floor": floor_mask,
    "ours": ours_mask,
    "medial_axis": medial_axis_peer,
    "skeletonize": skeletonize_peer,
    "cli": cli_mask,
    "outputs": outputs_mask,
}
#: Methods on polygons, in table order.
POLYGON_METHODS = {
    "floor": floor_polygon,
    "ours": ours_polygon,
    "ours+geometry": ours_geometry,
    "centerline": centerline_peer,
    "cli": cli_polygon,
}
METHODS = {("mask", k): v for k, v in MASK_METHODS.items()} | {
    ("polygon", k): v for k, v in POLYGON_METHODS.items()
}

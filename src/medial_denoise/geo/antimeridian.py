"""Longitudes across the antimeridian: make a feature continuous, and cut it again on output.

RFC 7946 cuts a geometry that crosses the antimeridian (longitude ±180°) in two, so that
neither part's longitudes jump by 360° (section 3.1.9); real files also hold rings that jump
from 179.9° to -179.9° between two vertices. Either way a lake that crosses the antimeridian
would be read as two shapes on opposite sides of the globe, or as one that goes round it.

:func:`unwrap_longitudes` makes such a feature continuous before it is projected: each ring's
longitudes are unwrapped (a step of more than 180° between two vertices is taken the short
way round), then each polygon is moved by a multiple of 360° to lie within 180° of the
feature's centre (the circular mean of its polygons' longitudes, weighted by their vertex
counts), and when anything was moved, the polygons are merged (``shapely.union_all``), so the
two halves of a lake cut at the antimeridian are one lake again. Longitudes may then lie
beyond ±180°. :func:`cut_at_antimeridian` does the reverse on output: a geometry whose
longitudes go beyond ±180° is cut at the antimeridian and its parts are moved back into
[-180°, 180°] (a ``MultiLineString`` or ``MultiPolygon``).

A feature is *continuous* when none of its rings has a step of more than 180° and all of it
lies within 180° of its centre: it is returned unchanged (the same object).
"""

from __future__ import annotations

import numpy as np

from ..errors import GeometryError

__all__ = ["cut_at_antimeridian", "unwrap_longitudes"]


def _unwrap_ring(xy):
    lon = xy[:, 0]
    steps = np.diff(lon)
    if not (np.abs(steps) > 180.0).any():
        return xy
    turns = np.concatenate([[0.0], np.cumsum(-360.0 * np.round(steps / 360.0))])
    if turns[-1] != 0.0:
        raise GeometryError(
            "a ring goes round a pole (its longitudes turn by 360 degrees); a local "
            "projection cannot hold it"
        )
    out = xy.copy()
    out[:, 0] = lon + turns
    return out


def _centre(lons, weights):
    angle = np.radians(lons)
    s, c = (weights * np.sin(angle)).sum(), (weights * np.cos(angle)).sum()
    return float(np.degrees(np.arctan2(s, c)))


def _shift(lon, centre):
    """The multiple of 360 that brings `lon` within 180 of `centre`."""
    return -360.0 * np.round((lon - centre) / 360.0)


def unwrap_longitudes(geometry):
    """Return a lon/lat Polygon or MultiPolygon made continuous across the antimeridian.

    Parameters
    ----------
    geometry : shapely.Polygon or shapely.MultiPolygon
        In degrees, x = longitude.

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon
        `geometry` itself when it is continuous; else its rings unwrapped and its polygons
        moved next to each other (longitudes may go beyond ±180) and merged.

    Examples
    --------
    >>> import shapely
    >>> halves = shapely.MultiPolygon([shapely.box(179, 0, 180, 1), shapely.box(-180, 0, -179, 1)])
    >>> unwrap_longitudes(halves).bounds
    (179.0, 0.0, 181.0, 1.0)
    >>> square = shapely.box(10, 0, 11, 1)
    >>> unwrap_longitudes(square) is square
    True
    """
    import shapely

    polygons = list(shapely.get_parts(geometry))
    moved = False
    rings_out, means, counts = [], [], []
    for poly in polygons:
        rings = [shapely.get_coordinates(r) for r in shapely.get_rings(poly)]
        fixed = [_unwrap_ring(r) for r in rings]
        moved |= any(f is not r for f, r in zip(fixed, rings, strict=True))
        outer = fixed[0]
        mean = float(outer[:-1, 0].mean()) if len(outer) > 1 else float(outer[0, 0])
        # holes next to their polygon's outer ring
        fixed = [fixed[0]] + [_moved(h, mean) for h in fixed[1:]]
        moved |= any(f is not r for f, r in zip(fixed[1:], rings[1:], strict=True))
        rings_out.append(fixed)
        means.append(mean)
        counts.append(len(outer))
    centre = _centre(np.asarray(means), np.asarray(counts, dtype=float))
    for k, fixed in enumerate(rings_out):
        d = _shift(means[k], centre)
        if d != 0.0:
            moved = True
            rings_out[k] = [r + np.array([d, 0.0]) for r in fixed]
    if not moved:
        return geometry
    out = [shapely.Polygon(r[0], r[1:]) for r in rings_out]
    merged = shapely.union_all(out) if len(out) > 1 else out[0]
    return merged


def _moved(ring, centre):
    d = _shift(float(ring[:-1, 0].mean()) if len(ring) > 1 else float(ring[0, 0]), centre)
    return ring if d == 0.0 else ring + np.array([d, 0.0])


def cut_at_antimeridian(geometry):
    """Return a lon/lat geometry cut at the antimeridian, with longitudes in [-180, 180].

    Parameters
    ----------
    geometry : shapely geometry
        A Point, LineString, Polygon or their Multi forms, x = longitude in degrees, which
        may go beyond ±180 (from :func:`unwrap_longitudes` and a local projection).

    Returns
    -------
    shapely geometry
        `geometry` itself when its longitudes are within [-180, 180]; else its parts on
        each side of the antimeridian moved back into that range, as a Multi geometry
        (a geometry wholly beyond it, or a Point, is only moved).

    Examples
    --------
    >>> import shapely
    >>> cut_at_antimeridian(shapely.LineString([(179, 0), (181, 0)])).wkt
    'MULTILINESTRING ((179 0, 180 0), (-180 0, -179 0))'
    """
    import shapely
    import shapely.affinity

    if geometry is None or geometry.is_empty:
        return geometry
    xmin, _, xmax, _ = geometry.bounds
    if xmin >= -180.0 and xmax <= 180.0:
        return geometry
    kind = geometry.geom_type
    if kind in ("Point", "MultiPoint"):
        return shapely.transform(
            geometry, lambda xy: np.column_stack([(xy[:, 0] + 180.0) % 360.0 - 180.0, xy[:, 1]])
        )
    polygonal = kind in ("Polygon", "MultiPolygon")
    first = int(np.floor((xmin + 180.0) / 360.0))
    last = int(np.ceil((xmax + 180.0) / 360.0)) - 1
    parts = []
    for k in range(first, last + 1):
        west = -180.0 + 360.0 * k
        piece = shapely.intersection(geometry, shapely.box(west, -90.0, west + 360.0, 90.0))
        piece = shapely.affinity.translate(piece, xoff=-360.0 * k)
        parts += [
            p
            for p in shapely.get_parts(piece)
            if not p.is_empty
            and (p.geom_type == "Polygon" if polygonal else p.geom_type == "LineString")
        ]
    if len(parts) == 1:  # all of it beyond the antimeridian: only moved
        return parts[0]
    if polygonal:
        return shapely.MultiPolygon(parts)
    return shapely.MultiLineString(parts)

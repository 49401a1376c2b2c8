"""The viewer's state: the shapes it serves and a cache of their unpruned axes.

A *view* is one input shape with one set of options (threshold, restoration options). The
expensive step, building the axis, runs once per input and per set of specks and pinholes
removed (which the threshold decides); a view then only prunes and restores, which are
vectorised. Axes are kept in a small least-recently-used cache.

Each axis gets an *axis id*, a short string that changes whenever the nodes change (another
input, or another set of specks removed), so that a client holding the full geometry knows
when the compact status of a view no longer matches it.
"""

from __future__ import annotations

import base64
import hashlib
import threading
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from ..options import DenoiseOptions

__all__ = ["RESTORATION_OPTIONS", "Session", "ViewOptions", "compact_document", "counts"]


#: The restoration options a view sets (keywords of ``restore_features``).
RESTORATION_OPTIONS = (
    "tolerance",
    "restoration",
    "chains",
    "follow",
    "min_gain",
    "ligature",
    "max_slope",
    "min_turn",
    "min_spread",
    "spread_at",
    "limb_length",
    "limb_ratio",
)


@dataclass(frozen=True)
class ViewOptions:
    """The options of one view (all checked by :mod:`.params`).

    Every default is :class:`~medial_denoise.DenoiseOptions`'s; the attributes mean what
    the options of :func:`medial_denoise.denoise` of the same names mean.

    Attributes
    ----------
    threshold : float, 'auto' or None
        Relative threshold (a fraction of each object's area), or None with `threshold_area`.
    threshold_area : float or None
        Absolute threshold area in input units squared.
    restore : bool
        Run feature restoration.
    tolerance : float
        Restoration tolerance.
    restoration : {'average', 'segment', 'paper'}
        Restoration rule.
    chains : {'ends', 'all', 'departure'}
        Which kept nodes chains are regrown from (and how side chains are tested).
    follow : {'smooth', 'heavy'}
        Which child a chain follows.
    min_gain : float
        Chains reaching no further than this many spacings beyond their anchor are dropped.
    ligature : float or None
        Largest slope at which a chain's circles may shrink over its first stretch.
    max_slope : float or None
        Ceiling of ``gmax + tolerance``.
    min_turn : float
        Degrees the boundary must turn along a restored chain's stretch (0: off).
    min_spread : float
        Degrees the anchor circle's spokes must spread (0: off).
    spread_at : {'links', 'head'}
        Where along a chain the spread test applies.
    limb_length : float or None
        Whole chains reaching farther than this times ``sqrt`` of the threshold area are
        restored (None: off).
    limb_ratio : float
        A limb must also reach farther than this times its anchor's radius (0: off).
    """

    threshold: float | str | None = DenoiseOptions().threshold
    threshold_area: float | None = DenoiseOptions.threshold_area
    restore: bool = DenoiseOptions.restore
    tolerance: float = DenoiseOptions.tolerance
    restoration: str = DenoiseOptions.restoration
    chains: str = DenoiseOptions.chains
    follow: str = DenoiseOptions.follow
    min_gain: float = DenoiseOptions.min_gain
    ligature: float | None = DenoiseOptions.ligature
    max_slope: float | None = DenoiseOptions.max_slope
    min_turn: float = DenoiseOptions.min_turn
    min_spread: float = DenoiseOptions.min_spread
    spread_at: str = DenoiseOptions.spread_at
    limb_length: float | None = DenoiseOptions.limb_length
    limb_ratio: float = DenoiseOptions.limb_ratio

    def restoration_kwargs(self):
        """The restoration options of this view (keywords of ``restore_features``)."""
        return {name: getattr(self, name) for name in RESTORATION_OPTIONS}

    def denoise_kwargs(self):
        """Return the keyword options of :func:`medial_denoise.denoise` for this view."""
        out = {"restore": self.restore, **self.restoration_kwargs()}
        if self.threshold_area is not None:
            out["threshold_area"] = self.threshold_area
        else:
            out["threshold"] = self.threshold
        return out


class Session:
    """The shapes a viewer serves, with their sampled boundaries and axes cached.

    Parameters
    ----------
    shapes : sequence of medial_denoise.io.InputShape
        The inputs, addressed by their index.
    cache_size : int, optional
        Number of axes kept (default 8).
    """

    def __init__(self, shapes, *, cache_size=8):
        self.shapes = tuple(shapes)
        self._cache_size = cache_size
        self._boundaries = {}
        self._axes = OrderedDict()
        self._lock = threading.Lock()

    def describe(self):
        """Return the inputs as a JSON-serialisable list of ``{index, name, kind, source}``."""
        return [
            {"index": i, "name": s.name, "kind": s.kind, "source": s.source}
            for i, s in enumerate(self.shapes)
        ]

    def _boundary(self, index):
        import medial_denoise as md

        if index not in self._boundaries:
            self._boundaries[index] = md.sample_boundary(self.shapes[index].data)
        return self._boundaries[index]

    def _axis(self, index, view):
        """The axis of input `index` after the specks and pinholes of `view` are removed."""
        import medial_denoise as md
        from medial_denoise.specks import remove_specks

        boundary = remove_specks(
            self._boundary(index), threshold=view.threshold, threshold_area=view.threshold_area
        )
        rec = boundary.removed
        key = (index, rec.specks, rec.holes.tobytes(), rec.hole_area.tobytes())
        if key in self._axes:
            self._axes.move_to_end(key)
            return self._axes[key]
        axis = md.build_axis(boundary)
        digest = hashlib.sha1(repr(key).encode(), usedforsecurity=False).hexdigest()[:12]
        self._axes[key] = (axis, digest)
        while len(self._axes) > self._cache_size:
            self._axes.popitem(last=False)
        return axis, digest

    def result(self, index, view):
        """Compute the view: the result and its axis id.

        Parameters
        ----------
        index : int
            The input's index.
        view : ViewOptions

        Returns
        -------
        result : DenoiseResult
            Equal to ``denoise(shape, **view.denoise_kwargs())``.
        axis_id : str
            Changes whenever the axis nodes do.
        """
        import medial_denoise as md

        with self._lock:
            axis, axis_id = self._axis(index, view)
        thresholds = {"threshold": view.threshold, "threshold_area": view.threshold_area}
        kept = md.prune(axis, **thresholds)
        restored = None
        if view.restore:
            restored = md.restore_features(axis, kept, **thresholds, **view.restoration_kwargs())
        result = md.DenoiseResult.from_stages(axis, kept, restored, **view.denoise_kwargs())
        return result, axis_id


def compact_document(result, axis_id):
    """The compact form of a view: statuses as base64 of uint8, counts and removals.

    Parameters
    ----------
    result : DenoiseResult
    axis_id : str

    Returns
    -------
    dict
        ``{"schema", "axis_id", "n_nodes", "status", "counts", "removed"}``; ``status``
        decodes to the ``(N,)`` uint8 codes of ``result.status`` (0 pruned, 1 kept,
        2 restored).
    """
    status = np.ascontiguousarray(result.status, dtype=np.uint8)
    return {
        "schema": "medial-denoise/viewer-status/1",
        "axis_id": axis_id,
        "n_nodes": int(status.size),
        "status": base64.b64encode(status.tobytes()).decode("ascii"),
        "counts": counts(result),
        "removed": result.removed.as_dict(),
    }


def counts(result):
    """Return ``{"kept", "restored", "pruned", "specks", "holes"}`` of a result (ints)."""
    per = np.bincount(result.status, minlength=3)
    removed = result.removed
    return {
        "pruned": int(per[0]),
        "kept": int(per[1]),
        "restored": int(per[2]),
        "specks": int(removed.specks),
        "holes": int(np.sum(removed.holes)),
    }

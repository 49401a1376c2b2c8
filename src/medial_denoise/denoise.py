"""The whole pipeline in one call: sample, build the axis, prune, restore, reconstruct."""

import numpy as np

from ._validate import check_choice, check_nonnegative, check_positive, check_thresholds
from .axis import build_axis
from .boundary import sample_boundary
from .pruning import object_thresholds, prune
from .reconstruction import reconstruct_geometry, reconstruct_mask
from .restoration import restore_features
from .result import KEPT, PRUNED, RESTORED, DenoiseOptions, DenoiseResult

__all__ = ["denoise"]


def denoise(
    shape,
    *,
    threshold=None,
    threshold_area=None,
    restore=True,
    spacing=None,
    connectivity=2,
    direction="stretch",
    gradient="segment",
    tolerance=0.2,
    circle_tolerance=None,
):
    """Denoise the medial axis and the outline of a shape (Tam & Heidrich, ECCV 2002).

    Parameters
    ----------
    shape : (H, W) array_like, shapely.Polygon, shapely.MultiPolygon or sequence of loops
        A mask (non-zero is object; several objects and holes allowed), a polygonal
        geometry, or explicit boundary loops (see :func:`sample_boundary`). Not modified.
    threshold : float, optional
        Pruning threshold as a fraction of each object's own area, in [0, 1): ``0.005``
        prunes every subtree smaller than 0.5 % of its object. ``0`` keeps the whole axis.
    threshold_area : float, optional
        Pruning threshold as an absolute area in input units squared (pixels for masks).
        Give exactly one of `threshold` and `threshold_area`.
    restore : bool, optional
        Restore sharp features after pruning (default). False gives prune-only.
    spacing : float, optional
        Boundary sample spacing; default 1 pixel for masks, ``sqrt(area) / 100`` of each
        object for geometries.
    connectivity : {1, 2}, optional
        Mask connectivity: 2 (default) joins diagonally touching pixels into one object.
    direction : {'stretch', 'segment'}, optional
        How branch angles are measured during restoration: over about one local radius of
        axis (default), or over single segments as in the paper.
    gradient : {'segment', 'stretch'}, optional
        Restoration gradients of single segments (default, as in the paper) or measured over
        about two sample spacings of axis.
    tolerance : float, optional
        Slack added to the largest gradient during restoration (default 0.2, which reaches
        corners that single-segment gradient jitter stops short of); 0 is the paper's rule.
    circle_tolerance : float, optional
        Largest distance between a circle and its polygon in ``result.geometry``; default a
        tenth of the spacing.

    Returns
    -------
    DenoiseResult

    Raises
    ------
    ThresholdError
        If neither or both thresholds are given, or one is out of range.
    EmptyInputError, InputError, InputTypeError, GeometryError
        If the input is unusable; the message names the problem.

    References
    ----------
    .. [1] R. Tam and W. Heidrich, "Feature-Preserving Medial Axis Noise Removal", ECCV 2002,
       LNCS 2351, pp. 672-686.

    Examples
    --------
    >>> import numpy as np
    >>> mask = np.zeros((60, 60), dtype=bool)
    >>> mask[10:50, 10:50] = True
    >>> mask[29:31, 50:56] = True   # a small spur of noise
    >>> res = denoise(mask, threshold=0.01)
    >>> bool(res.mask[30, 54]), bool(res.mask[30, 30])
    (False, True)
    """
    threshold, threshold_area = check_thresholds(threshold, threshold_area)
    check_choice("direction", direction, ("stretch", "segment"))
    check_choice("gradient", gradient, ("segment", "stretch"))
    check_choice("restore", restore, (True, False))
    tolerance = check_nonnegative("tolerance", tolerance)
    if circle_tolerance is not None:
        circle_tolerance = check_positive("circle_tolerance", circle_tolerance)
    options = DenoiseOptions(
        threshold=threshold,
        threshold_area=threshold_area,
        restore=bool(restore),
        spacing=None if spacing is None else check_positive("spacing", spacing),
        connectivity=connectivity,
        direction=direction,
        gradient=gradient,
        tolerance=tolerance,
        circle_tolerance=circle_tolerance,
    )
    boundary = sample_boundary(shape, spacing=spacing, connectivity=connectivity)
    axis = build_axis(boundary)
    kept = prune(axis, threshold=threshold, threshold_area=threshold_area)
    restored = np.zeros_like(kept)
    if restore:
        restored = restore_features(
            axis, kept, direction=direction, gradient=gradient, tolerance=tolerance
        )
    status = np.full(axis.n_nodes, PRUNED, dtype=np.uint8)
    status[kept] = KEPT
    status[restored] = RESTORED
    selection = status != PRUNED
    mask = None
    if boundary.kind == "mask":
        mask = reconstruct_mask(axis, selection)

    def geometry(result):
        return reconstruct_geometry(axis, selection, tolerance=circle_tolerance)

    return DenoiseResult(
        centers=axis.centers,
        radii=axis.radii,
        triangle_areas=axis.triangle_areas,
        subtree_areas=axis.subtree_areas,
        parents=axis.parents,
        objects=axis.objects,
        status=status,
        gradients=axis.gradients,
        protected=axis.protected,
        triangles=axis.triangles,
        samples=axis.samples,
        sample_objects=axis.sample_objects,
        loops=boundary.loops,
        object_areas=axis.object_areas,
        object_thresholds=object_thresholds(
            axis, threshold=threshold, threshold_area=threshold_area
        ),
        object_spacings=boundary.spacings,
        roots=axis.roots,
        unprocessed=axis.unprocessed,
        mask=mask,
        options=options,
        neighbors=axis.neighbors,
        _geometry_factory=geometry,
    )

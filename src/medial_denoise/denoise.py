"""The whole pipeline in one call: sample, build the axis, prune, restore, reconstruct."""

from .axis import build_axis
from .boundary import DEFAULT_MAX_SAMPLES, sample_boundary
from .options import DenoiseOptions
from .pruning import _object_thresholds, _prune
from .restoration import _restore
from .result import DenoiseResult
from .specks import _remove

__all__ = ["denoise"]

_D = DenoiseOptions


def denoise(
    shape,
    *,
    threshold=None,
    threshold_area=None,
    restore=_D.restore,
    spacing=_D.spacing,
    connectivity=_D.connectivity,
    direction=_D.direction,
    gradient=_D.gradient,
    tolerance=_D.tolerance,
    restoration=_D.restoration,
    chains=_D.chains,
    follow=_D.follow,
    min_gain=_D.min_gain,
    ligature=_D.ligature,
    max_slope=_D.max_slope,
    min_turn=_D.min_turn,
    min_spread=_D.min_spread,
    spread_at=_D.spread_at,
    limb_length=_D.limb_length,
    limb_ratio=_D.limb_ratio,
    circle_tolerance=_D.circle_tolerance,
    remove_specks=_D.remove_specks,
    fill_holes=_D.fill_holes,
    max_samples=DEFAULT_MAX_SAMPLES,
):
    """Denoise the medial axis and the outline of a shape (Tam & Heidrich, ECCV 2002).

    Parameters
    ----------
    shape : (H, W) array_like, shapely.Polygon, shapely.MultiPolygon or sequence of loops
        A mask (non-zero is object; several objects and holes allowed), a polygonal
        geometry, or explicit boundary loops (see :func:`sample_boundary`). Not modified.
    threshold : float or 'auto', optional
        Pruning threshold as a fraction of each object's own area, in [0, 1): ``0.005``
        (the default when neither threshold is given, as on the command line) prunes every
        subtree smaller than 0.5 % of its object. ``0`` keeps the whole axis. ``'auto'``
        chooses each object's threshold from its unpruned axis
        (:func:`~medial_denoise.auto_threshold.auto_thresholds`); the values chosen are
        ``result.object_thresholds``. Specks and pinholes are then judged at 0.5 %.
    threshold_area : float, optional
        Pruning threshold as an absolute area in input units squared (pixels for masks).
        Give at most one of `threshold` and `threshold_area`.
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
        Slack added to the largest gradient during restoration (default 0.15, which reaches
        corners that single-segment gradient jitter stops short of); 0 is the paper's rule.
    restoration : {'average', 'segment', 'paper'}, optional
        How a regrown chain is tested: on the gradient averaged from its end node, stopping
        where circles grow again (default), or segment by segment as in the paper;
        ``'paper'`` is the paper's rule exactly (segment test, ``direction='segment'``,
        ``tolerance=0``, ``chains='ends'``, ``max_slope=None``).
    chains : {'ends', 'all', 'departure'}, optional
        Regrow chains from end nodes only (as in the paper) or from every kept node with a
        pruned child; ``'departure'`` (default) does the latter but rejects a side chain
        whose first stretch fails ``gmax`` scaled by the angle at which it leaves the kept
        axis, as the paper scales ``gmax`` at branch nodes.
    follow : {'smooth', 'heavy'}, optional
        Chains follow the smoothest child (default, as in the paper) or the heaviest.
    min_gain : float, optional
        Drop restored chains whose circles reach no more than this many sample spacings
        beyond the circle of the end node they grow from: they add nothing to the shape,
        like the radial spokes restored inside round coins. 0 (default) drops none.
    ligature : float, optional
        Reject restored chains whose circles shrink, over about one radius from where they
        start, at a slope above this (1: sliding along a flat boundary, the ligature of a
        small bump; 0.71: a right-angle corner). None (default) rejects none.
    max_slope : float, optional
        Ceiling of ``gmax + tolerance`` when testing a regrown chain: a circle that shrinks
        faster than this from the chain's start lies, scaled by ``1 / max_slope``, inside the
        scaled start circle, and is not restored whatever ``gmax`` (the scale axis's test).
        Default 0.9 (corners up to about 128 degrees pass); None: no ceiling.
    min_turn : float, optional
        Degrees. Restore a chain only when the boundary stretch its pruned subtree stands
        for turns the boundary by at least this much, from the tangent before the stretch to
        the tangent after it (a corner or a limb's tip turns it; a noise excursion from a
        smooth side does not). 0 (default) tests nothing.
    min_spread : float, optional
        Degrees. Restore a chain only when the spokes from the centre of the circle it grows
        from to the two boundary samples its pruned subtree hangs from spread by at least
        this much (a circle inscribed in a corner of angle ``alpha`` spreads by about
        ``180 - alpha``; one over a bump on a side, by about the bump's width over the
        radius). Default 50; 0 tests nothing.
    spread_at : {'links', 'head'}, optional
        Where along a chain the `min_spread` test applies: at every link (default), so a
        chain stops before a node whose chord spreads too little seen from the circle before
        it (a rounded end is regrown, a bump on it is not), or at its first link only.
    limb_length : float, optional
        Restore whole every pruned branch that, followed to where its circles grow again,
        reaches farther beyond the kept circle it hangs from than this times the square
        root of the object's threshold area, whatever the other tests say: it is smaller
        than the threshold but longer than it is wide, a limb (an antler's prong, a toe, a
        thin tip) and not a bump. Default 1.0; None restores no branch this way.
    limb_ratio : float, optional
        A limb must also reach farther than this times the radius of the kept circle it
        hangs from (default 0.5): below the noise's scale the threshold sets too short a
        length, and a spike of noise off a wide body is short beside the body's circle.
        0: no such floor.
    circle_tolerance : float, optional
        Largest distance between a circle and its polygon in ``result.geometry``; default a
        tenth of the spacing.
    remove_specks : bool, optional
        Drop objects below the threshold as noise (default): with a relative threshold,
        objects smaller than `threshold` times the largest object's area. Pruning alone
        keeps every object's root circle.
    fill_holes : bool, optional
        Fill holes below the threshold (default): smaller than `threshold` times the area of
        the object around them. Pruning alone never removes a hole.
    max_samples : int, optional
        Geometries: refuse (``SampleLimitError``) an input that needs more boundary samples
        than this (default 2 million, about 2 GB); see :func:`sample_boundary`. A limit, not
        an option of the result: it is not recorded in ``result.options``.

    Returns
    -------
    DenoiseResult

    Raises
    ------
    ThresholdError
        If both thresholds are given, or one is out of range.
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
    >>> mask[12:50, 10:50] = True
    >>> mask[29:31, 50:53] = True   # a small bump of noise, 3 px out
    >>> mask[4:12, 20:22] = True    # a thin limb, 8 px out
    >>> res = denoise(mask, threshold=0.02)  # sqrt(threshold area) = 5.6 px
    >>> bool(res.mask[30, 51]), bool(res.mask[5, 21]), bool(res.mask[30, 30])
    (False, True, True)
    """
    options = DenoiseOptions(
        threshold=threshold,
        threshold_area=threshold_area,
        restore=restore,
        spacing=spacing,
        connectivity=connectivity,
        direction=direction,
        gradient=gradient,
        tolerance=tolerance,
        restoration=restoration,
        chains=chains,
        follow=follow,
        min_gain=min_gain,
        ligature=ligature,
        max_slope=max_slope,
        min_turn=min_turn,
        min_spread=min_spread,
        spread_at=spread_at,
        limb_length=limb_length,
        limb_ratio=limb_ratio,
        circle_tolerance=circle_tolerance,
        remove_specks=remove_specks,
        fill_holes=fill_holes,
    )
    boundary = sample_boundary(
        shape, spacing=options.spacing, connectivity=connectivity, max_samples=max_samples
    )
    if options.remove_specks or options.fill_holes:
        boundary = _remove(
            boundary,
            options.threshold,
            options.threshold_area,
            options.remove_specks,
            options.fill_holes,
        )
    axis = build_axis(boundary)
    thresholds = _object_thresholds(axis, options.threshold, options.threshold_area)
    kept = _prune(axis, thresholds)
    restored = None
    if options.restore:
        restored = _restore(axis, kept, options, thresholds)
    return DenoiseResult.from_stages(axis, kept, restored, options)

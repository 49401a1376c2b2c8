"""The options of :func:`medial_denoise.denoise`: their defaults and their checks, in one place.

:class:`DenoiseOptions` is the single source of the defaults: the pipeline functions, the
result and the command line read them from here. Constructing one checks every value once;
the stages called inside :func:`~medial_denoise.denoise` then trust them.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from types import MappingProxyType

from ._validate import check_choice, check_nonnegative, check_positive, check_thresholds

__all__ = [
    "CHAINS",
    "CONNECTIVITIES",
    "DEFAULT_THRESHOLD",
    "DIRECTIONS",
    "FOLLOWS",
    "GRADIENTS",
    "PAPER_RULE",
    "RESTORATIONS",
    "SPREAD_AT",
    "DenoiseOptions",
]

#: Default pruning threshold: a fraction of each object's area (0.5 %).
DEFAULT_THRESHOLD = 0.005

#: What ``restoration='paper'`` stands for: the paper's exact rule (read-only).
PAPER_RULE = MappingProxyType(
    {
        "restoration": "segment",
        "direction": "segment",
        "tolerance": 0.0,
        "chains": "ends",
        "max_slope": None,
        "min_spread": 0.0,
        "limb_length": None,
    }
)
#: Mask connectivities: 1 joins edge neighbours only, 2 diagonal neighbours too.
CONNECTIVITIES = (1, 2)
#: How branch angles are measured during restoration.
DIRECTIONS = ("stretch", "segment")
#: How restoration gradients are measured.
GRADIENTS = ("segment", "stretch")
#: How a candidate chain is tested during restoration ('paper' fixes the paper's settings).
RESTORATIONS = ("average", "segment", "paper")
#: Which kept nodes chains are regrown from.
CHAINS = ("ends", "all", "departure")
#: Which child a chain follows.
FOLLOWS = ("smooth", "heavy")
#: Where along a chain the spoke-spread test applies.
SPREAD_AT = ("links", "head")


@dataclass(frozen=True)
class DenoiseOptions:
    """The options a result is computed with (see :func:`medial_denoise.denoise`).

    Every value is checked when the options are made; a bad one raises an
    :class:`~medial_denoise.InputError` (a :class:`~medial_denoise.ThresholdError` for the
    thresholds) that names it.

    Attributes
    ----------
    threshold : float, 'auto' or None
        Pruning threshold as a fraction of each object's area, in [0, 1), or ``'auto'``
        (chosen per object from its axis, :mod:`medial_denoise.auto_threshold`). When
        neither threshold is given it is ``DEFAULT_THRESHOLD`` (0.005, i.e. 0.5 %).
    threshold_area : float or None
        Pruning threshold as an absolute area in input units squared, >= 0.
        Exactly one of `threshold` and `threshold_area` is set.
    restore : bool
        Whether feature restoration runs after pruning.
    spacing : float or None
        Boundary sample spacing asked for; None means the default (1 pixel for masks,
        ``sqrt(area) / 100`` of each object for geometries).
    connectivity : {1, 2}
        Mask connectivity of the objects (1: edge contacts only, 2: diagonal contacts too).
    direction : {'stretch', 'segment'}
        How branch angles are measured during restoration.
    gradient : {'segment', 'stretch'}
        How restoration gradients are measured: single segments or over a stretch.
    tolerance : float
        Slack added to the largest gradient during restoration (default 0.15; 0 is the
        paper's rule).
    restoration : {'average', 'segment', 'paper'}
        How a chain is tested: the gradient averaged from its anchor, with growing radii
        rejected (default), or each segment on its own as in the paper. ``'paper'`` is the
        paper's rule exactly: it stands for ``restoration='segment'``,
        ``direction='segment'``, ``tolerance=0``, ``chains='ends'``, ``max_slope=None``,
        ``min_spread=0``, ``limb_length=None`` (whatever they were given as), and is
        recorded as those.
    chains : {'ends', 'all', 'departure'}
        Regrow chains from the end nodes of the pruned axis only (the paper), or from every
        kept node with a pruned child (side branches and second corners too);
        ``'departure'`` (default) is ``'all'`` with each side chain (from a node that has
        kept children) rejected unless the slope of its first stretch passes ``gmax`` scaled
        by the angle at which it leaves the kept axis, as the paper scales it at branch
        nodes.
    ligature : float or None
        Reject every chain whose circles, over its first stretch (about one radius of its
        anchor), shrink at a slope ``|dr/ds|`` above this: 1 is circles sliding along a
        flat boundary (a small excursion from it), 0.71 a right-angle corner. None
        (default) tests no chain this way.
    max_slope : float or None
        Ceiling of a regrown chain's limit ``gmax + tolerance``: a node whose circles
        shrink, on average from where the chain starts, faster than this fails whatever
        ``gmax`` (its circle, scaled by ``1 / max_slope`` about its centre, lies inside the
        scaled start circle: the scale axis's test). 0.71 is a right-angle corner; the
        default 0.9 passes corners up to about 128 degrees. None: no ceiling.
    follow : {'smooth', 'heavy'}
        The child a chain follows: the smoothest (default, the paper) or the heaviest.
    min_gain : float
        A restored chain none of whose circles reaches more than `min_gain` sample spacings
        beyond its anchor's circle adds nothing to the shape (a spoke of a disc) and is
        dropped; 0 (default) keeps every chain that passes the test.
    min_turn : float
        Degrees: a chain is restored only when the boundary stretch its pruned subtree stands
        for turns the boundary by at least `min_turn` (:mod:`medial_denoise._excursion`);
        0 (default) tests nothing.
    min_spread : float
        Degrees: a chain is restored only when the spokes from its anchor's centre to the
        ends of the chord its pruned subtree hangs from spread by at least `min_spread`
        (the anchor circle's turn between its touch points: large in a corner or a tip,
        small under a bump on a side); default 50, 0 tests nothing.
    spread_at : {'links', 'head'}
        Where the `min_spread` test applies: at every link of a chain (default: the chain
        stops before the first node whose chord, seen from its parent's centre, spreads by
        less than `min_spread`, so a rounded end is regrown but not a bump on it), or at the
        chain's first link only (``'head'``, the rule of 2026-12-14: the whole chain is
        kept or dropped).
    limb_length : float or None
        A pruned branch whose whole chain (followed to where its circles grow again, the
        other tests aside) reaches farther beyond its anchor's circle than `limb_length`
        times the square root of the object's threshold area is a limb (a prong, a toe, a
        thin tip): it is smaller than the threshold but longer than it is wide, and is
        restored whole (default 1.0). None restores no chain this way.
    limb_ratio : float
        A limb must also reach farther beyond its anchor's circle than `limb_ratio` times
        the anchor's radius (default 0.5): at a threshold below the noise's scale the
        threshold area's square root is shorter than the noise's spikes, but a spike off a
        wide body stays short beside the body's circle. 0: no such floor.
    circle_tolerance : float or None
        Largest distance between a circle and its polygon in the output geometry; None means
        ``spacing / 10``.
    remove_specks : bool
        Drop objects smaller than the threshold (relative: of the largest object) as noise;
        with ``threshold='auto'``, smaller than ``DEFAULT_THRESHOLD`` of the largest object.
    fill_holes : bool
        Fill holes smaller than the threshold (relative: of the object around them; with
        ``'auto'``, ``DEFAULT_THRESHOLD`` of it).

    Examples
    --------
    >>> DenoiseOptions().threshold
    0.005
    >>> DenoiseOptions(threshold_area=25).threshold is None
    True
    """

    threshold: float | None = None
    threshold_area: float | None = None
    restore: bool = True
    spacing: float | None = None
    connectivity: int = 2
    direction: str = "stretch"
    gradient: str = "segment"
    tolerance: float = 0.15
    restoration: str = "average"
    chains: str = "departure"
    follow: str = "smooth"
    min_gain: float = 0.0
    ligature: float | None = None
    max_slope: float | None = 0.9
    min_turn: float = 0.0
    min_spread: float = 50.0
    spread_at: str = "links"
    limb_length: float | None = 1.0
    limb_ratio: float = 0.5
    circle_tolerance: float | None = None
    remove_specks: bool = True
    fill_holes: bool = True

    def __post_init__(self):
        threshold, threshold_area = self.threshold, self.threshold_area
        if threshold is None and threshold_area is None:
            threshold = DEFAULT_THRESHOLD
        threshold, threshold_area = check_thresholds(threshold, threshold_area)
        for name, choices in (
            ("restore", (True, False)),
            ("remove_specks", (True, False)),
            ("fill_holes", (True, False)),
            ("connectivity", CONNECTIVITIES),
            ("direction", DIRECTIONS),
            ("gradient", GRADIENTS),
            ("restoration", RESTORATIONS),
            ("chains", CHAINS),
            ("follow", FOLLOWS),
            ("spread_at", SPREAD_AT),
        ):  # recorded as the choice itself: np.int64(2) as 2
            object.__setattr__(self, name, check_choice(name, getattr(self, name), choices))
        tolerance = check_nonnegative("tolerance", self.tolerance)
        if self.restoration == "paper":  # the paper's rule, whatever the options say
            for name, value in PAPER_RULE.items():
                object.__setattr__(self, name, value)
            tolerance = PAPER_RULE["tolerance"]
        checked = {
            "threshold": threshold,
            "threshold_area": threshold_area,
            "tolerance": tolerance,
            "min_gain": check_nonnegative("min_gain", self.min_gain),
            "min_turn": check_nonnegative("min_turn", self.min_turn),
            "min_spread": check_nonnegative("min_spread", self.min_spread),
            "limb_ratio": check_nonnegative("limb_ratio", self.limb_ratio),
        }
        for name in ("spacing", "circle_tolerance", "ligature", "max_slope", "limb_length"):
            value = getattr(self, name)
            checked[name] = None if value is None else check_positive(name, value)
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    def as_dict(self):
        """Return the options as a plain JSON-serialisable dict."""
        return dataclasses.asdict(self)

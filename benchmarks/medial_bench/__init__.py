"""Benchmark and test support for medial-denoise: ground truth, metrics and skeleton peers.

Not part of the installed package. Tests find it through pytest's ``pythonpath`` option
(``benchmarks`` is on it); the benchmark scripts put ``benchmarks`` on ``sys.path`` themselves
(see the README, "Benchmarks").

:mod:`~medial_bench.ground_truth` turns a real silhouette into a noisy shape with its truth
(outline, corners), :mod:`~medial_bench.metrics` compares a reconstruction with the clean
shape of a :class:`~medial_denoise.synthetic.SyntheticShape`, :mod:`~medial_bench.baselines`
holds the scikit-image/skan skeleton peers used by the quality benchmark (skan and
scikit-image are imported only when a baseline runs), :mod:`~medial_bench.lines` scores
centrelines given as lines (ends, corners their discs reach, noise they feed) for the polygon
peers benchmark, and :mod:`~medial_bench.data` finds and reads the real data sets beside the
repository.
"""

from .baselines import (
    BaselineResult,
    length_for_threshold,
    prune_skeleton,
    reconstruct_from_skeleton,
    skeleton_baseline,
    skeleton_ends,
    skeletonize_mask,
)
from .ground_truth import detect_corners, mask_to_polygon, synthetic_from_mask
from .metrics import (
    EndBranchErrors,
    Scores,
    axis_ends,
    end_branch_errors,
    growing_chains,
    hausdorff,
    iou,
    longest_reach,
    noise_remaining,
    protrusions_remaining,
    score,
    symmetric_difference_area,
    tip_reach,
)

__all__ = [
    "BaselineResult",
    "EndBranchErrors",
    "Scores",
    "axis_ends",
    "detect_corners",
    "end_branch_errors",
    "growing_chains",
    "longest_reach",
    "hausdorff",
    "iou",
    "length_for_threshold",
    "mask_to_polygon",
    "noise_remaining",
    "protrusions_remaining",
    "prune_skeleton",
    "reconstruct_from_skeleton",
    "score",
    "skeleton_baseline",
    "skeleton_ends",
    "skeletonize_mask",
    "symmetric_difference_area",
    "synthetic_from_mask",
    "tip_reach",
]

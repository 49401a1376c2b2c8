"""Measuring denoising quality: metrics against ground truth, and skeleton baselines.

:mod:`~medial_denoise.evaluation.metrics` compares a reconstruction with the clean shape of a
:class:`~medial_denoise.synthetic.SyntheticShape`; :mod:`~medial_denoise.evaluation.baselines`
holds the scikit-image/skan skeleton peers used by the quality benchmark (skan and
scikit-image are imported only when a baseline runs).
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
from .metrics import (
    EndBranchErrors,
    Scores,
    axis_ends,
    end_branch_errors,
    hausdorff,
    iou,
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
    "end_branch_errors",
    "hausdorff",
    "iou",
    "length_for_threshold",
    "noise_remaining",
    "protrusions_remaining",
    "prune_skeleton",
    "reconstruct_from_skeleton",
    "score",
    "skeleton_baseline",
    "skeleton_ends",
    "skeletonize_mask",
    "symmetric_difference_area",
    "tip_reach",
]

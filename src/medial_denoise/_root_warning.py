"""The warning for objects a threshold pruned down to their root circle.

Shared by the ``denoise`` command and ``batch``'s tasks (which run in worker processes): an
object whose axis keeps only its root is reconstructed as one disc, and a threshold too large
for the object would otherwise do that without a word.
"""

import numpy as np

__all__ = ["root_only_warning"]

#: An object pruned down to its root is worth a warning when the root's disc covers less than
#: this share of the object's area (an input that is a disc itself stays quiet).
_DISC_SHARE = 0.9


def root_only_warning(result):
    """The message for objects the threshold reduced to their root circle, or None."""
    summary = result.object_summary()
    shrunk = [
        s
        for s in summary
        if s["nodes"] > 1
        and s["kept"] == 1
        and s["root"] >= 0
        and np.pi * float(result.radii[s["root"]]) ** 2 < _DISC_SHARE * s["area"]
    ]
    if not shrunk:
        return None
    if len(summary) == 1:
        what = "the object is reduced to its root circle (a disc)"
    else:
        what = f"{len(shrunk)} of {len(summary)} objects are reduced to their root circle (a disc)"
    return (
        f"{what} by the threshold (area {shrunk[0]['threshold_area']:g}); "
        "use a smaller --threshold to keep the shape"
    )

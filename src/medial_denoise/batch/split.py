"""Denoise one large mask by groups of objects on several workers (placeholder)."""

__all__ = ["denoise_split", "merge_results", "split_by_object"]


def split_by_object(*args, **kwargs):  # pragma: no cover - filled in below
    """Not yet."""
    raise NotImplementedError


denoise_split = merge_results = split_by_object

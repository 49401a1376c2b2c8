"""Run :func:`medial_denoise.denoise` on many inputs: in process, on local workers or on Dask.

A *task* (:class:`Task`) is one shape to denoise: an image or array file, a WKT file, or one
feature of a vector file. :func:`collect_tasks` expands files, folders and globs into tasks;
:func:`run_task` denoises one task and writes its outputs (the worker side);
:func:`execute` runs a function over tasks in process, in a local process pool or on a Dask
cluster; :class:`Manifest` is the record ``OUT/manifest.csv`` that lets a rerun skip what is
done. :func:`split_by_object` and :func:`denoise_split` denoise one large mask by groups of
objects on several workers.
"""

from .executors import execute
from .manifest import MANIFEST_NAME, Manifest, ManifestRow
from .split import denoise_split, merge_axes, split_by_object
from .tasks import BatchOptions, Task, collect_tasks, expand_inputs, run_task

__all__ = [
    "MANIFEST_NAME",
    "BatchOptions",
    "Manifest",
    "ManifestRow",
    "Task",
    "collect_tasks",
    "denoise_split",
    "execute",
    "expand_inputs",
    "merge_axes",
    "run_task",
    "split_by_object",
]

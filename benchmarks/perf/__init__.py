"""Performance benchmark of medial-denoise against the Delaunay floor and raster peers.

Run ``python benchmarks/perf/run.py --quick`` (under 2 minutes) or ``--full`` (under about
20 minutes) from the repository root; see ``benchmarks/perf/README.md``.

Modules: :mod:`perf.inputs` (seeded noisy masks and polygons), :mod:`perf.methods` (ours, the
floor and the peers, one function each), :mod:`perf.measure` (timing and peak memory in a fresh
subprocess per case), :mod:`perf.child` (that subprocess), :mod:`perf.report` (tables and the
``BENCHMARKS.md`` section) and :mod:`perf.run` (the command line).
"""

__all__ = []

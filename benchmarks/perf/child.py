"""One measurement in a fresh process: ``python -m perf.child '<json spec>'``.

The spec names the method and the input (see :func:`perf.measure.spec`). The child imports
the method's modules and warms it up on a tiny input of the same kind (numba compilation,
lazy imports), builds the input, then runs the method up to ``repeats`` times while the runs
fit in ``budget`` seconds. A run's time is the sum of its timed stages (the small output
summary each method returns is not counted).

Memory: before each run the child resets the process's peak resident set size (writing ``5``
to ``/proc/self/clear_refs``) and records the resident size ``VmRSS``; after the run it reads
the peak ``VmHWM``. The peak memory of a run is ``VmHWM - VmRSS``: the physical memory the
method needed on top of its input and the interpreter. Where the peak cannot be reset, the
child falls back to ``ru_maxrss`` (``memory_method='ru_maxrss'``), an upper bound that also
includes the input's construction.

Protocol on stdout, one line each: ``READY``, ``RUN <seconds>`` after each run, then
``RESULT <json>``.
"""

from __future__ import annotations

import contextlib
import gc
import json
import resource
import sys
import time

__all__ = ["build_input", "main", "measure", "peak_reset", "read_status"]


def read_status(field):
    """Return a ``/proc/self/status`` field (``VmRSS``, ``VmHWM``) in bytes, or None."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith(field + ":"):
                    return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def peak_reset():
    """Reset the peak resident set size; return False where the kernel does not allow it."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
    except OSError:
        return False
    return read_status("VmHWM") is not None


def build_input(inp):
    """Build the input described by ``inp`` (a dict from :func:`perf.measure.spec`)."""
    from perf.inputs import make_mask, noisy_polygon

    if inp["kind"] == "mask":
        return make_mask(inp["size"], inp["variant"], rng=inp["seed"])
    return noisy_polygon(inp["n"], rng=inp["seed"])


def _tiny(inp):
    if inp["kind"] == "mask":
        return {"kind": "mask", "size": 96, "variant": inp["variant"], "seed": 7}
    return {"kind": "polygon", "n": 500, "seed": 7}


def measure(spec, *, emit=print):
    """Warm up, build the input and time the runs of ``spec`` in this process.

    Parameters
    ----------
    spec : dict
        From :func:`perf.measure.spec`.
    emit : callable, optional
        Called with each protocol line (``READY``, ``RUN <seconds>``).

    Returns
    -------
    dict
        ``times`` (wall seconds), ``cpu_times`` (process CPU seconds), ``stages`` (wall
        seconds by stage, per run), ``stage_cpu`` (CPU seconds by stage, per run),
        ``peak_bytes``, ``baseline_rss``, ``memory_method``, ``output``.
    """
    from perf.methods import METHODS

    inp = spec["input"]
    method = METHODS[(inp["kind"], spec["method"])]
    options = spec.get("options", {})

    def fn(data, timer):
        return method(data, timer, **options)

    fn(build_input(_tiny(inp)), _Stage())  # warm-up: imports and JIT compilation
    data = build_input(inp)
    gc.collect()
    resettable = peak_reset()
    emit("READY")
    runs, cpu, peaks, stage_runs, stage_cpu = [], [], [], [], []
    while True:
        timer = _Stage()
        gc.collect()
        if resettable:
            peak_reset()
        rss0 = read_status("VmRSS") or 0
        c0 = time.process_time()
        out = fn(data, timer)
        cpu.append(time.process_time() - c0)  # all threads of the process, summary included
        dt = sum(timer.times.values())  # the timed stages, not the output summary
        if resettable:
            peaks.append((read_status("VmHWM") or 0) - rss0)
        else:
            peaks.append(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 - rss0)
        runs.append(dt)
        stage_runs.append(timer.times)
        stage_cpu.append(timer.cpu)
        emit(f"RUN {dt:.6f}")
        if len(runs) >= spec["repeats"] or sum(runs) + max(runs) > spec["budget"]:
            break
    return {
        "times": runs,
        "cpu_times": cpu,
        "stages": stage_runs,
        "stage_cpu": stage_cpu,
        "peak_bytes": max(peaks),
        "baseline_rss": rss0,
        "memory_method": "VmHWM" if resettable else "ru_maxrss",
        "output": out,
    }


def main(argv=None):
    """Run the measurement described by the JSON spec in ``argv[0]``; print the protocol."""
    spec = json.loads((argv or sys.argv[1:])[0])
    result = measure(spec, emit=lambda line: print(line, flush=True))
    print("RESULT " + json.dumps(result), flush=True)


class _Stage:
    """Callable ``stage(name)`` context manager that adds each stage's seconds to ``times``."""

    def __init__(self):
        self.times = {}
        self.cpu = {}  # process CPU seconds of each stage (all threads)

    @contextlib.contextmanager
    def __call__(self, name):
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            yield
        finally:
            self.times[name] = self.times.get(name, 0.0) + time.perf_counter() - t0
            self.cpu[name] = self.cpu.get(name, 0.0) + time.process_time() - c0


if __name__ == "__main__":
    main()

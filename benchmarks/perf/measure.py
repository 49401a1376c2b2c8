"""Run one measurement in a fresh subprocess, with a time limit and a memory limit.

The parent starts ``python -m perf.child`` (see :mod:`perf.child` for what is measured and
how), waits for ``READY`` (warm-up and input construction are not limited), and then kills the
child if a run takes longer than ``time_limit`` seconds or its resident set size, polled every
50 ms from ``/proc/<pid>/status``, exceeds ``mem_limit`` bytes. The outcome is a plain dict:
``status`` is ``'ok'``, ``'timeout'``, ``'memory'`` or ``'error'``.
"""

from __future__ import annotations

import json
import os
import queue
import subprocess
import sys
import threading
import time
from pathlib import Path
from statistics import median

__all__ = [
    "BENCH_DIR",
    "SRC",
    "child_env",
    "mask_input",
    "polygon_input",
    "run_case",
    "run_inline",
    "spec",
]

#: The ``benchmarks`` folder, put on the child's ``PYTHONPATH`` so that ``perf`` imports.
BENCH_DIR = Path(__file__).resolve().parent.parent
#: The repository's ``src`` folder.
SRC = BENCH_DIR.parent / "src"


def mask_input(size, variant, *, seed=0):
    """Describe a mask input (see :func:`perf.inputs.blob_mask`)."""
    return {"kind": "mask", "size": int(size), "variant": variant, "seed": int(seed)}


def polygon_input(n, *, seed=0):
    """Describe a polygon input (see :func:`perf.inputs.noisy_polygon`)."""
    return {"kind": "polygon", "n": int(n), "seed": int(seed)}


def spec(method, inp, *, repeats=3, budget=30.0, options=None):
    """Return the JSON-able spec of one measurement: at most ``repeats`` runs in ``budget`` s.

    ``options`` are keyword arguments passed to the method (see :mod:`perf.methods`).
    """
    return {
        "method": method,
        "input": inp,
        "repeats": int(repeats),
        "budget": float(budget),
        "options": dict(options or {}),
    }


def child_env():
    """Return the environment for a child: ``benchmarks`` and the repo's ``src`` importable.

    The repository's ``src`` comes first, so the benchmark measures the working tree even
    where an older medial-denoise is installed.
    """
    env = dict(os.environ)
    paths = [str(BENCH_DIR), str(SRC)] if SRC.is_dir() else [str(BENCH_DIR)]
    env["PYTHONPATH"] = os.pathsep.join([*paths, env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


def _rss(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def _reader(stream, q):
    for line in stream:
        q.put(line)
    q.put(None)


def run_case(sp, *, time_limit=60.0, mem_limit=8 << 30, setup_limit=300.0):
    """Run the measurement ``sp`` in a fresh child process and return its outcome.

    Parameters
    ----------
    sp : dict
        From :func:`spec`.
    time_limit : float, optional
        Seconds allowed for one run (warm-up and input construction are not counted).
    mem_limit : int, optional
        Resident set size (bytes) at which the child is killed.
    setup_limit : float, optional
        Seconds allowed for imports, warm-up and input construction.

    Returns
    -------
    dict
        ``method``, ``input``, ``status`` and, when ``'ok'``, ``median`` (seconds), ``times``,
        ``stages`` (per run), ``peak_bytes``, ``memory_method`` and ``output``; otherwise
        ``detail`` says what limit was hit.
    """
    env = child_env()
    proc = subprocess.Popen(
        [sys.executable, "-m", "perf.child", json.dumps(sp)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    q = queue.Queue()
    err = []
    readers = [
        threading.Thread(target=_reader, args=(proc.stdout, q), daemon=True),
        threading.Thread(target=lambda: err.extend(proc.stderr), daemon=True),
    ]
    for t in readers:
        t.start()
    outcome = {"method": sp["method"], "input": sp["input"], "status": "error"}
    start = time.monotonic()
    deadline = start + setup_limit
    ready = False
    run_start = start
    max_rss = 0
    result = None
    try:
        while True:
            try:
                line = q.get(timeout=0.05)
            except queue.Empty:
                line = ""
            if line is None:
                break
            if line.startswith(("READY", "RUN ")):
                ready = True
                run_start = time.monotonic()
                deadline = run_start + time_limit
            elif line.startswith("RESULT "):
                result = json.loads(line[7:])
            rss = _rss(proc.pid) or 0
            max_rss = max(max_rss, rss)
            if ready and rss > mem_limit:
                outcome.update(
                    status="memory",
                    limit_bytes=mem_limit,
                    detail=f"resident memory over {mem_limit / 2**30:.1f} GiB after "
                    f"{time.monotonic() - run_start:.0f} s of a run",
                )
                break
            if time.monotonic() > deadline:
                outcome.update(
                    status="timeout",
                    limit_s=time_limit if ready else setup_limit,
                    detail=f"no result within {time_limit if ready else setup_limit:.0f} s",
                )
                break
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.wait()
        for t in readers:
            t.join(timeout=10)
        proc.stdout.close()
        proc.stderr.close()
    outcome["max_rss_polled"] = max_rss
    if result is not None and outcome["status"] == "error":
        outcome.update(result, status="ok", median=median(result["times"]))
    elif outcome["status"] == "error":
        tail = "".join(err).strip().splitlines()[-3:]
        outcome["detail"] = " | ".join(tail) or f"exit code {proc.returncode}"
    return outcome


def run_inline(sp, *, time_limit=None, mem_limit=None):
    """Run the measurement ``sp`` in this process (no limits, memory not isolated).

    For tests and debugging only: the figures of the benchmark come from :func:`run_case`.
    Takes and ignores the limits so that it can stand in for :func:`run_case`.
    """
    from perf.child import measure

    del time_limit, mem_limit
    outcome = {"method": sp["method"], "input": sp["input"]}
    try:
        result = measure(sp, emit=lambda line: None)
    except Exception as exc:  # reported like a failed child
        return outcome | {"status": "error", "detail": f"{type(exc).__name__}: {exc}"}
    return outcome | result | {"status": "ok", "median": median(result["times"])}

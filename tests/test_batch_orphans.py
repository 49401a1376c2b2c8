"""Worker processes do not outlive a batch killed with ``kill -9`` (or by the OOM killer).

A killed parent cannot shut its pool down, and each ``ProcessPoolExecutor`` worker holds both
ends of its own task queue, so it never sees the end of it: without a watch on the parent the
workers finish the tasks they were sent (writing files no manifest row records) and then wait
forever, and the forkserver with them.
"""

import os
import signal
import subprocess
import sys
import time

import pytest

pytestmark = pytest.mark.skipif(not os.path.isdir("/proc"), reason="needs /proc (Linux)")

SCRIPTS = {
    "execute": (
        "import time\n"
        "from medial_denoise.batch import execute\n"
        "for _ in execute(time.sleep, [60, 60, 60, 60], jobs=2): pass\n"
    ),
    "workers": (
        "import time\n"
        "from medial_denoise.batch.executors import workers\n"
        "with workers(jobs=2) as run: run(time.sleep, [60, 60])\n"
    ),
}


def _processes():
    """``{pid: (parent pid, state)}`` of every process in /proc."""
    table = {}
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            with open(f"/proc/{name}/stat") as f:
                stat = f.read()
        except OSError:
            continue
        fields = stat[stat.rindex(")") + 2 :].split()
        table[int(name)] = (int(fields[1]), fields[0])
    return table


def _descendants(pid):
    table = _processes()
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, (ppid, _) in table.items() if ppid in frontier} - found
        found |= frontier
    return found


def _alive(pids):
    table = _processes()
    return {p for p in pids if p in table and table[p][1] != "Z"}


@pytest.mark.parametrize("how", sorted(SCRIPTS))
def test_workers_exit_when_the_batch_process_is_killed(how):
    proc = subprocess.Popen([sys.executable, "-c", SCRIPTS[how]])
    try:
        deadline = time.monotonic() + 60
        # the resource tracker, the forkserver and the two workers
        while len(children := _descendants(proc.pid)) < 4:
            assert time.monotonic() < deadline, "the pool did not start"
            assert proc.poll() is None, "the script ended"
            time.sleep(0.05)
        time.sleep(0.5)  # the workers are in their tasks
        os.kill(proc.pid, signal.SIGKILL)  # the batch alone, as the OOM killer does
        proc.wait()
        deadline = time.monotonic() + 20
        while _alive(children) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not _alive(children)
    finally:
        proc.kill()
        proc.wait()
        for pid in _alive(_descendants(proc.pid) | locals().get("children", set())):
            os.kill(pid, signal.SIGKILL)

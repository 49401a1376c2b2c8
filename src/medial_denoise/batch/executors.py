"""Run one function over many items: in process, in a local process pool, or on Dask.

:func:`execute` yields each item with its *outcome* as soon as it is done; the outcome's
``result()`` returns the function's value or raises its exception (with the worker's
traceback chained), so the caller handles failures one item at a time and the others go on.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import threading
import time

from ..errors import MedialDenoiseError

__all__ = ["SchedulerError", "chunk_size", "default_jobs", "execute", "workers"]


class SchedulerError(MedialDenoiseError, RuntimeError):
    """The Dask scheduler cannot be used (dask missing, or no scheduler at that address)."""


def default_jobs():
    """The number of cores this process may run on (at least 1).

    Returns
    -------
    int
        The size of the process's CPU affinity set where the system has one, else
        ``os.cpu_count()``.

    Examples
    --------
    >>> import os
    >>> jobs = default_jobs()
    >>> isinstance(jobs, int), 1 <= jobs <= (os.cpu_count() or 1)
    (True, True)
    """
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def _exit_with_parent(parent_pid, interval=0.5):
    """Worker initializer: end this worker process soon after `parent_pid` is gone.

    A parent killed outright (``kill -9``, the OOM killer) cannot shut its pool down, and a
    pool worker holds both ends of its task queue, so it would otherwise finish the tasks it
    was sent and then wait forever (and the forkserver with it).
    """

    def watch():
        while True:
            time.sleep(interval)
            try:
                os.kill(parent_pid, 0)
            except (ProcessLookupError, PermissionError):  # gone (its pid maybe reused)
                os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


def _process_pool(jobs):
    """A pool of `jobs` forkserver processes that exit when this process dies."""
    return cf.ProcessPoolExecutor(
        max_workers=jobs,
        mp_context=multiprocessing.get_context("forkserver"),
        initializer=_exit_with_parent,
        initargs=(os.getpid(),),
    )


class _Outcome:
    """What an in-process call gave: its value, or the exception it raised."""

    def __init__(self, fn, item):
        try:
            self._value, self._error = fn(item), None
        except Exception as exc:
            self._value, self._error = None, exc

    def result(self):
        if self._error is not None:
            raise self._error
        return self._value


def execute(fn, items, *, jobs=1, scheduler=None, retries=1):
    """Call ``fn(item)`` for every item and yield ``(item, outcome)`` as each one ends.

    Parameters
    ----------
    fn : callable
        A picklable function of one argument (a module-level function or a
        :func:`functools.partial` of one) when it runs in other processes.
    items : sequence
        Picklable arguments.
    jobs : int, optional
        1 (default): one after another in this process. More: a pool of that many local
        worker processes (started with ``forkserver``), with at most ``4 * jobs`` items
        in flight.
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://host:port``): the items run on its
        workers and `jobs` is ignored. Needs ``dask[distributed]``, imported only then.
        Connecting gives up after dask's ``distributed.comm.timeouts.connect`` (30 s by
        default; ``DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT=5s`` sets it).
    retries : int, optional
        Local pool only: how many times an item is run again after a worker process died
        under it (killed, out of memory); the pool is restarted. Dask retries by itself.

    Yields
    ------
    item : object
        An item of `items`.
    outcome : object
        Its ``result()`` returns ``fn(item)`` or raises what it raised.

    Raises
    ------
    SchedulerError
        When dask is not installed or the scheduler cannot be reached.

    Examples
    --------
    >>> sorted(o.result() for _, o in execute(abs, [-2, 1, -3]))
    [1, 2, 3]
    """
    if scheduler is not None:
        yield from _dask(fn, items, scheduler)
    elif jobs <= 1:
        for item in items:
            yield item, _Outcome(fn, item)
    else:
        yield from _pool(fn, items, jobs, retries)


def _pool(fn, items, jobs, retries):
    queue = list(reversed(list(enumerate(items))))  # (index, item), next one last
    tries = {}
    while queue:
        pool = _process_pool(jobs)
        pending = {}
        broken = False
        try:
            while queue or pending:
                while queue and len(pending) < 4 * jobs and not broken:
                    index, item = queue.pop()
                    try:
                        pending[pool.submit(fn, item)] = (index, item)
                    except cf.process.BrokenProcessPool:
                        queue.append((index, item))
                        broken = True
                if not pending:
                    break
                done, _ = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
                for future in done:
                    index, item = pending.pop(future)
                    if isinstance(future.exception(), cf.process.BrokenProcessPool):
                        broken = True
                        tries[index] = tries.get(index, 0) + 1
                        if tries[index] <= retries:
                            queue.append((index, item))  # run it again in a new pool
                            continue
                    yield item, future
        finally:
            pool.shutdown(wait=not broken, cancel_futures=True)
        if not broken:
            break


@contextlib.contextmanager
def workers(*, jobs=1, scheduler=None, pool=None):
    """Workers for several rounds of work: yields ``run(fn, items)``, a list of ``fn(item)``.

    The workers are started once for all the rounds (a process pool costs its start and
    its imports). An exception of ``fn`` is raised by ``run``; nothing is retried.

    Parameters
    ----------
    jobs : int, optional
        1 (default): in this process; more: a pool of that many local processes.
    scheduler : str, optional
        A Dask scheduler's address instead.
    pool : concurrent.futures.Executor, optional
        An executor already started (kept open); `jobs` and `scheduler` are then ignored.

    Examples
    --------
    >>> with workers(jobs=1) as run:
    ...     run(abs, [-2, 1])
    [2, 1]
    """
    if pool is not None:
        yield lambda fn, items: list(pool.map(fn, items))
    elif scheduler is not None:
        with _client(scheduler) as client:
            yield lambda fn, items: client.gather(client.map(fn, items, pure=False))
    elif jobs <= 1:
        yield lambda fn, items: [fn(item) for item in items]
    else:
        with _process_pool(jobs) as own:
            yield lambda fn, items: list(own.map(fn, items))


def _require_dask():
    """Raise SchedulerError saying how to install dask if ``dask.distributed`` is missing."""
    try:
        import dask  # noqa: F401
        import distributed  # noqa: F401
    except ImportError:
        raise SchedulerError(
            "--scheduler needs dask: pip install 'medial-denoise[dask]'"
        ) from None


def _client(scheduler):
    _require_dask()
    import dask
    from distributed import Client

    try:
        timeout = dask.config.get("distributed.comm.timeouts.connect")
        return Client(scheduler, timeout=timeout)
    except (OSError, TimeoutError) as exc:
        raise SchedulerError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from exc


class _Value:
    """The outcome of one item of a chunk run on a Dask worker (picklable)."""

    def __init__(self, value, error=None):
        self._value, self._error = value, error

    def result(self):
        if self._error is not None:
            raise self._error
        return self._value


def _picklable(exc):
    """`exc`, or a RuntimeError with its message when it would not survive pickling."""
    import pickle

    try:
        pickle.loads(pickle.dumps(exc))
    except Exception:
        return RuntimeError(f"{type(exc).__name__}: {exc}")
    return exc


def _run_chunk(fn, chunk):
    """``fn`` of each item of `chunk`: a list of :class:`_Value` (the worker's side)."""
    out = []
    for item in chunk:
        try:
            out.append(_Value(fn(item)))
        except Exception as exc:
            out.append(_Value(None, _picklable(exc)))
    return out


def chunk_size(n_items, n_threads):
    """Items per Dask task: about 16 tasks per worker thread, at most 16 items a task.

    A Dask task costs about 3 ms of scheduling and communication (against 0.14 ms in a
    local pool), so small tasks are sent in chunks; 16 tasks per thread keep the threads
    busy to the end.

    Examples
    --------
    >>> chunk_size(1400, 2), chunk_size(10, 2), chunk_size(10**6, 64)
    (16, 1, 16)
    """
    return max(1, min(16, n_items // (16 * max(1, n_threads))))


def _dask(fn, items, scheduler):
    client = _client(scheduler)
    import functools

    from distributed import as_completed

    with client:
        k = chunk_size(len(items), sum(client.nthreads().values()))
        chunks = [list(range(i, min(i + k, len(items)))) for i in range(0, len(items), k)]
        run = functools.partial(_run_chunk, fn)
        futures = client.map(run, [[items[i] for i in c] for c in chunks], pure=False)
        index = {f.key: c for f, c in zip(futures, chunks, strict=True)}
        for future, values in as_completed(futures, with_results=True, raise_errors=False):
            if future.status == "error":  # the whole chunk failed (e.g. its workers died)
                _, exc, tb = values
                values = [_Value(None, exc.with_traceback(tb))] * len(index[future.key])
            for i, value in zip(index[future.key], values, strict=True):
                yield items[i], value
            future.release()

"""``medial-denoise batch INPUT... --out-dir OUT``: denoise many inputs, in parallel, resumably.

INPUTs are files, folders (searched recursively for the readers' extensions) and quoted glob
patterns; a GeoJSON file gives one task per feature. The tasks run in this process
(``-j 1``), in a pool of local worker processes (``-j N``, default one per core) or on a Dask
cluster (``--scheduler``). Every task's outcome is recorded in ``OUT/manifest.csv``
(:mod:`medial_denoise.batch.manifest`); a rerun skips the tasks done before with the same
options and content, and redoes failed and changed ones (``--force``: all). The options of
``denoise`` are the very option objects of that command, so the two cannot drift apart.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
import pathlib
import re
import time

import click

from ._process import (
    Failures,
    Interrupted,
    captured_warnings,
    check_out_dir,
    progress,
    show_progress,
    spare_input,
    unique_name,
)
from .denoise import denoise_command
from .options import out_dir_option, warn_small_area
from .options import verbosity as _verbosity

__all__ = ["batch_command"]

logger = logging.getLogger("medial_denoise.cli")

#: Parameters of ``denoise`` that ``batch`` defines its own way.
_OWN = {"inputs", "out_dir"}

# Temporary files of the atomic writers (".NAME.SUFFIX.RANDOM.tmp"), left by a killed run.
_STALE = re.compile(r"\..+\.(png|json|geojson|svg|csv|gpkg)\.[A-Za-z0-9_]+\.tmp\Z")


def _denoise_kwargs(params):
    """The keyword arguments of :func:`medial_denoise.denoise` from denoise's options."""
    params = dict(params)
    kwargs = params.pop("threshold").as_kwargs()
    params["connectivity"] = int(params["connectivity"])
    kwargs.update(params)
    return kwargs


def _not_outputs(paths, manifest):
    """`paths` but the files an earlier batch wrote into this output folder (its manifest's).

    ``batch in -o in`` would otherwise read its own ``STEM.mask.png``, ``STEM.figure.png``...
    back as inputs on every rerun, each rerun adding outputs of outputs.
    """
    written = {
        (pathlib.Path(manifest.out_dir) / name).resolve()
        for row in manifest.previous.values()
        for name in row.output_names
    }
    kept = [p for p in paths if pathlib.Path(p).resolve() not in written]
    if len(kept) < len(paths):
        logger.info("%d input file(s) left out: outputs of an earlier batch into %s",
                    len(paths) - len(kept), manifest.out_dir)  # fmt: skip
    return kept


def _remove_stale(out_dir):
    for path in pathlib.Path(out_dir).iterdir():
        if _STALE.match(path.name) and path.is_file():
            logger.info("removing %s, left by an interrupted run", path)
            path.unlink(missing_ok=True)


def _check_projection(tasks, planar):
    """Raise MissingDependencyError, naming the input, if lon/lat cannot be projected."""
    from ..errors import MedialDenoiseError, MissingDependencyError
    from ..geo.localize import check_geotiff, check_projection

    by_input = {}
    for task in tasks:
        if task.shape is not None:
            by_input.setdefault(task.input, []).append(task.shape)
        elif not task.shape_id:  # read by its worker: a GeoTIFF's header says its CRS
            check_geotiff(task.input, planar=planar)
    for path, shapes in by_input.items():
        try:
            check_projection(path, shapes, planar=planar)
        except MissingDependencyError:
            raise
        except MedialDenoiseError:  # an unknown CRS: its tasks fail when run, one line each
            continue


@click.command("batch")
@click.argument("inputs", nargs=-1, required=True, type=click.Path(path_type=str))
@out_dir_option(None)
@click.option(
    "--jobs",
    "-j",
    type=click.IntRange(min=1),
    default=None,
    help="Local worker processes (default: one per core); 1 runs in this process.",
)
@click.option(
    "--scheduler",
    metavar="ADDRESS",
    default=None,
    help="Run on the Dask cluster of this scheduler (tcp://HOST:PORT) instead; needs dask.",
)
@click.option("--force", is_flag=True, help="Redo every task, even those already done.")
@click.pass_obj
def batch_command(obj, inputs, out_dir, jobs, scheduler, force, **params):
    """Denoise every shape of INPUT... into --out-dir, in parallel and resumably.

    INPUT is a file (as for 'denoise'), a folder (searched recursively) or a quoted glob
    pattern such as 'shapes/**/*.png'. OUT/manifest.csv records each task; a rerun skips
    those done with the same options and content and redoes failed or changed ones.

    \b
    Examples:
      medial-denoise batch shapes/ --out-dir out -j 2 --formats mask,axis
      medial-denoise batch 'scans/*.tif' lakes.geojson -o out --scheduler tcp://10.0.0.5:8786
    """  # noqa: D301 - click's \b marker keeps the examples unwrapped
    from ..batch import BatchOptions, Manifest, ManifestRow, collect_tasks, execute, run_task
    from ..batch.executors import SchedulerError, default_jobs
    from ..errors import MissingDependencyError

    ctx = click.get_current_context()
    if out_dir is None:
        raise click.UsageError("Missing option '--out-dir' / '-o'.", ctx)
    check_out_dir(out_dir)
    verbosity = _verbosity(obj, params.pop("sub_verbose"), params.pop("sub_quiet"))
    warn_small_area(params["threshold"])
    show_bar = show_progress(verbosity)
    failures = Failures(verbosity=verbosity, clear_line=show_bar)
    formats, foreground = params.pop("formats"), params.pop("foreground")
    layer, id_field = params.pop("layer"), params.pop("id_field")
    planar = params.pop("planar")
    read = {k: params.pop(k) for k in ("level", "max_samples", "labels")}
    if params.pop("split"):
        logger.info("--split: batch writes every format per feature anyway")
    options = BatchOptions(
        out_dir, _denoise_kwargs(params), tuple(formats), foreground, planar=planar, **read
    )  # fmt: skip
    jobs = jobs or default_jobs()
    where = f"Dask scheduler {scheduler}" if scheduler else f"{jobs} local process(es)"
    logger.info("options: %s; on %s", options.denoise_kwargs, where)
    started = time.perf_counter()

    try:
        from ._collect import check_geo_formats

        check_geo_formats(formats)
    except Exception as exc:  # the geo extra is missing: nothing is read or written
        failures.report("--formats", exc)
        ctx.exit(1)
    if scheduler is not None:
        from ..batch.executors import _client

        try:  # before the manifest: a missing extra or no scheduler there leaves no file
            _client(scheduler).close()
        except SchedulerError as exc:
            click.echo(f"medial-denoise: error: {exc}", err=True)
            ctx.exit(1)
    try:
        manifest = Manifest(out_dir)
        manifest.start()
        _remove_stale(out_dir)
    except OSError as exc:
        click.echo(f"medial-denoise: error: {out_dir}: cannot use it as the output folder "
                   f"({exc.strerror or exc})", err=True)  # fmt: skip
        ctx.exit(1)

    def failed(label, exc, key=None, task_hash=""):
        failures.report(label, exc)
        message = " ".join(str(exc).split()) or type(exc).__name__
        key = key or (label, "")
        manifest.record(ManifestRow(*key, "", "failed", error=message, hash=task_hash))

    from ..batch import expand_inputs

    counts = {"ok": 0, "skipped": 0}
    n_written = 0
    tasks = []
    try:
        paths = _not_outputs(expand_inputs(inputs, exclude=[out_dir], on_error=failed), manifest)
        with captured_warnings(failures, ""):  # the readers' warnings name their input
            tasks = collect_tasks(
                paths,
                foreground=foreground,
                layer=layer,
                id_field=id_field,
                labels=read["labels"],
                on_error=failed,
            )
        _check_projection(tasks, planar)
        used = set()
        for i, task in enumerate(tasks):
            name = unique_name(task.name, used)
            name = spare_input(name, used, task.input, out_dir, tuple(formats))
            if name != task.name:
                logger.warning("%s: output name %r already used; writing %r", task.label,
                               task.name, name)  # fmt: skip
                tasks[i] = dataclasses.replace(task, name=name)
        hashes = {task.key: options.task_hash(task) for task in tasks}
        todo = []
        for task in tasks:
            if not force and manifest.is_done(task.key, hashes[task.key]):
                previous = manifest.previous[task.key]
                manifest.record(dataclasses.replace(previous, status="skipped", error=""))
                counts["skipped"] += 1
            else:
                todo.append(task)
        logger.info("%d task(s): %d to run, %d done before", len(tasks), len(todo),
                    counts["skipped"])  # fmt: skip
        fn = functools.partial(run_task, options=options)
        t0 = time.perf_counter()
        with progress(range(len(todo)), show=show_bar, label="Batch") as bar:
            for k, (task, outcome) in enumerate(execute(fn, todo, jobs=jobs, scheduler=scheduler)):
                try:
                    s = outcome.result()
                except SchedulerError:
                    raise
                except Exception as exc:  # data error or bug: one line, then the next task
                    failed(task.label, exc, task.key, hashes[task.key])
                else:
                    for text in s["warnings"]:  # raised in the worker, reported here
                        failures.warn(task.label, text)
                    counts["ok"] += 1
                    n_written += len(s["outputs"])
                    manifest.record(
                        ManifestRow(
                            *task.key,
                            task.name,
                            "ok",
                            seconds=f"{s['seconds']:.3f}",
                            nodes=str(s["nodes"]),
                            kept=str(s["kept"]),
                            restored=str(s["restored"]),
                            pruned=str(s["pruned"]),
                            outputs=";".join(s["outputs"]),
                            hash=hashes[task.key],
                        )
                    )
                rate = (k + 1) / max(time.perf_counter() - t0, 1e-9)
                bar.update(1, current_item=f"{rate:.1f} tasks/s")
    except (SchedulerError, MissingDependencyError) as exc:
        click.echo(f"medial-denoise: error: {exc}", err=True)
        ctx.exit(1)
    except KeyboardInterrupt:  # Ctrl-C or SIGTERM: the rows so far are in the manifest
        raise Interrupted(n_written) from None
    finally:
        manifest.finish(order=[task.key for task in tasks])
    if verbosity >= 0:
        seconds = time.perf_counter() - started
        click.echo(
            f"batch: {counts['ok']} ok, {counts['skipped']} skipped, {failures.count} failed; "
            f"{n_written} file(s) written to {out_dir} in {seconds:.1f} s "
            f"({counts['ok'] / max(seconds, 1e-9):.2f} tasks/s); manifest {manifest.path}"
        )
    if failures.count:
        ctx.exit(1)


# Every option of ``denoise`` (but its inputs and --out-dir), the same objects.
batch_command.params[1:1] = [p for p in denoise_command.params if p.name not in _OWN]

"""Tasks of a batch: what to denoise, expanded from files, folders and globs.

A *task* is one shape: an image, a ``.npy`` array or a WKT file without an SRID (read by the
worker that runs it), one label of a label image (``labels=True``: the labels are listed when
the tasks are collected, and the worker reads the file and takes its label), or one feature
of a vector file or an EWKT file with an ``SRID=N;`` prefix (N > 0; read once, when the tasks are
collected, so that a lon/lat SRID is checked and hashed as a GeoJSON is, and shipped to the
worker with the task). Its *digest* is the SHA-256 of its content (the file's bytes; for a
feature, its WKB, properties, name and CRS member), so that a rerun can tell whether it
changed.
"""

from __future__ import annotations

import glob
import hashlib
import json
import os
import pathlib
import re
import time
from dataclasses import dataclass, field

from ..errors import MedialDenoiseError, ReadError
from ..io.outputs import DEFAULT_FORMATS

__all__ = ["BatchOptions", "Task", "collect_tasks", "expand_inputs", "run_task"]

_GLOB_CHARS = frozenset("*?[")


@dataclass(frozen=True)
class Task:
    """One shape to denoise.

    Attributes
    ----------
    input : str
        The input file's path.
    shape_id : str
        The feature's id (or index) in a GeoJSON ``FeatureCollection``; ``''`` for a file
        that holds one shape.
    name : str
        The output stem (see :attr:`medial_denoise.io.InputShape.name`).
    digest : str
        SHA-256 (hex) of the content; ``''`` when the file could not be read.
    shape : medial_denoise.io.InputShape or None
        The shape, when it was read already (GeoJSON features); None when the worker reads
        `input` itself.

    Examples
    --------
    A WKT file is one task, read again by the worker; its digest is the SHA-256 of the file:

    >>> import hashlib, pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "strip.wkt"
    ...     _ = path.write_text("POLYGON ((0 0, 40 0, 40 10, 0 10, 0 0))")
    ...     (task,) = collect_tasks([str(path)])
    ...     sha = hashlib.sha256(path.read_bytes()).hexdigest()
    >>> task.name, task.shape_id, task.shape, task.digest == sha
    ('strip', '', None, True)
    """

    input: str
    shape_id: str
    name: str
    digest: str
    shape: object = field(default=None, repr=False, compare=False)

    @property
    def key(self):
        """The identity ``(input, shape_id)`` of the task in the manifest (tuple of str)."""
        return (self.input, self.shape_id)

    @property
    def label(self):
        """str: How messages name the task: the path, and ``[name]`` for a feature."""
        return f"{self.input} [{self.name}]" if self.shape_id else self.input


@dataclass(frozen=True)
class BatchOptions:
    """What every task of a batch is run with.

    Attributes
    ----------
    out_dir : str
        The output folder.
    denoise_kwargs : dict
        Keyword arguments of :func:`medial_denoise.denoise`.
    formats : tuple of str
        Output formats, out of :data:`medial_denoise.io.FORMATS`; default
        :data:`medial_denoise.io.DEFAULT_FORMATS`, as on the command line (all but ``gpkg``).
    foreground : {'auto', 'white', 'black'}
        Which pixels of an image are the object.
    planar : bool
        Use longitude and latitude as they are (``--planar``) instead of computing in a
        local metric projection (:func:`medial_denoise.geo.localize.localize`).
    level : float or 'otsu' or None
        The grey level from which an image pixel is bright (None: mid-grey); see
        :func:`medial_denoise.io.read_inputs`.
    max_samples : int or None
        Cap on the boundary samples of a shape (None: the library's); see
        :func:`medial_denoise.sample_boundary`.
    labels : bool
        The inputs are label images: one task per non-zero label.

    Examples
    --------
    >>> opts = BatchOptions("out", {"threshold": 0.01}, formats=("mask", "axis"))
    >>> opts.out_dir, opts.denoise_kwargs, opts.formats, opts.foreground
    ('out', {'threshold': 0.01}, ('mask', 'axis'), 'auto')
    """

    out_dir: str
    denoise_kwargs: dict = field(default_factory=dict)
    formats: tuple = DEFAULT_FORMATS
    foreground: str = "auto"
    planar: bool = False
    level: object = None
    max_samples: int | None = None
    labels: bool = False

    def task_hash(self, task):
        """Return the SHA-256 (hex) of the options, the output name and `task`'s content.

        Two runs of a task with equal hashes write the same files.

        Examples
        --------
        >>> opts = BatchOptions("out", {"threshold": 0.005})
        >>> t = Task("a.png", "", "a", "0" * 64)
        >>> opts.task_hash(t) == BatchOptions("out", {"threshold": 0.01}).task_hash(t)
        False
        """
        from .. import __version__

        record = {
            "generator": __version__,
            "denoise": self.denoise_kwargs,
            "formats": list(self.formats),
            "foreground": self.foreground,
            "level": self.level,
            "max_samples": self.max_samples,
            "labels": self.labels,
            "name": task.name,
            "content": task.digest,
        }
        if _is_geographic(task):  # computed in metres unless --planar
            record["lonlat"] = "planar" if self.planar else "local-aeqd-m"
        text = json.dumps(record, sort_keys=True, default=repr)
        return hashlib.sha256(text.encode()).hexdigest()


def _is_geographic(task):
    """Whether `task` is a vector feature or a GeoTIFF in longitude and latitude.

    Its hash then says whether it is computed in metres or as it is (``--planar``).
    """
    from ..geo.localize import _geographic, geotiff_is_lonlat

    shape = task.shape
    try:
        if shape is None and not task.shape_id:  # a file its worker reads: a GeoTIFF?
            return geotiff_is_lonlat(task.input)
        if shape is None or shape.error is not None:
            return False
        return _geographic(shape, planar=False) is not None
    except MedialDenoiseError:  # the task fails when run, with the message
        return False


def _reader_extensions():
    from ..io._sniff import EXTENSIONS

    return frozenset(EXTENSIONS)


def _folder_files(folder, exclude):
    """Files under `folder` (recursively) with a reader's extension, sorted; no hidden ones."""
    extensions = _reader_extensions()
    out = []
    for root, dirs, files in os.walk(folder):
        here = pathlib.Path(root)
        dirs[:] = sorted(
            d for d in dirs if not d.startswith(".") and (here / d).resolve() not in exclude
        )
        for f in sorted(files):
            if not f.startswith(".") and pathlib.Path(f).suffix.lower() in extensions:
                out.append(str(here / f))
    return out


def expand_inputs(inputs, *, exclude=(), on_error=None):
    """Expand files, folders and glob patterns into a list of file paths.

    Parameters
    ----------
    inputs : sequence of str
        Paths of files (kept as given, even when missing: reading them reports the problem),
        folders (every file below them with a reader's extension, recursively, in sorted
        order, hidden files and folders left out) and glob patterns (``*``, ``?``, ``[...]``
        and ``**``; a pattern is expanded only when no file has that very name).
    exclude : sequence of path-like, optional
        Folders not to descend into (the output folder, whose files would be read back).
    on_error : callable, optional
        Called as ``on_error(pattern, exc)`` for a pattern that matches nothing, while the
        :class:`~medial_denoise.errors.ReadError` is being handled; by default it is raised.

    Returns
    -------
    list of str
        Each path once, in the order met.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> d = pathlib.Path(tmp.name)
    >>> for name in ("b.png", "a.gif", "notes.md"):
    ...     _ = (d / name).write_bytes(b"")
    >>> [pathlib.Path(p).name for p in expand_inputs([str(d)])]
    ['a.gif', 'b.png']
    >>> tmp.cleanup()
    """
    exclude = {pathlib.Path(p).resolve() for p in exclude}
    seen, out = set(), []

    def add(path):
        key = os.path.abspath(path)  # ``a.png`` and ``./a.png`` are one file
        if key not in seen:
            seen.add(key)
            out.append(path)

    for text in inputs:
        text = os.fspath(text)
        if os.path.isdir(text):
            matches = [text]
        elif os.path.exists(text) or not (_GLOB_CHARS & set(text)):
            matches = [text]
        else:
            matches = sorted(glob.glob(text, recursive=True))
            if not matches:
                try:
                    raise ReadError(f"{text}: no file matches this pattern")
                except ReadError as exc:
                    if on_error is None:
                        raise
                    on_error(text, exc)
        for m in matches:
            if os.path.isdir(m):
                for f in _folder_files(m, exclude):
                    add(str(pathlib.Path(f)))
            else:
                add(str(pathlib.Path(m)))
    return out


def _file_digest(path):
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return ""
    return h.hexdigest()


#: The start of an EWKT text whose SRID names a CRS (not 0, PostGIS's unknown).
_SRID_HEAD = re.compile(rb"(?:\xef\xbb\xbf)?\s*SRID\s*=\s*0*[1-9][0-9]*\s*;", re.IGNORECASE)


def _is_vector(path):
    from ..io._sniff import OGR_KINDS, decide_kind

    try:
        with open(path, "rb") as fh:
            head = fh.read(512)
        kind = decide_kind(pathlib.Path(path), head) if head else None
    except (OSError, ReadError):
        return False  # the worker's read_inputs reports the problem
    if kind == "wkt":
        return _SRID_HEAD.match(head) is not None
    return kind in OGR_KINDS | {"geojson"}


def _feature_digest(shape):
    import shapely

    h = hashlib.sha256(shapely.to_wkb(shape.data))
    h.update(json.dumps(shape.properties, sort_keys=True, default=repr).encode())
    h.update(shape.name.encode())
    if shape.crs is not None:  # a GeoJSON crs member or a WKT SRID: changes the outputs
        h.update(json.dumps(shape.crs, sort_keys=True, default=repr).encode())
    return h.hexdigest()


def collect_tasks(
    paths, *, foreground="auto", layer=None, id_field=None, labels=False, on_error=None
):
    """Make the tasks of a list of files: one per file, feature or label.

    Vector files and EWKT files with an SRID are read here (their features travel with the
    tasks); label images are
    read here to list their labels; other files are only hashed. The worker that runs a
    task reads its file (again).

    Parameters
    ----------
    paths : sequence of str
        File paths, as returned by :func:`expand_inputs`.
    foreground : {'auto', 'white', 'black'}, optional
        Passed to :func:`medial_denoise.io.read_inputs` (checked here).
    layer, id_field : str, optional
        Passed to :func:`medial_denoise.io.read_inputs` for vector files (GeoJSON,
        GeoPackage, Shapefile, FlatGeobuf: read here, one task per feature).
    labels : bool, optional
        Every file is a label image (PNG, TIFF or ``.npy``): one task per distinct non-zero
        value ``N``, with shape id ``label-N`` and output stem ``STEM.label-N``, as
        ``read_inputs(path, labels=True)`` names them.
    on_error : callable, optional
        Called as ``on_error(path, exc)`` while the exception of a vector or label file that
        cannot be read is being handled; by default it is raised. A feature that cannot be
        read (no geometry, NaN coordinates, a line...) is a task of its own that fails when
        run.

    Returns
    -------
    list of Task
        In the order of `paths`, features in file order. Output names are the readers'
        stems and may repeat; make them unique before running.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> tmp = tempfile.TemporaryDirectory()
    >>> d = pathlib.Path(tmp.name)
    >>> _ = (d / "square.wkt").write_text("POLYGON ((0 0, 4 0, 4 4, 0 4, 0 0))")
    >>> [(t.name, t.shape_id) for t in collect_tasks([str(d / "square.wkt")])]
    [('square', '')]
    >>> tmp.cleanup()
    """
    from ..io import read_inputs
    from ..io.read_image import _check_foreground

    _check_foreground(foreground)
    tasks = []
    for path in paths:
        stem = pathlib.Path(path).stem
        if labels:
            try:
                values = _label_values(path)
            except Exception as exc:
                if on_error is None:
                    raise
                on_error(path, exc)
                continue
            digest = _file_digest(path)
            tasks += [Task(path, f"label-{v}", f"{stem}.label-{v}", digest) for v in values]
            continue
        if not _is_vector(path):
            tasks.append(Task(path, "", stem, _file_digest(path)))
            continue
        try:
            shapes = read_inputs(
                path, foreground=foreground, layer=layer, id_field=id_field, errors="keep"
            )
        except Exception as exc:
            if on_error is None:
                raise
            on_error(path, exc)
            continue
        for shape in shapes:
            shape_id = shape.name[len(stem) + 1 :] if shape.name != stem else ""
            digest = "" if shape.error is not None else _feature_digest(shape)
            tasks.append(Task(path, shape_id, shape.name, digest, shape))
    return tasks


def _read_label_array(path):
    """The label image at `path` (ndarray of int64), its detected format and its georef."""
    from ..io._sniff import decide_kind, read_head
    from ..io.read_labels import read_labels

    # read_inputs(path, labels=True) reports a missing or empty file the same way
    path = pathlib.Path(path)
    kind = decide_kind(path, read_head(path))
    return (*read_labels(path, kind), kind)


def _label_values(path):
    """The distinct non-zero labels of a label image (list of int, increasing)."""
    import numpy as np

    lab, _, _ = _read_label_array(path)
    return [int(v) for v in np.unique(lab[lab != 0]).tolist()]


def _label_shape(task):
    """The :class:`~medial_denoise.io.InputShape` of one label, as ``read_inputs`` makes it."""
    from ..io.read_labels import label_shape

    value = int(task.shape_id.removeprefix("label-"))
    lab, georef, kind = _read_label_array(task.input)
    mask = lab == value
    if not mask.any():
        raise ReadError(f"{task.input}: no label {value} (the file changed)")
    mask.flags.writeable = False
    return label_shape(task.input, kind, value, mask, georef)


def _read_shape(task, options):
    """The shape of `task`: shipped with it, one label of its file, or its file's one shape."""
    from ..io import read_inputs

    if task.shape is not None:
        return task.shape
    if options.labels:
        return _label_shape(task)
    shapes = read_inputs(task.input, foreground=options.foreground, level=options.level)
    if len(shapes) != 1:
        raise ReadError(f"{task.input}: holds {len(shapes)} shapes, expected one")
    return shapes[0]


def run_task(task, *, options):
    """Denoise one task and write its outputs, all or nothing (the worker's side).

    The files are the same, byte for byte, as those ``medial-denoise denoise`` writes for
    the same shape, name and options.

    Parameters
    ----------
    task : Task
        The shape; read from ``task.input`` unless ``task.shape`` is set.
    options : BatchOptions
        Options, formats and output folder.

    Returns
    -------
    dict
        ``seconds`` (float), ``nodes``, ``kept``, ``restored``, ``pruned`` (int: node
        counts), ``outputs`` (list of str: the file names written in ``options.out_dir``)
        and ``warnings`` (list of str: the warnings raised, each once, on one line; the
        command line reports them as ``denoise`` does).

    Raises
    ------
    MedialDenoiseError, OSError
        When the input cannot be read, denoised or its outputs written.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = pathlib.Path(tmp) / "strip.wkt"
    ...     _ = path.write_text("POLYGON ((0 0, 40 0, 40 10, 0 10, 0 0))")
    ...     (task,) = collect_tasks([str(path)])
    ...     opts = BatchOptions(str(pathlib.Path(tmp) / "out"), formats=("mask", "axis"))
    ...     done = run_task(task, options=opts)
    ...     on_disk = sorted(p.name for p in pathlib.Path(opts.out_dir).iterdir())
    >>> done["outputs"], on_disk
    (['strip.mask.png', 'strip.axis.json'], ['strip.axis.json', 'strip.mask.png'])
    >>> done["nodes"] == done["kept"] + done["restored"] + done["pruned"], done["pruned"]
    (True, 0)
    """
    import numpy as np

    from .._recorded import recorded_warnings
    from ..result import KEPT, PRUNED, RESTORED

    start = time.perf_counter()
    texts = []
    with recorded_warnings(texts):
        result, written = _denoise_task(task, options)
    counts = np.bincount(result.status, minlength=3)
    return {
        "seconds": time.perf_counter() - start,
        "nodes": int(len(result.status)),
        "kept": int(counts[KEPT]),
        "restored": int(counts[RESTORED]),
        "pruned": int(counts[PRUNED]),
        "outputs": [p.name for p in written],
        "warnings": texts,
    }


def _denoise_task(task, options):
    """Read, denoise and write one task, as ``denoise`` does: its result and the paths."""
    from .._shape_run import denoise_and_write

    shape = _read_shape(task, options)
    results = []
    written = denoise_and_write(
        shape,
        denoise_kwargs=options.denoise_kwargs,
        out_dir=options.out_dir,
        formats=options.formats,
        name=task.name,
        max_samples=options.max_samples,
        on_result=lambda _, result: results.append(result),
        planar=options.planar,
    )
    return results[0], written

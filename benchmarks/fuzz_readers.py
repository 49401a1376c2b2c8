"""Fuzz every reader: mutated PNG, GIF, TIFF, BMP, JPEG, NPY, GeoJSON, WKT and SVG files.

Each mutated file goes through ``medial_denoise.io.read_inputs`` and then
``medial_denoise.denoise`` (threshold 1 %) on every shape it returns. The only acceptable
outcomes are a result or a :class:`medial_denoise.MedialDenoiseError`; anything else (another
exception, a warning from a third-party library, a run over the time limit, a MemoryError under
the address-space cap, a crash of the worker process that runs the inputs) is a *finding*,
grouped by exception type and the frame that raised it.

Two engines:

``mutate`` (default)
    A seeded byte-mutation loop over a small seed corpus (flips, random bytes, inserts,
    deletes, chunk copies, truncation, "interesting" integers, and for text formats token
    swaps such as huge or non-finite numbers). Deterministic for a given ``--seed``; never
    stops at a finding, reports counts per format and per outcome.
``atheris``
    Coverage-guided (libFuzzer) over the same corpus for one ``--kind``; stops at the first
    finding, as libFuzzer does.

Run from the repository root::

    python benchmarks/fuzz_readers.py --executions 20000 --seed 1
    python benchmarks/fuzz_readers.py --engine atheris --kind geojson --seconds 300

The CI test ``tests/test_fuzz_readers.py`` runs a few hundred mutations of the same harness.
"""

from __future__ import annotations

import argparse
import collections
import contextlib
import io
import json
import os
import pathlib
import re
import resource
import signal
import sys
import tempfile
import time
import traceback
import warnings

import numpy as np

KINDS = ("png", "gif", "tiff", "bmp", "jpeg", "npy", "geojson", "wkt", "svg")
EXTENSION = {
    "png": ".png",
    "gif": ".gif",
    "tiff": ".tif",
    "bmp": ".bmp",
    "jpeg": ".jpg",
    "npy": ".npy",
    "geojson": ".geojson",
    "wkt": ".wkt",
    "svg": ".svg",
}
TEXT_KINDS = ("geojson", "wkt", "svg")
THRESHOLD = 0.01


# --- the seed corpus ----------------------------------------------------------------------


def _seed_mask(h=24, w=30):
    m = np.zeros((h, w), dtype=bool)
    m[4:20, 3:18] = True
    m[9:14, 8:13] = False  # a hole
    m[5:10, 21:27] = True  # a second object
    return m


def _image_bytes(image, fmt, **kwargs):
    buf = io.BytesIO()
    image.save(buf, format=fmt, **kwargs)
    return buf.getvalue()


def _npy_bytes(arr, version=None):
    buf = io.BytesIO()
    if version is None:
        np.save(buf, arr)
    else:
        np.lib.format.write_array(buf, arr, version=version)
    return buf.getvalue()


def seed_corpus():
    """Return ``{kind: [bytes, ...]}``: small valid files of every format."""
    from PIL import Image

    m = _seed_mask()
    grey = np.where(m, 255, 0).astype(np.uint8)
    im_l = Image.fromarray(grey)
    im_1 = im_l.convert("1")
    im_rgba = Image.fromarray(np.dstack([grey, grey, grey, np.where(m, 255, 0).astype(np.uint8)]))
    im_16 = Image.fromarray(np.where(m, 60000, 0).astype(np.uint16))
    im_p = im_l.convert("P")
    ring = [[2, 2], [20, 2], [20, 14], [11, 18], [2, 14], [2, 2]]
    hole = [[8, 6], [12, 6], [12, 10], [8, 10], [8, 6]]
    square = [[30, 0], [36, 0], [36, 6], [30, 6], [30, 0]]
    polygon = {"type": "Polygon", "coordinates": [ring, hole]}
    multi = {"type": "MultiPolygon", "coordinates": [[ring, hole], [square]]}
    collection = {
        "type": "FeatureCollection",
        "features": [
            {"type": "Feature", "id": "a", "properties": {"name": "x"}, "geometry": polygon},
            {"type": "Feature", "properties": None, "geometry": multi},
        ],
    }
    svg_ns = 'xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"'
    svg_glyph = (
        f'<?xml version="1.0" encoding="UTF-8"?>\n<svg {svg_ns} viewBox="0 0 40 24">'
        '<g transform="translate(2 1) scale(1.1)"><path fill-rule="evenodd" '
        'd="M2 2 H20 V14 L11 18 L2 14 Z M8 6 C12 6 12 6 12 10 Q10 12 8 10 Z"/></g>'
        '<circle cx="33" cy="4" r="3" transform="rotate(10 33 4)"/>'
        '<path d="M30 10 h4 v4 z" fill="none" stroke="black"/></svg>'
    )
    svg_shapes = (
        f'<svg {svg_ns} width="80mm" height="48mm" viewBox="0 0 40 24">'
        '<defs><rect id="r" width="3" height="2" rx="0.5"/></defs>'
        '<use xlink:href="#r" x="30" y="2"/><use href="#r" x="30" y="8"/>'
        '<ellipse cx="10" cy="12" rx="8" ry="5" transform="skewX(10)"/>'
        '<polyline points="20,2 28,2 28,10"/>'
        '<svg x="18" y="14" width="8" height="8" viewBox="0 0 1 1">'
        '<polygon points="0,0 1,0 0.5,1"/></svg>'
        '<path d="M2 20 A3 3 0 1 1 8 20 A3 3 0 1 1 2 20 Z" style="fill:#800"/></svg>'
    )
    wkt_ring = ", ".join(f"{x} {y}" for x, y in ring)
    wkt_hole = ", ".join(f"{x} {y}" for x, y in hole)
    wkt_square = ", ".join(f"{x} {y}" for x, y in square)
    return {
        "png": [
            _image_bytes(im_l, "PNG"),
            _image_bytes(im_1, "PNG"),
            _image_bytes(im_rgba, "PNG"),
            _image_bytes(im_16, "PNG"),
        ],
        "gif": [_image_bytes(im_p, "GIF"), _image_bytes(im_1, "GIF")],
        "tiff": [
            _image_bytes(im_l, "TIFF"),
            _image_bytes(im_l, "TIFF", compression="tiff_lzw"),
            _image_bytes(Image.fromarray(m.astype(np.float32)), "TIFF"),
        ],
        "bmp": [_image_bytes(im_l, "BMP"), _image_bytes(im_l.convert("RGB"), "BMP")],
        "jpeg": [_image_bytes(im_l, "JPEG", quality=90)],
        "npy": [
            _npy_bytes(m),
            _npy_bytes(grey),
            _npy_bytes(m.astype(np.float32).T.copy(order="F")),
            _npy_bytes(m, version=(2, 0)),
        ],
        "geojson": [
            json.dumps(polygon).encode(),
            json.dumps({"type": "Feature", "properties": {}, "geometry": multi}).encode(),
            json.dumps(collection, indent=1).encode(),
        ],
        "wkt": [
            f"POLYGON (({wkt_ring}), ({wkt_hole}))".encode(),
            f"SRID=4326;MULTIPOLYGON ((({wkt_ring}), ({wkt_hole})), (({wkt_square})))".encode(),
        ],
        "svg": [svg_glyph.encode(), svg_shapes.encode()],
    }


# --- mutations ----------------------------------------------------------------------------

_INTERESTING = [
    b"\x00",
    b"\xff",
    b"\x7f",
    b"\x80",
    b"\x00\x00",
    b"\xff\xff",
    b"\xff\xff\xff\x7f",
    b"\x00\x00\x00\x80",
    b"\xff\xff\xff\xff",
    b"\x00\x00\x01\x00",
]
_TOKENS = [
    b"1e308",
    b"-1e308",
    b"1e400",
    b"NaN",
    b"nan",
    b"inf",
    b"-",
    b"0",
    b"999999999999",
    b"0.0000000001",
    b",",
    b"[",
    b"]",
    b"{",
    b"}",
    b'"',
    b"null",
    b"(",
    b")",
    b"EMPTY",
    b"Z",
    b"POLYGON",
    b"GEOMETRYCOLLECTION",
    b'"type"',
    b'"Point"',
    b'"coordinates"',
    b"\xc3",
    b"\x00",
]
#: Extra tokens for XML (SVG) text.
_XML_TOKENS = [
    b"<",
    b">",
    b"/>",
    b"&",
    b"&amp;",
    b"&x;",
    b"<!ENTITY a 'b'>",
    b"<!DOCTYPE svg [<!ENTITY a 'aa'>]>",
    b"<g>",
    b"</g>",
    b'<use href="#r"/>',
    b'transform="scale(1e308)"',
    b'fill="none"',
    b'fill-rule="evenodd"',
    b"]]>",
    b"A1 1 0 1 1",
]


def mutate(data, rng, *, text=False, corpus=(), tokens=()):
    """Return a mutated copy of `data` (bytes), using the numpy Generator `rng`.

    Parameters
    ----------
    data : bytes
        The file to mutate.
    rng : numpy.random.Generator
        The only source of randomness.
    text : bool, optional
        Also use token-level mutations meant for JSON and WKT text.
    corpus : sequence of bytes, optional
        Other files of the same format, for splicing.
    tokens : sequence of bytes, optional
        More tokens to insert (with `text`), for one format.
    """
    pool = _TOKENS + list(tokens)
    out = bytearray(data)
    for _ in range(int(rng.integers(1, 5))):
        n = len(out)
        op = int(rng.integers(0, 10 if text else 8))
        pos = int(rng.integers(0, n)) if n else 0
        if op == 0 and n:  # flip one bit
            out[pos] ^= 1 << int(rng.integers(0, 8))
        elif op == 1 and n:  # a random byte
            out[pos] = int(rng.integers(0, 256))
        elif op == 2:  # insert random bytes
            out[pos:pos] = rng.integers(0, 256, int(rng.integers(1, 9)), dtype=np.uint8).tobytes()
        elif op == 3 and n:  # delete a run
            del out[pos : pos + int(rng.integers(1, 17))]
        elif op == 4 and n:  # copy a chunk elsewhere
            a = int(rng.integers(0, n))
            chunk = out[a : a + int(rng.integers(1, 65))]
            out[pos:pos] = chunk
        elif op == 5 and n:  # truncate
            del out[int(rng.integers(0, n)) :]
        elif op == 6:  # overwrite with an interesting integer
            value = _INTERESTING[int(rng.integers(0, len(_INTERESTING)))]
            out[pos : pos + len(value)] = value
        elif op == 7 and corpus:  # splice with another file of the same format
            other = corpus[int(rng.integers(0, len(corpus)))]
            cut = int(rng.integers(0, len(other))) if other else 0
            out = out[:pos] + bytearray(other[cut:])
        elif op == 8:  # text: insert a token
            token = pool[int(rng.integers(0, len(pool)))]
            out[pos:pos] = token
        elif op == 9 and n:  # text: replace a number by a token
            digits = [i for i in range(n) if 48 <= out[i] <= 57]
            if digits:
                i = digits[int(rng.integers(0, len(digits)))]
                j = i
                while j < n and (48 <= out[j] <= 57 or out[j] == 46):
                    j += 1
                out[i:j] = _TOKENS[int(rng.integers(0, 10))]
    return bytes(out)


# --- running one input ---------------------------------------------------------------------


class _Timeout(BaseException):
    """Raised by the alarm: derives from BaseException so no reader can swallow it."""


def _on_alarm(signum, frame):
    raise _Timeout


@contextlib.contextmanager
def time_limit(seconds):
    """Raise ``_Timeout`` in the main thread after `seconds` (Linux, main thread only)."""
    previous = signal.signal(signal.SIGALRM, _on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _where(exc):
    """The innermost frame of the traceback, as ``file:line``, for grouping findings."""
    tb = traceback.extract_tb(exc.__traceback__)
    if not tb:
        return "?"
    frame = tb[-1]
    return f"{pathlib.Path(frame.filename).name}:{frame.lineno}"


def _library_warnings():
    """The warning classes medial_denoise defines (messages to the user, not findings)."""
    import medial_denoise.boundary
    import medial_denoise.errors

    return [
        obj
        for module in (medial_denoise.errors, medial_denoise.boundary)
        for obj in vars(module).values()
        if isinstance(obj, type) and issubclass(obj, Warning)
    ]


def run_one(path, *, seconds=20.0):
    """Read `path` and denoise every shape; return ``(outcome, detail)``.

    ``outcome`` is ``'ok'`` (every shape denoised), ``'refused'`` (a MedialDenoiseError: the
    intended answer to a damaged file), or ``'finding'``; ``detail`` is the error class name
    for a refusal, and for a finding a one-line key ``"Type at file:line: message"``.
    """
    import medial_denoise as md
    from medial_denoise.io import read_inputs

    try:
        with warnings.catch_warnings():
            # A warning of the library itself is a message to the user; a foreign one
            # (numpy, shapely, Pillow) reaching the user is a finding.
            warnings.simplefilter("error")
            for category in _library_warnings():
                warnings.simplefilter("ignore", category)
            with time_limit(seconds):
                for shape in read_inputs(path):
                    md.denoise(shape.data, threshold=THRESHOLD)
    except md.MedialDenoiseError as exc:
        return "refused", type(exc).__name__
    except _Timeout:
        return "finding", f"Timeout over {seconds:g} s"
    except Exception as exc:  # everything else is what the fuzzer looks for
        # Numbers vary between inputs of one class: group without them.
        message = re.sub(r"\d+", "N", " ".join(str(exc).split()))[:100]
        return "finding", f"{type(exc).__name__} at {_where(exc)}: {message}"
    return "ok", ""


@contextlib.contextmanager
def address_space_cap(extra_bytes):
    """Cap the address space at the current size plus `extra_bytes` (restored on exit).

    A reader that believes a tiny file claiming a huge size then fails with MemoryError
    (a finding) instead of eating the machine.
    """
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    with open("/proc/self/statm") as fh:
        current = int(fh.read().split()[0]) * resource.getpagesize()
    cap = current + int(extra_bytes)
    if hard != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def _worker(conn, seconds, memory_bytes):
    with address_space_cap(memory_bytes):
        while (path := conn.recv()) is not None:
            conn.send(run_one(pathlib.Path(path), seconds=seconds))


class Runner:
    """Run inputs in a forked worker process that is killed and replaced when it hangs.

    The alarm of :func:`run_one` cannot interrupt a long call inside C code (Qhull, GEOS,
    a decoder); the parent waits `seconds` plus a margin and then kills the worker. A worker
    that dies (a segfault) is a finding too. The worker's address space is capped at its
    size plus `memory_bytes`.
    """

    def __init__(self, *, seconds=20.0, memory_bytes=2 * 2**30):
        import multiprocessing

        self._ctx = multiprocessing.get_context("fork")
        self.seconds = seconds
        self.memory_bytes = memory_bytes
        self.hard_timeout = 1.5 * seconds + 5
        self._start()

    def _start(self):
        self._conn, child = self._ctx.Pipe()
        self._proc = self._ctx.Process(
            target=_worker, args=(child, self.seconds, self.memory_bytes), daemon=True
        )
        self._proc.start()

    def __call__(self, path):
        self._conn.send(str(path))
        try:
            if self._conn.poll(self.hard_timeout):
                return self._conn.recv()
        except EOFError:
            self._proc.join()
            code = self._proc.exitcode
            self._start()
            return "finding", f"Crash of the worker (exit code {code})"
        self._proc.kill()
        self._proc.join()
        self._start()
        return "finding", f"Hang over {self.hard_timeout:g} s (worker killed)"

    def close(self):
        self._conn.send(None)
        self._proc.join(timeout=10)
        if self._proc.is_alive():
            self._proc.kill()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def fuzz(
    executions,
    *,
    seed=0,
    kinds=KINDS,
    workdir=None,
    seconds=20.0,
    memory_bytes=2 * 2**30,
    progress=None,
):
    """Run `executions` mutated files, spread evenly over `kinds`; return a summary dict.

    The summary has ``executions``, ``outcomes`` (``{kind: Counter}``), ``findings``
    (``{key: (count, first_example_bytes, kind)}``), ``slowest`` (seconds, kind) and
    ``elapsed`` seconds.
    """
    corpus = seed_corpus()
    rng = np.random.default_rng(seed)
    outcomes = {k: collections.Counter() for k in kinds}
    findings = {}
    slowest = (0.0, "")
    start = time.perf_counter()
    with contextlib.ExitStack() as stack:
        if workdir is None:
            workdir = stack.enter_context(tempfile.TemporaryDirectory(prefix="fuzz-"))
        workdir = pathlib.Path(workdir)
        runner = stack.enter_context(Runner(seconds=seconds, memory_bytes=memory_bytes))
        for i in range(executions):
            kind = kinds[i % len(kinds)]
            seeds = corpus[kind]
            data = mutate(
                seeds[int(rng.integers(0, len(seeds)))],
                rng,
                text=kind in TEXT_KINDS,
                corpus=seeds,
                tokens=_XML_TOKENS if kind == "svg" else (),
            )
            path = workdir / f"input{EXTENSION[kind]}"
            path.write_bytes(data)
            t0 = time.perf_counter()
            outcome, detail = runner(path)
            dt = time.perf_counter() - t0
            if dt > slowest[0]:
                slowest = (dt, kind)
            outcomes[kind][outcome] += 1
            if outcome == "finding":
                if detail not in findings and progress:
                    print(f"  new finding [{kind}] at execution {i + 1}: {detail}", flush=True)
                count, example, _ = findings.get(detail, (0, data, kind))
                findings[detail] = (count + 1, example, kind)
            if progress and (i + 1) % progress == 0:
                print(f"  {i + 1} executions, {len(findings)} finding classes", flush=True)
    return {
        "executions": executions,
        "outcomes": outcomes,
        "findings": findings,
        "slowest": slowest,
        "elapsed": time.perf_counter() - start,
    }


# --- atheris --------------------------------------------------------------------------------


def run_atheris(kind, seconds, workdir):
    """Coverage-guided fuzzing of one format with atheris (stops at the first finding)."""
    import atheris

    with atheris.instrument_imports():
        import medial_denoise  # noqa: F401
        import medial_denoise.io  # noqa: F401

    corpus_dir = pathlib.Path(workdir) / f"corpus-{kind}"
    corpus_dir.mkdir(parents=True, exist_ok=True)
    for i, data in enumerate(seed_corpus()[kind]):
        (corpus_dir / f"seed{i}").write_bytes(data)
    path = pathlib.Path(workdir) / f"input{EXTENSION[kind]}"

    def one_input(data):
        path.write_bytes(data)
        outcome, detail = run_one(path)
        if outcome == "finding":
            raise RuntimeError(detail)

    atheris.Setup(
        [sys.argv[0], f"-max_total_time={int(seconds)}", "-rss_limit_mb=3000", str(corpus_dir)],
        one_input,
    )
    atheris.Fuzz()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--engine", choices=("mutate", "atheris"), default="mutate")
    parser.add_argument("--executions", type=int, default=20000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--kind", choices=KINDS, action="append", help="default: all")
    parser.add_argument("--seconds", type=float, default=300, help="atheris: total time")
    parser.add_argument("--memory-gb", type=float, default=2.0, help="address-space headroom")
    args = parser.parse_args(argv)
    kinds = tuple(args.kind or KINDS)
    with tempfile.TemporaryDirectory(prefix="fuzz-") as workdir:
        if args.engine == "atheris":
            with address_space_cap(args.memory_gb * 2**30):
                run_atheris(kinds[0], args.seconds, workdir)
            return 0
        summary = fuzz(
            args.executions,
            seed=args.seed,
            kinds=kinds,
            workdir=workdir,
            memory_bytes=args.memory_gb * 2**30,
            progress=max(1, args.executions // 10),
        )
    print(
        f"{summary['executions']} executions in {summary['elapsed']:.0f} s "
        f"(seed {args.seed}; slowest input {summary['slowest'][0]:.2f} s, "
        f"{summary['slowest'][1]})"
    )
    print(f"{'format':8} {'ok':>6} {'refused':>8} {'finding':>8}")
    for kind, counts in summary["outcomes"].items():
        print(f"{kind:8} {counts['ok']:6} {counts['refused']:8} {counts['finding']:8}")
    findings = summary["findings"]
    print(f"{len(findings)} finding classes")
    out_dir = pathlib.Path(os.environ.get("FUZZ_FINDINGS_DIR", "fuzz-findings"))
    for n, (key, (count, example, kind)) in enumerate(sorted(findings.items())):
        print(f"  {count:6} x [{kind}] {key}")
        out_dir.mkdir(exist_ok=True)
        (out_dir / f"finding{n}{EXTENSION[kind]}").write_bytes(example)
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())

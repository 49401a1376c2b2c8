"""The viewer's HTTP server: the page, its script and a JSON API, nothing else.

Routes (``GET`` and ``HEAD`` only):

- ``/`` (or ``/index.html``): the page; ``/page.js``: its script (package data);
- ``/api/inputs``: the inputs served, ``[{index, name, kind, source}]``;
- ``/api/options``: the defaults of a view's options (the library's), their choices and the
  options a restoration rule pins, :func:`.params.defaults_document`; the page sets its
  controls from it (and greys out the pinned ones);
- ``/api/result?input=I&...``: the axis JSON document of a view (schema
  ``medial-denoise/axis/2``, :func:`medial_denoise.io.axis_to_json`) plus ``axis_id``,
  ``counts``, ``y_down`` (true for an SVG input: the page draws it y down) and ``command``
  (the command line computing the same result, :func:`.command.command_line`, with
  ``--planar`` when the server was made with ``planar=True``); with
  ``compact=1`` only the statuses (:func:`.session.compact_document`) plus ``command``.
  The query is described in :mod:`.params`;
- ``/api/download?input=I&format=F&...``: one output file of the view, made by the same
  writers as the command line (``F`` one of :data:`medial_denoise.io.FORMATS`), sent as an
  attachment named ``NAME`` plus the format's suffix.

Every other path is a 404: no path is ever mapped to a file, so ``..``, encoded or absolute
paths cannot reach one. Errors are JSON ``{"error": message}`` with a 4xx status (500 for a
bug, with a fixed message); no traceback is ever sent. With a loopback address the ``Host``
header must name the server, which stops DNS-rebinding pages from reading the API.
"""

from __future__ import annotations

import json
import logging
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from urllib.parse import urlsplit

from ..errors import MedialDenoiseError
from .command import command_line
from .params import (
    ViewerRequestError,
    defaults_document,
    parse_download_query,
    parse_result_query,
)
from .session import Session, compact_document, counts

__all__ = ["make_server"]

logger = logging.getLogger("medial_denoise.viewer")

_ASSETS = {
    "/": ("page.html", "text/html; charset=utf-8"),
    "/index.html": ("page.html", "text/html; charset=utf-8"),
    "/page.js": ("page.js", "text/javascript; charset=utf-8"),
}
_LOOPBACK = ("127.0.0.1", "localhost", "::1")


def _asset(name):
    return resources.files(__package__).joinpath(name).read_bytes()


class _Handler(BaseHTTPRequestHandler):
    """Answer one request; the server holds the :class:`Session`."""

    server_version = "medial-denoise-viewer"
    sys_version = ""

    def log_message(self, format, *args):  # noqa: A002 - the base class's signature
        logger.debug("%s %s", self.address_string(), format % args)

    def _send(self, status, body, content_type="application/json", *, attachment=None):
        self.send_response(status)
        self.send_header("Content-Type", content_type)
        if attachment is not None:
            self.send_header("Content-Disposition", f'attachment; filename="{attachment}"')
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        # img-src data: for the page's empty icon, without which browsers ask for
        # /favicon.ico and log its 404 as a console error
        self.send_header(
            "Content-Security-Policy",
            "default-src 'self'; style-src 'self' 'unsafe-inline'; connect-src 'self'; "
            "img-src 'self' data:",
        )
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, status, obj):
        self._send(status, json.dumps(obj, allow_nan=False).encode())

    def send_error(self, code, message=None, explain=None):
        """Answer an error as JSON (never the default HTML page)."""
        self.close_connection = True
        try:
            self._json(code, {"error": message or self.responses.get(code, ("error",))[0]})
        except OSError:  # the client went away
            pass

    def _host_ok(self):
        host = self.server.server_address[0]
        if host not in _LOOPBACK:
            return True
        given = (self.headers.get("Host") or "").strip().lower()
        name = given.rsplit(":", 1)[0] if not given.endswith("]") else given
        return name.strip("[]") in _LOOPBACK

    def do_HEAD(self):  # noqa: N802 - the base class's naming
        """Answer a HEAD request like a GET, without the body."""
        self.do_GET()

    def do_GET(self):  # noqa: N802 - the base class's naming
        """Answer a GET request."""
        try:
            self._route()
        except ViewerRequestError as exc:
            self._json(exc.status, {"error": str(exc)})
        except MedialDenoiseError as exc:
            self._json(422, {"error": " ".join(str(exc).split())})
        except (BrokenPipeError, ConnectionResetError):  # the page moved on: nobody to answer
            logger.debug("viewer: client went away during %r", self.path[:200])
        except Exception:  # a bug: log it here, never show it to the client
            logger.exception("viewer: internal error on %r", self.path[:200])
            self._json(500, {"error": "internal error (see the server's log)"})

    def _not_allowed(self):
        self._json(405, {"error": f"method {self.command} not allowed"})

    do_POST = do_PUT = do_DELETE = do_PATCH = do_OPTIONS = _not_allowed

    def _route(self):
        if not self._host_ok():
            raise ViewerRequestError("unexpected Host header", 403)
        parts = urlsplit(self.path)
        path = parts.path
        if path in _ASSETS:
            name, content_type = _ASSETS[path]
            self._send(200, _asset(name), content_type)
        elif path == "/api/inputs":
            self._json(200, self.server.session.describe())
        elif path == "/api/options":
            self._json(200, defaults_document())
        elif path == "/api/result":
            self._result(parts.query)
        elif path == "/api/download":
            self._download(parts.query)
        else:
            raise ViewerRequestError("not found", 404)

    def _result(self, query):
        from ..io import axis_to_json

        session = self.server.session
        index, view, compact = parse_result_query(query, len(session.shapes))
        result, axis_id = session.result(index, view)
        shape = session.shapes[index]
        command = command_line(
            view, shape.source, planar=self.server.planar, read_args=_read_args(self, shape)
        )
        if compact:
            self._json(200, {**compact_document(result, axis_id), "command": command})
            return
        doc = axis_to_json(
            result, properties=shape.properties, source=shape.source or None, crs=shape.crs
        )
        doc["axis_id"] = axis_id
        doc["counts"] = counts(result)
        doc["y_down"] = shape.reader == "svg"  # SVG user coordinates point down, as drawn
        doc["command"] = command
        self._json(200, doc)

    def _download(self, query):
        from ..io.outputs import _CONTENT_TYPES, SUFFIXES, _grid, _render

        session = self.server.session
        index, view, fmt = parse_download_query(query, len(session.shapes))
        result, _ = session.result(index, view)
        shape = session.shapes[index]
        body = _render(fmt, result, shape, _grid(result, shape))
        name = "".join(c if c.isalnum() or c in "-_." else "_" for c in shape.name)
        self._send(200, body, _CONTENT_TYPES[fmt], attachment=f"{name}{SUFFIXES[fmt]}")


def _read_args(handler, shape):
    """The reading options of `shape`'s command line: the server's, and maybe ``--split``.

    ``--split`` for a feature of a file with several: its downloads are the per-feature
    files ``--split`` writes (``STEM.ID.axis.geojson``, ``STEM.ID.gpkg``), not the file's
    collected ones.
    """
    import pathlib

    from ..cli._collect import VECTOR_READERS

    args = handler.server.read_args
    feature = shape.reader in VECTOR_READERS and shape.name != pathlib.Path(shape.source).stem
    return (*args, "--split") if feature and shape.source else args


class _Server(ThreadingHTTPServer):
    daemon_threads = True

    def __init__(self, address, session, planar, read_args):
        self.session = session
        self.planar = planar
        self.read_args = read_args
        super().__init__(address, _Handler)


def make_server(shapes, *, host="127.0.0.1", port=0, planar=False, read_args=()):
    """Make (without starting) a viewer server for some input shapes.

    Parameters
    ----------
    shapes : sequence of medial_denoise.io.InputShape
        The inputs served, addressed by index, as they are to be computed (a lon/lat input
        already in its local projection, :func:`medial_denoise.geo.localize.localize`,
        unless `planar`).
    host : str, optional
        Address to bind (default the loopback address).
    port : int, optional
        Port; 0 (default) picks a free one.
    planar : bool, optional
        The shapes' longitude and latitude were left as plain degrees (``view --planar``):
        the command lines shown say ``--planar``.
    read_args : sequence of str, optional
        The command-line options the shapes were read with (``view --labels``, ``--layer``,
        ``--foreground``, ``--level``...): the command lines shown repeat them.

    Returns
    -------
    http.server.ThreadingHTTPServer
        Call ``serve_forever()``; ``server.server_address`` holds the bound port.

    Examples
    --------
    >>> import numpy as np
    >>> from medial_denoise.io import InputShape
    >>> mask = np.zeros((20, 30), dtype=bool)
    >>> mask[5:15, 5:25] = True
    >>> server = make_server([InputShape("box", mask, "mask")])
    >>> server.server_address[0]
    '127.0.0.1'
    >>> server.server_close()
    """
    return _Server((host, port), Session(shapes), bool(planar), tuple(map(str, read_args)))

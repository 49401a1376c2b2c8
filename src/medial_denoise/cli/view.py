"""``medial-denoise view INPUT...``: choose the threshold on a local web page.

The inputs are read once (each feature of a GeoJSON is an input of its own, and each label
of a label image with ``--labels``), lon/lat ones computed in metres in their local
projection as ``denoise`` does, or in plain degrees with ``--planar``. ``--planar``,
``--labels``, ``--layer`` and ``--id-field`` are the very options of ``denoise``, and the
page's command line repeats them (and ``--foreground``, ``--level``) when given. The
server binds the loopback address unless ``--host`` says otherwise, prints its URL as the
first line on stdout, opens a browser unless ``--no-browser``, and serves until Ctrl-C
(exit 0).
An unreadable input is reported on stderr and left out; with none left the exit status is 1.
"""

from __future__ import annotations

import logging

import click

from ..io.read_image import FOREGROUNDS
from .denoise import denoise_command
from .options import LevelType, verbosity, verbosity_options

__all__ = ["view_command"]

logger = logging.getLogger("medial_denoise.cli")


def _read(inputs, foreground, level, *, planar=False, **read):
    """The shapes of `inputs`, lon/lat ones in their local projection unless `planar`.

    `read` holds the other keywords of :func:`~medial_denoise.io.read_inputs` (``labels``,
    ``layer``, ``id_field``).
    """
    from ..errors import MedialDenoiseError
    from ..geo.localize import check_projection, localize
    from ..io import read_inputs

    shapes = []
    for path in inputs:
        try:
            items = read_inputs(path, foreground=foreground, level=level, errors="keep", **read)
            check_projection(path, items, planar=planar)
        except MedialDenoiseError as exc:
            message = str(exc).removeprefix(f"{path}: ")
            click.echo(f"medial-denoise view: {path}: {message}", err=True)
            continue
        for item in items:
            try:
                if item.error is not None:
                    raise item.error
                shapes.append(localize(item, planar=planar))
            except MedialDenoiseError as exc:
                click.echo(f"medial-denoise view: {item.name}: {exc}", err=True)
    return shapes


@click.command("view")
@click.argument("inputs", nargs=-1, required=True, type=click.Path(path_type=str))
@click.option(
    "--host",
    default="127.0.0.1",
    show_default=True,
    help="Address to bind; anything but the loopback address exposes the inputs (warns).",
)
@click.option(
    "--port",
    type=click.IntRange(0, 65535),
    default=0,
    show_default=True,
    help="Port to listen on; 0 picks a free one.",
)
@click.option("--no-browser", is_flag=True, help="Do not open a web browser.")
@click.option(
    "--foreground",
    type=click.Choice(FOREGROUNDS),
    default="auto",
    show_default=True,
    help="Which pixels of an image are the object (as for 'denoise').",
)
@click.option("--level", type=LevelType(), default=None, help="Grey-level threshold of images.")
@verbosity_options
@click.pass_obj
def view_command(
    obj, inputs, host, port, no_browser, foreground, level, planar, labels, layer, id_field,
    sub_verbose, sub_quiet,
):  # fmt: skip
    """Open a page to choose the threshold of INPUT files interactively."""
    verbosity(obj, sub_verbose, sub_quiet)
    from ..viewer import make_server

    read = {"labels": labels, "layer": layer, "id_field": id_field}
    shapes = _read(inputs, foreground, level, planar=planar, **read)
    if not shapes:
        raise click.ClickException("no input could be read")
    if host not in ("127.0.0.1", "localhost", "::1"):
        logger.warning("serving on %s: anyone who can reach it can see the inputs", host)
    try:
        server = make_server(
            shapes, host=host, port=port, planar=planar,
            read_args=_read_args(foreground, level, **read),
        )  # fmt: skip
    except OSError as exc:
        raise click.ClickException(f"cannot listen on {host}:{port}: {exc.strerror}") from None
    bound_port = server.server_address[1]
    shown = f"[{host}]" if ":" in host else host
    url = f"http://{shown}:{bound_port}/"
    click.echo(url)
    if not no_browser:
        import webbrowser

        webbrowser.open(url)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        click.echo("medial-denoise view: stopped", err=True)
    finally:
        server.server_close()


def _read_args(foreground, level, *, labels, layer, id_field):
    """The ``denoise`` options that read the inputs as the viewer did, for its command line."""
    from ..viewer.command import number_text

    args = []
    if foreground != "auto":
        args += ["--foreground", foreground]
    if level is not None:
        args += ["--level", level if level == "otsu" else number_text(level)]
    if labels:
        args.append("--labels")
    if layer is not None:
        args += ["--layer", layer]
    if id_field is not None:
        args += ["--id-field", id_field]
    return tuple(args)


# ``--planar``, ``--labels``, ``--layer``, ``--id-field``: the very options of ``denoise``
# (one definition, one meaning), after --level.
_at = next(i for i, p in enumerate(view_command.params) if p.name == "level") + 1
for _name in ("id_field", "layer", "labels", "planar"):
    view_command.params.insert(_at, next(p for p in denoise_command.params if p.name == _name))

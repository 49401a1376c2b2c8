"""``medial-denoise denoise INPUT...``: denoise files of masks or polygons.

Each input file is read with :func:`medial_denoise.io.read_inputs` (one file may hold several
shapes, e.g. the features of a GeoJSON FeatureCollection), each shape is denoised on its own
with :func:`medial_denoise.denoise`, and its outputs are written with
:func:`medial_denoise.io.write_outputs`. A failing input is reported in one line on stderr and
the others are still processed; the exit status is then 1. Each feature of a GeoJSON file
succeeds or fails on its own. Ctrl-C stops with exit status 130 after listing the files
written so far.
"""

from __future__ import annotations

import logging
import os

import click

from ..boundary import DEFAULT_MAX_SAMPLES
from ..io.read_image import FOREGROUNDS
from ..options import CHAINS, CONNECTIVITIES, FOLLOWS, RESTORATIONS, SPREAD_AT, DenoiseOptions
from ._process import (
    Failures,
    Interrupted,
    captured_warnings,
    check_out_dir,
    denoise_and_write,
    distinct_inputs,
    progress,
    show_progress,
    spare_input,
    unique_name,
)
from .options import (
    LevelType,
    OptionalPositiveFloatType,
    PositiveFloatType,
    PositiveIntType,
    formats_option,
    out_dir_option,
    threshold_option,
    verbosity,
    verbosity_options,
    warn_small_area,
)

__all__ = ["denoise_command"]

logger = logging.getLogger("medial_denoise.cli")


@click.command("denoise")
@click.argument("inputs", nargs=-1, required=True, type=click.Path(path_type=str))
@threshold_option()
@click.option(
    "--no-restore",
    "restore",
    flag_value=False,
    default=True,
    help="Prune only: skip feature restoration.",
)
@click.option(
    "--spacing",
    type=PositiveFloatType(),
    default=None,
    help=(
        "Boundary sample spacing in input units (default: 1 pixel for images, "
        "sqrt(area)/100 of each object for polygons)."
    ),
)
@click.option(
    "--tolerance",
    type=PositiveFloatType(allow_zero=True),
    default=DenoiseOptions.tolerance,
    show_default=True,
    help=(
        "Slack on the largest gradient when restoring features: 0 is the paper's rule (keeps "
        "less noise, stops shorter of corners); larger reaches more corners."
    ),
)
@click.option(
    "--restoration",
    type=click.Choice(RESTORATIONS),
    default=DenoiseOptions.restoration,
    show_default=True,
    help=(
        "How a regrown chain is tested: on the gradient averaged from its end node, stopping "
        "where circles grow (average), segment by segment (segment), or the paper's rule "
        "exactly (paper: segment test, tolerance 0, chains from end nodes only, no slope "
        "ceiling, no spread test, no limb test)."
    ),
)
@click.option(
    "--chains",
    type=click.Choice(CHAINS),
    default=DenoiseOptions.chains,
    show_default=True,
    help=(
        "Regrow chains from end nodes only, or from every kept node with a pruned child "
        "(all), or all with side chains tested against gmax scaled by their departure angle "
        "(departure)."
    ),
)
@click.option(
    "--follow",
    type=click.Choice(FOLLOWS),
    default=DenoiseOptions.follow,
    show_default=True,
    help="The child a regrown chain follows: the smoothest (the paper's) or the heaviest.",
)
@click.option(
    "--min-gain",
    type=PositiveFloatType(allow_zero=True),
    default=DenoiseOptions.min_gain,
    show_default=True,
    help=(
        "Drop restored chains whose circles reach no more than this many sample spacings "
        "beyond their end node's circle (they add nothing to the shape)."
    ),
)
@click.option(
    "--ligature",
    type=OptionalPositiveFloatType(),
    default=DenoiseOptions.ligature,
    show_default=True,
    help=(
        "Reject restored chains whose circles shrink, over about one radius from where they "
        "start, at a slope above this (1: sliding along a flat boundary; 0.71: a right-angle "
        "corner); 'none': no chain rejected this way."
    ),
)
@click.option(
    "--max-slope",
    type=OptionalPositiveFloatType(),
    default=DenoiseOptions.max_slope,
    show_default=True,
    help=(
        "Ceiling of gmax + tolerance when testing a restored chain: circles that shrink "
        "faster than this from the chain's start are not restored (0.71: a right-angle "
        "corner); 'none': no ceiling."
    ),
)
@click.option(
    "--min-turn",
    type=PositiveFloatType(allow_zero=True),
    default=DenoiseOptions.min_turn,
    show_default=True,
    help=(
        "Degrees: restore a chain only when the boundary stretch it stands for turns the "
        "boundary by at least this much (0: no test)."
    ),
)
@click.option(
    "--min-spread",
    type=PositiveFloatType(allow_zero=True),
    default=DenoiseOptions.min_spread,
    show_default=True,
    help=(
        "Degrees: restore a chain only when the spokes from its anchor circle's centre to "
        "the two samples its pruned subtree hangs from spread by at least this much (0: no "
        "test)."
    ),
)
@click.option(
    "--spread-at",
    type=click.Choice(SPREAD_AT),
    default=DenoiseOptions.spread_at,
    show_default=True,
    help=(
        "Where the --min-spread test applies: at every link of a chain (a chain stops "
        "before a bump on a rounded end) or at its first link only."
    ),
)
@click.option(
    "--limb-length",
    type=OptionalPositiveFloatType(),
    default=DenoiseOptions.limb_length,
    show_default=True,
    help=(
        "Restore whole every pruned branch that reaches farther beyond the kept circle it "
        "hangs from than this times the square root of the threshold area (a limb, longer "
        "than it is wide: a prong, a toe); 'none': no branch restored this way."
    ),
)
@click.option(
    "--limb-ratio",
    type=PositiveFloatType(allow_zero=True),
    default=DenoiseOptions.limb_ratio,
    show_default=True,
    help=(
        "A limb (--limb-length) must also reach farther than this times the radius of the "
        "kept circle it hangs from (0: no such floor)."
    ),
)
@click.option(
    "--keep-specks",
    "remove_specks",
    flag_value=False,
    default=True,
    help="Keep objects smaller than the threshold (default: dropped as noise).",
)
@click.option(
    "--keep-holes",
    "fill_holes",
    flag_value=False,
    default=True,
    help="Keep holes smaller than the threshold (default: filled as noise).",
)
@click.option(
    "--connectivity",
    type=click.Choice([str(c) for c in CONNECTIVITIES]),
    default=str(DenoiseOptions.connectivity),
    show_default=True,
    help="Image objects: 2 joins diagonally touching pixels, 1 only edge neighbours.",
)
@click.option(
    "--foreground",
    type=click.Choice(FOREGROUNDS),
    default=FOREGROUNDS[0],
    show_default=True,
    help="Which pixels of an image are the object.",
)
@click.option(
    "--level",
    type=LevelType(),
    default=None,
    help=(
        "Images: the grey level from which a pixel is bright (e.g. 200 of 255), or 'otsu' "
        "(Otsu's threshold); default mid-grey. Not the pruning threshold."
    ),
)
@click.option(
    "--max-samples",
    type=PositiveIntType(),
    default=None,
    help=(
        f"Polygons: fail an input that needs more boundary samples than this "
        f"(default {DEFAULT_MAX_SAMPLES:,}, about 5 GB of memory)."
    ),
)
@click.option(
    "--labels",
    is_flag=True,
    default=False,
    help=(
        "Inputs are label images (PNG, TIFF, NPY): each distinct non-zero value N is one "
        "input, written as STEM.label-N."
    ),
)
@click.option(
    "--layer",
    default=None,
    metavar="NAME",
    help="The layer of a GeoPackage (or other multi-layer file) to read.",
)
@click.option(
    "--id-field",
    default=None,
    metavar="FIELD",
    help="Name each feature's outputs STEM.VALUE by this property (default: id or index).",
)
@click.option(
    "--split",
    is_flag=True,
    help=(
        "Write geojson and gpkg per feature (STEM.ID.axis.geojson) instead of once per "
        "input (STEM.centerlines.geojson, STEM.shapes.geojson, STEM.gpkg)."
    ),
)
@click.option(
    "--planar",
    is_flag=True,
    help=(
        "Use longitude and latitude as plain x, y (degrees) instead of computing each "
        "feature in metres in a local projection (GeoJSON, WKT with SRID=4326;, and layers "
        "in a geographic CRS)."
    ),
)
@out_dir_option(".")
@formats_option()
@verbosity_options
@click.pass_obj
def denoise_command(
    obj,
    inputs,
    threshold,
    restore,
    spacing,
    tolerance,
    restoration,
    chains,
    follow,
    min_gain,
    ligature,
    max_slope,
    min_turn,
    min_spread,
    spread_at,
    limb_length,
    limb_ratio,
    remove_specks,
    fill_holes,
    connectivity,
    foreground,
    level,
    max_samples,
    labels,
    layer,
    id_field,
    split,
    planar,
    out_dir,
    formats,
    sub_verbose,
    sub_quiet,
):
    """Denoise the medial axis of each shape in INPUT... and write the outputs.

    INPUT is an image (PNG, GIF, TIFF, BMP, JPEG), a NumPy .npy mask, a GeoJSON file (one
    result per feature), a GeoPackage, Shapefile or FlatGeobuf layer, a WKT file or an SVG
    drawing. For each shape STEM the outputs are STEM.mask.png, STEM.axis.json,
    STEM.axis.geojson, STEM.svg, STEM.figure.png, STEM.branches.csv and STEM.skeleton.png in
    --out-dir (see --formats). Longitude and latitude (GeoJSON, WKT with
    SRID=4326;, layers and GeoTIFFs in a geographic CRS) are computed in metres per feature
    unless --planar is given.

    \b
    Examples:
      medial-denoise denoise shapes/*.png --out-dir out
      medial-denoise denoise lakes.geojson --threshold 1% --formats axis,geojson
    """  # noqa: D301 - click's \b marker keeps the examples unwrapped
    from ..geo.localize import check_projection
    from ..io import read_inputs
    from ._collect import InputCollector, check_geo_formats

    level_of_detail = verbosity(obj, sub_verbose, sub_quiet)
    warn_small_area(threshold)
    show_bar = show_progress(level_of_detail)
    failures = Failures(verbosity=level_of_detail, clear_line=show_bar)
    kwargs = dict(
        threshold.as_kwargs(),
        restore=restore,
        spacing=spacing,
        tolerance=tolerance,
        restoration=restoration,
        chains=chains,
        follow=follow,
        min_gain=min_gain,
        ligature=ligature,
        max_slope=max_slope,
        min_turn=min_turn,
        min_spread=min_spread,
        spread_at=spread_at,
        limb_length=limb_length,
        limb_ratio=limb_ratio,
        remove_specks=remove_specks,
        fill_holes=fill_holes,
        connectivity=int(connectivity),
    )
    logger.info("options: %s", ", ".join(f"{k}={v!r}" for k, v in kwargs.items()))
    try:
        check_geo_formats(formats)
    except Exception as exc:  # the geo extra is missing: nothing is read or written
        failures.report("--formats", exc)
        click.get_current_context().exit(1)
    check_out_dir(out_dir)
    inputs = distinct_inputs(inputs, failures)
    used, written, n_shapes = set(), [], 0
    try:
        with progress(inputs, show=show_bar, label="Denoising") as bar:
            for path in bar:
                try:
                    with captured_warnings(failures, path):
                        shapes = read_inputs(
                            path,
                            foreground=foreground,
                            level=level,
                            errors="keep",
                            labels=labels,
                            layer=layer,
                            id_field=id_field,
                        )
                    check_projection(path, shapes, planar=planar)
                except Exception as exc:  # data error or bug: one line, then the next input
                    failures.report(path, exc)
                    continue
                collector = InputCollector(path, shapes, formats, split=split)
                for shape in shapes:
                    n_shapes += 1
                    if shape.error is not None:  # a feature that could not be read
                        failures.report(path, shape.error)
                        continue
                    label = path if len(shapes) == 1 else f"{path} [{shape.name}]"
                    bar.update(0, current_item=label)
                    logger.info("%s: %s read by the %s reader", label, shape.format, shape.reader)
                    name = unique_name(shape.name, used)
                    if name != shape.name:
                        failures.warn(
                            label, f"output name {shape.name!r} already used; writing {name!r}"
                        )
                    spared = spare_input(name, used, path, out_dir, collector.shape_formats)
                    if spared != name:
                        failures.warn(label, f"writing {spared!r}: {name!r} is the input's name")
                        name = spared
                    try:
                        with captured_warnings(failures, label):
                            written += denoise_and_write(
                                shape,
                                denoise_kwargs=kwargs,
                                out_dir=out_dir,
                                formats=collector.shape_formats,
                                name=name,
                                max_samples=max_samples,
                                on_result=collector.add,
                                planar=planar,
                            )
                    except Exception as exc:  # data error or bug: one line, then the next
                        failures.report(label, exc)
                try:
                    written += collector.write(out_dir, used)
                except Exception as exc:  # data error or bug: one line, then the next input
                    failures.report(path, exc)
    except KeyboardInterrupt:
        _list(written, level_of_detail)
        raise Interrupted(len(written)) from None
    _list(written, level_of_detail)
    logger.info(
        "%d input file(s), %d shape(s), %d failure(s), %d file(s) written to %s",
        len(inputs),
        n_shapes,
        failures.count,
        len(written),
        out_dir,
    )
    if failures.count:
        click.get_current_context().exit(1)


def _list(written, level_of_detail):
    """Print the written paths on stdout (not with ``-q``).

    As bytes: a name that is not UTF-8 is printed as it is on disk (for ``xargs``), where a
    text stream could not encode it.
    """
    if level_of_detail >= 0:
        for path in written:
            click.echo(os.fsencode(path))

"""``medial-denoise demo``: denoise the sample shapes shipped in the package.

The samples are built by :mod:`medial_denoise.samples`; every output format and the
four-panel figure of each are written to ``--out-dir``, and the figures' paths are printed.
"""

from __future__ import annotations

from pathlib import Path

import click

from ._process import (
    Failures,
    Interrupted,
    captured_warnings,
    check_out_dir,
    denoise_and_write,
    progress,
    show_progress,
)
from .options import (
    out_dir_option,
    threshold_option,
    verbosity,
    verbosity_options,
    warn_small_area,
)

__all__ = ["demo_command"]


@click.command("demo")
@out_dir_option("demo-output")
@threshold_option()
@verbosity_options
@click.pass_obj
def demo_command(obj, out_dir, threshold, sub_verbose, sub_quiet):
    """Run the method on the shipped sample shapes; write their default outputs and figures."""
    from ..io import DEFAULT_FORMATS
    from ..samples import SAMPLE_NAMES

    level_of_detail = verbosity(obj, sub_verbose, sub_quiet)
    warn_small_area(threshold)  # -t 0.005 is an area here too, not 0.5 %
    show_bar = show_progress(level_of_detail)
    failures = Failures(verbosity=level_of_detail, clear_line=show_bar)
    kwargs = threshold.as_kwargs()
    check_out_dir(out_dir)
    figures, n_files = [], 0
    try:
        with progress(SAMPLE_NAMES, show=show_bar, label="Demo") as bar:
            for name in bar:
                label = f"sample {name!r}"
                try:
                    with captured_warnings(failures, label):
                        written = denoise_and_write(
                            _sample_input(name),
                            denoise_kwargs=kwargs,
                            out_dir=out_dir,
                            formats=DEFAULT_FORMATS,
                        )
                except Exception as exc:  # data error or bug: one line, then the next sample
                    failures.report(label, exc)
                    continue
                n_files += len(written)
                figures += [p for p in written if Path(p).name.endswith(".figure.png")]
    except KeyboardInterrupt:
        raise Interrupted(n_files) from None
    if level_of_detail >= 0:
        click.echo(f"Wrote {n_files} files for {len(SAMPLE_NAMES)} sample shapes to {out_dir}/")
        click.echo("Figures (input axis | pruned | restored features | final shape):")
        for path in figures:
            click.echo(f"  {path}")
    if failures.count:
        click.get_current_context().exit(1)


def _sample_input(name):
    """Return sample `name` as an input shape, as if read from a file."""
    from ..io import InputShape
    from ..samples import load_sample

    mask = load_sample(name)
    mask.flags.writeable = False
    return InputShape(name, mask, "mask", {}, "sample", f"medial_denoise.samples:{name}", "")

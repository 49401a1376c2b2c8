"""The ``medial-denoise`` command group: ``--version``, ``-v/-q`` and the subcommands.

Usage errors (a bad option value, a missing argument) are printed on one line of stderr and
exit with status 2. Verbosity maps to the level of the ``medial_denoise`` logger: ``-q``
shows errors only, the default shows warnings, ``-v`` information (such as the reader used
for each input) and ``-vv`` debugging messages; ``-v``/``-q`` may also follow the
subcommand. Log records go to stderr through :func:`click.echo` as
``medial-denoise: LEVEL: message`` (lower case); a record logged with ``extra={"once": KEY}``
is shown only the first time for each KEY. Ctrl-C exits with status 130; SIGTERM (``kill``,
``timeout``) and SIGHUP (a closed terminal) take the same way out, with status 143 and 129. A
stream that cannot be written (stdout on a full disk) is one line of error, status 1.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import sys

import click

from ._process import LEVELS as _LEVELS
from .batch import batch_command
from .demo import demo_command
from .denoise import denoise_command
from .view import view_command

__all__ = ["main", "configure_logging"]


class _LowerCaseFormatter(logging.Formatter):
    """``medial-denoise: warning: message``: the level name in lower case."""

    def format(self, record):
        record.levelname_lower = record.levelname.lower()
        return super().format(record)


class _ClickHandler(logging.Handler):
    """Write log records to stderr with :func:`click.echo` (so test runners capture them)."""

    def __init__(self):
        super().__init__()
        self._once = set()

    def emit(self, record):
        once = getattr(record, "once", None)
        if once is not None:
            if once in self._once:
                return
            self._once.add(once)
        try:
            click.echo(self.format(record), err=True)
        except Exception:  # pragma: no cover - logging must never raise
            self.handleError(record)


def configure_logging(verbosity):
    """Send ``medial_denoise`` log records to stderr at the level of a verbosity count.

    Parameters
    ----------
    verbosity : int
        Number of ``-v`` minus number of ``-q``; clipped to ``[-1, 2]``.

    Returns
    -------
    callable
        Call it without arguments to restore the logger as it was (the command line does
        so when it ends, so that running it in-process leaves no trace).
    """
    logger = logging.getLogger("medial_denoise")
    handler = _ClickHandler()
    handler.setFormatter(_LowerCaseFormatter("medial-denoise: %(levelname_lower)s: %(message)s"))
    old_level = logger.level
    logger.addHandler(handler)
    logger.setLevel(_LEVELS[max(-1, min(2, verbosity))])

    def restore():
        logger.removeHandler(handler)
        logger.setLevel(old_level)

    return restore


_NO_ARGS_IS_HELP = getattr(click.exceptions, "NoArgsIsHelpError", ())

#: The signals that stop a command as Ctrl-C does: ``kill``, ``timeout`` and job schedulers
#: send SIGTERM, a closed terminal or SSH session SIGHUP. The exit status is 128 + the
#: signal's number (143, 129), as the shell reports a command killed by it.
STOP_SIGNALS = tuple(
    getattr(signal, name) for name in ("SIGTERM", "SIGHUP") if hasattr(signal, name)
)


class _Stopped:
    """A handler of :data:`STOP_SIGNALS` that raises KeyboardInterrupt, once.

    Ctrl-C's way out lists the files written and removes the staged ones; Python's default
    for these signals ends the process at once, silently, leaving the staged ``.tmp`` files.
    A signal ignored when the command starts (``nohup``) stays ignored; a second signal
    during the cleanup is ignored too.
    """

    def __init__(self):
        self.received = None

    def __call__(self, signum, frame):
        if self.received is None:
            self.received = signum
            signal.default_int_handler(signum, frame)  # Ctrl-C's: raises KeyboardInterrupt

    @contextlib.contextmanager
    def installed(self):
        """Handle the signals in the block (only the main thread can set a handler)."""
        previous = {}
        try:
            for signum in STOP_SIGNALS:
                if signal.getsignal(signum) is signal.SIG_DFL:
                    previous[signum] = signal.signal(signum, self)
        except ValueError:  # not the main thread (an embedding application's worker)
            pass
        try:
            yield
        finally:
            for signum, handler in previous.items():
                signal.signal(signum, handler)


def _silence_stdout():
    """Point a failed stdout at /dev/null, so the interpreter's last flush does not fail too."""
    with contextlib.suppress(AttributeError, ValueError, OSError):
        fd = os.open(os.devnull, os.O_WRONLY)
        os.dup2(fd, sys.stdout.fileno())
        os.close(fd)


class _Group(click.Group):
    """A click group that prints usage errors on one line of stderr (exit status 2)."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        """Run the command line; see :meth:`click.Command.main`."""
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, False, **extra)
        stopped = _Stopped()
        try:
            with stopped.installed():
                code = super().main(args, prog_name, complete_var, False, **extra)
        except _NO_ARGS_IS_HELP as exc:  # click >= 8.2: bare 'medial-denoise' shows the help
            exc.show()
            code = exc.exit_code
        except click.UsageError as exc:
            where = exc.ctx.command_path if exc.ctx is not None else "medial-denoise"
            message = " ".join(exc.format_message().split())
            click.echo(f"{where}: error: {message} (see '{where} --help')", err=True)
            code = exc.exit_code
        except click.ClickException as exc:
            if type(exc).show is click.ClickException.show:  # not click's "Error: ..."
                message = " ".join(exc.format_message().split())
                click.echo(f"medial-denoise: error: {message}", err=True)
            else:
                exc.show()
            code = exc.exit_code
        except click.Abort:  # Ctrl-C outside an input loop (click turns it into Abort)
            click.echo("medial-denoise: interrupted", err=True)
            code = 130
        except OSError as exc:  # a stream that cannot be written (stdout on a full disk)
            where = f"{exc.filename}: " if exc.filename else ""
            _silence_stdout()
            with contextlib.suppress(OSError):
                click.echo(f"medial-denoise: error: {where}{exc.strerror or exc}", err=True)
            code = 1
        if stopped.received is not None and code == 130:
            code = 128 + stopped.received
        from .._atomic import remove_staged

        remove_staged()  # a stop between two steps of a write left a staged file behind
        sys.exit(code if isinstance(code, int) else 0)


@click.group(
    "medial-denoise", cls=_Group, context_settings={"help_option_names": ["-h", "--help"]}
)
@click.version_option(package_name="medial-denoise", prog_name="medial-denoise")
@click.option("-v", "--verbose", count=True, help="More messages (-vv: debugging, tracebacks).")
@click.option("-q", "--quiet", count=True, help="Errors only; no progress bar.")
@click.pass_context
def main(ctx, verbose, quiet):
    """Remove noise from the medial axis of 2D shapes, keeping their sharp features.

    An implementation of Tam & Heidrich, "Feature-Preserving Medial Axis Noise Removal"
    (ECCV 2002). Run 'medial-denoise demo' to see it on the shipped sample shapes.
    """
    verbosity = verbose - quiet
    ctx.obj = {"verbosity": verbosity}
    ctx.call_on_close(configure_logging(verbosity))


main.add_command(denoise_command)
main.add_command(demo_command)
main.add_command(batch_command)
main.add_command(view_command)

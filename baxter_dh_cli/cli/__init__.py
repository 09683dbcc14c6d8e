"""The ``baxter-dh`` command: arguments -> library pipeline -> output; errors -> exit codes.

Exit codes: 0 ok, 1 conversion error, 2 bad usage, 3 verification above tolerance.
Only the result goes to stdout; messages, the summary table and errors go to stderr.
Heavy modules (numpy, yourdfpy, xacro) are imported inside the commands, not at start-up.
"""

from __future__ import annotations

import sys

import typer

from baxter_dh_cli import __version__
from baxter_dh_cli.cli import coercion
from baxter_dh_cli.cli.common import _say

app = typer.Typer(
    name="baxter-dh",
    cls=coercion.Group,
    add_completion=False,
    pretty_exceptions_enable=False,
    # Plain click help: rich's help layout costs ~0.1 s at every --help.
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
    help=(
        "Exact Denavit-Hartenberg tables from URDF/xacro, proven against the URDF's "
        "forward kinematics.\n\nExample: baxter-dh convert   (the bundled Baxter, left arm)"
    ),
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"baxter-dh {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """Exact Denavit-Hartenberg tables from URDF/xacro."""


from baxter_dh_cli.cli import calibrate as calibrate_cmd  # noqa: E402
from baxter_dh_cli.cli import chains as chains_cmd  # noqa: E402
from baxter_dh_cli.cli import compare as compare_cmd  # noqa: E402
from baxter_dh_cli.cli import convert as convert_cmd  # noqa: E402
from baxter_dh_cli.cli import urdf as urdf_cmd  # noqa: E402

# coercion.Command: plain option values coerced without importing pydantic (coercion.py says why).
app.command(cls=coercion.Command)(convert_cmd.convert)
app.command(cls=coercion.Command)(chains_cmd.chains)
app.command("compare", cls=coercion.Command)(compare_cmd.compare)
app.command("plot", cls=coercion.Command)(compare_cmd.plot)
app.command("calibrate", cls=coercion.Command)(calibrate_cmd.calibrate)
app.command("urdf", cls=coercion.Command)(urdf_cmd.urdf)


def main() -> None:
    """Console-script entry point: never shows a traceback."""
    import gc
    import os

    # The dependencies' imports (trimesh, scipy) allocate hundreds of thousands of objects, and
    # the default thresholds walk them again and again: ~0.15 s of a run. A short-lived
    # command collects rarely; the cycles it makes (xacro's DOM) are freed at exit anyway.
    gc.set_threshold(20_000, 50, 100)
    # typer coerces option values through pydantic, whose plugin loader scans the entry points
    # of every installed distribution when first used (~50 ms with many packages installed).
    # Nothing here uses pydantic plugins; typer itself disables them while it builds adapters.
    os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
    from baxter_dh_cli.errors import ConversionError

    _stop_on_sigterm()
    code = 0
    try:
        code = _run_app()
    except ConversionError as e:  # one that a command did not catch: still its one line
        _error(str(e))
        code = e.exit_code
    except BrokenPipeError:  # the reader left (| head): nothing more to say
        code = code or 1
    except RecursionError:
        _error("the input is nested too deeply to read")
        code = 1
    except MemoryError:
        _error("out of memory: the input or --samples is too large for this machine")
        code = 1
    except KeyboardInterrupt:
        _say("interrupted")
        code = 130
    except SystemExit as e:
        code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
        if not isinstance(e.code, (int, type(None))):
            _say(str(e.code))
    except Exception as e:  # a bug: still one line, and a way to report it
        _say(
            f"baxter-dh: internal error: {type(e).__name__}: {e} "
            f"(please report it with the command and input)"
        )
        code = 1
    _exit(code)


def _stop_on_sigterm() -> None:
    """SIGTERM (``kill``, a CI job cancelled) unwinds as Ctrl-C does: workers and the xacro child
    are ended and reaped, temporary files removed, nothing half-written left (exit 143)."""
    import signal

    def stop(signum, frame):
        raise SystemExit(128 + signum)

    try:
        signal.signal(signal.SIGTERM, stop)
    except ValueError:  # not the main thread (main() called from a library's thread)
        pass


def _run_app() -> int:
    """The app, with click's own usage errors printed here: through the terminal escaping."""
    # typer's click (vendored by typer >= 0.25, click itself before): found through typer
    click_exception = next(c for c in typer.BadParameter.__mro__ if c.__name__ == "ClickException")
    try:
        result = app(prog_name="baxter-dh", standalone_mode=False)
    except typer.Exit as e:
        return e.exit_code
    except typer.Abort:
        raise KeyboardInterrupt from None
    except click_exception as e:
        e.show(file=_EscapedLines())
        return e.exit_code
    return result if isinstance(result, int) else 0


class _EscapedLines:
    """A file for click's usage messages: each line through messages.printable."""

    def write(self, text: str) -> int:
        from baxter_dh_cli.messages import STREAM, printable

        STREAM.write("\n".join(printable(line) for line in text.split("\n")))
        return len(text)

    def flush(self) -> None:
        from baxter_dh_cli.messages import STREAM

        STREAM.flush()

    def isatty(self) -> bool:
        return False


def _error(message: str) -> None:
    from baxter_dh_cli.messages import Stderr

    Stderr().error(message)


def _exit(code: int) -> None:
    """Flush and leave without tearing the interpreter down.

    Every output file is closed (written atomically) by now; what is left is freeing the
    modules and objects of trimesh, scipy and xacro's DOM one by one, ~0.1 s of a run that
    changes nothing.
    """
    import os

    try:
        if sys.stdout is not None:  # None: started with stdout closed
            sys.stdout.flush()
    except (BrokenPipeError, ValueError):  # a closed pipe (| head): nothing more to say
        code = code or 0
    try:
        if sys.stderr is not None:
            sys.stderr.flush()
    except (OSError, ValueError):  # messages only: the exit code says how it went
        pass
    os._exit(code)

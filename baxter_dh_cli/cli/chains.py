"""``baxter-dh chains``: the chains a description holds, as a table or JSON."""

from __future__ import annotations

import sys

import typer

from baxter_dh_cli.cli.common import (
    _fail,
    _read_input,
    _usage,
    parse_xacro_args,
    sandbox_policy,
)
from baxter_dh_cli.cli.options import (
    AllowEnv,
    AllowPaths,
    NoSandbox,
    PackagePaths,
    XacroArgs,
)


def chains(
    input: str | None = typer.Argument(
        None, help="A .urdf or xacro file, - for stdin; none: the bundled Baxter."
    ),  # noqa: UP045
    arg: XacroArgs = (),
    package_path: PackagePaths = (),
    allow_path: AllowPaths = (),
    allow_env: AllowEnv = (),
    no_sandbox: NoSandbox = False,
    fmt: str = typer.Option("table", "--format", "-f", help="table or json."),
    srdf: str | None = typer.Option(  # noqa: UP045
        None, "--srdf", help="A MoveIt SRDF: its groups with a <chain> are named chains too."
    ),
) -> None:
    """List the leaf chains (root -> leaf), the arms (root -> where a hand branches) and the named chains.

    Example: baxter-dh chains robot.urdf

    Sandbox (on by default): a description reads files only inside the input's folder tree and
    its package folders, and no environment variables; --allow-path, --allow-env and
    --no-sandbox widen it (docs/security.md).
    """
    from baxter_dh_cli import listing
    from baxter_dh_cli.errors import ConversionError, OutputError

    if fmt not in ("table", "json"):
        raise _usage(f"-f {fmt}: chains prints table or json")
    xargs = parse_xacro_args(arg)
    policy = sandbox_policy(allow_path, allow_env, no_sandbox)
    try:
        path, stdin_text = _read_input([input] if input else [])
        found = listing.chains(path, xargs, package_path, stdin_text=stdin_text, sandbox=policy, srdf=srdf)
        if fmt == "json":
            import json

            from baxter_dh_cli.output import write_stdout

            write_stdout(json.dumps(found, indent=2) + "\n")
            return
        from baxter_dh_cli.output import stdout_is_terminal

        if sys.stdout is None or (not stdout_is_terminal() and _closed(sys.stdout)):
            raise OutputError("stdout is closed; give -f json > FILE")
        listing.print_table(found)
    except ConversionError as e:
        raise _fail(str(e), e.exit_code) from None


def _closed(stream) -> bool:
    try:
        return stream.closed
    except (AttributeError, ValueError):
        return True

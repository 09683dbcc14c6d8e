"""What every ``baxter-dh`` command shares: errors to stderr with their exit code, INPUT and
stdin, xacro arguments, the convention and the sandbox options.

cli.py and compare_cli.py both import this (neither imports the other). Only typer and the
standard library at start-up; messages and sandbox load inside the functions.
"""

from __future__ import annotations

import typer


def _fail(message: str, code: int) -> typer.Exit:
    from baxter_dh_cli.messages import Stderr

    Stderr().error(message)
    return typer.Exit(code)


def _usage(message: str) -> typer.Exit:
    return _fail(message, 2)


def check_convention(convention: str) -> None:
    """Usage error unless standard or modified (checked before any file is read)."""
    if convention not in ("standard", "modified"):
        raise _usage(f"--convention {convention}: use standard or modified")


def parse_xacro_args(values: list[str]) -> dict[str, str]:
    args = {}
    for raw in values or []:
        name, sep, value = raw.partition(":=")
        if not sep or not name:
            raise _usage(f"--arg '{raw}': expected NAME:=VALUE")
        args[name] = value
    return args


def _read_input(inputs: list[str] | None):
    inputs = list(inputs or [])
    if len(inputs) > 1:
        raise _usage("give one INPUT (several inputs need --out-dir)")
    path = inputs[0] if inputs else None
    stdin_text = None
    if path == "-":
        from baxter_dh_cli.source import load

        stdin_text = load.stdin_text()
    return path, stdin_text


def sandbox_policy(allow_path: list[str], allow_env: list[str], no_sandbox: bool):
    """The sandbox options -> sandbox.Sandbox; usage errors for a missing folder or a bad name."""
    import os

    from baxter_dh_cli.source.sandbox import NO_SANDBOX_NOTICE, Sandbox

    for folder in allow_path or []:
        if not folder or not os.path.exists(os.path.expanduser(folder)):
            raise _usage(f"--allow-path {folder}: no such file or folder")
    for name in allow_env or []:
        if not name or "=" in name or "\x00" in name:
            raise _usage(f"--allow-env {name!r}: expected the name of an environment variable")
    if no_sandbox:
        from baxter_dh_cli.messages import Stderr

        Stderr().line(NO_SANDBOX_NOTICE)
    return Sandbox(
        files=not no_sandbox, allow_paths=tuple(allow_path or ()), allow_env=tuple(allow_env or ())
    )


def _say(line: str) -> None:
    """One line to stderr, if there is a stderr to say it on."""
    from baxter_dh_cli.messages import Stderr

    Stderr().line(line)


def self_check_mode(value: str | None, no_self_check: bool) -> str:
    """--self-check all|poses|none (--no-self-check: none); a usage error for anything else."""
    from baxter_dh_cli.defaults import SELF_CHECK_MODES

    if no_self_check:
        if value not in (None, "none"):
            raise _usage(f"--no-self-check and --self-check {value} do not go together")
        return "none"
    if value is None:
        return "all"
    if value not in SELF_CHECK_MODES:
        raise _usage(f"--self-check {value}: use {', '.join(SELF_CHECK_MODES)}")
    return value

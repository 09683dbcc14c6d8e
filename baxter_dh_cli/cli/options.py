"""Options every command that reads a description shares: xacro arguments, packages, sandbox,
and the chain (a named one, or base and tip links).

Declared once as ``Annotated`` types, so ``convert``, ``chains``, ``compare`` and ``plot`` take
them with the same names, letters and help. Only typer is imported here (start-up stays light).
"""

from __future__ import annotations

from typing import Annotated

import typer

ARG_HELP = "xacro argument NAME:=VALUE (repeatable)."
PKG_HELP = "Where packages are: a folder searched for packages, or NAME=DIR (repeatable)."
ALLOW_PATH_HELP = (
    "Sandbox: also let the description read files under DIR (repeatable). By default it reads only "
    "inside the input's folder, its own package and the package folders (-p, ROS_PACKAGE_PATH, "
    "AMENT_PREFIX_PATH), symlinks and '..' resolved; standard input has no folder."
)
ALLOW_ENV_HELP = (
    "Sandbox: let $(env NAME) and $(optenv NAME) see this environment variable (repeatable). "
    "By default they see none: env is refused, optenv takes its default."
)
NO_SANDBOX_HELP = (
    "Let the description read any file this process can read (said on stderr). Expressions stay "
    "sandboxed and variables still need --allow-env."
)

XacroArgs = Annotated[list[str], typer.Option("--arg", "-a", help=ARG_HELP, metavar="NAME:=VALUE")]
PackagePaths = Annotated[
    list[str], typer.Option("--package-path", "-p", help=PKG_HELP, metavar="DIR|NAME=DIR")
]
AllowPaths = Annotated[list[str], typer.Option("--allow-path", help=ALLOW_PATH_HELP, metavar="DIR")]
AllowEnv = Annotated[list[str], typer.Option("--allow-env", help=ALLOW_ENV_HELP, metavar="NAME")]
NoSandbox = Annotated[bool, typer.Option("--no-sandbox", help=NO_SANDBOX_HELP)]
ChainName = Annotated[
    str | None, typer.Option("--chain", help="A named chain of a known robot (Baxter: left, right, head).")
]
BaseLink = Annotated[str | None, typer.Option("--base", help="Base link of the chain (default: the root).")]
TipLink = Annotated[str | None, typer.Option("--tip", help="Tip link of the chain.")]
SelfCheckMode = Annotated[
    str | None,
    typer.Option(
        "--self-check",
        metavar="all|poses|none",
        help="What exported scripts check when run: all (poses, and torques where the model has mass; "
        "default), poses (fkine only: RTB 9.10's rne cannot run in Octave) or none.",
    ),
]
NoSelfCheck = Annotated[bool, typer.Option("--no-self-check", help="The same as --self-check none.")]

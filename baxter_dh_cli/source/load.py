"""Read the input, expand xacro, parse the URDF: the entry point for every robot file.

The work is split by job: ``reading`` (regular files, size caps, UTF-8 text), ``sandbox``
(what a description may read: files inside its roots, environment variables by name),
``xacro_expand`` (xacro run under hooks, in a child process), ``xacro_sandbox`` (what an expression
may compute), ``xacro_limits`` (time, memory, recursion), ``urdfcheck`` (the strict URDF
check), ``urdfmodel`` (yourdfpy's dataclasses from the checked tree). yourdfpy (which pulls
trimesh) and xacro are imported inside the functions that need them, so that
``baxter-dh --help`` starts fast.
"""

from __future__ import annotations

import hashlib
import os
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

from baxter_dh_cli.errors import LimitError, URDFError, XacroError
from baxter_dh_cli.source import urdfcheck
from baxter_dh_cli.source.reading import MAX_INPUT_BYTES, decode, read_bytes, read_regular
from baxter_dh_cli.source.sandbox import Sandbox
from baxter_dh_cli.source.xacro import expand as xacro_expand
from baxter_dh_cli.source.xacro.limits import Limits
from baxter_dh_cli.source.xacro.sandbox import safe_eval as _safe_eval  # noqa: F401  (tests call it directly)

__all__ = [
    "BUNDLED_BAXTER",
    "MAX_INPUT_BYTES",
    "Sandbox",
    "Source",
    "decode",
    "expand",
    "load",
    "load_and_parse",
    "looks_like_xacro",
    "parse",
    "read_bytes",
    "read_regular",
    "stdin_text",
]

BUNDLED_BAXTER = Path(__file__).resolve().parents[1] / "robots" / "baxter" / "baxter.urdf.xacro"
XACRO_NS = "http://www.ros.org/wiki/xacro"
_XACRO_DECLARED = re.compile(r"xmlns:xacro\s*=")

# Bounds of one xacro expansion (read at each expansion, so they can be changed here). The
# bundled Baxter's takes ~20 ms, 8 macro calls, ~2 MiB; xacro spends ~0.1 ms per macro call
# (more when thousands of siblings share a parent).
XACRO_TIME_LIMIT = 30.0  # seconds of wall-clock time
XACRO_MEMORY_LIMIT = 1024 * 1024 * 1024  # bytes of address space above what the process uses
XACRO_MACRO_CALLS = 20_000
XACRO_TEXT_LIMIT = 16 * 1024 * 1024  # characters of one evaluated attribute, text or property
XACRO_RECURSION = 1500  # Python frames above the caller's


@dataclass(frozen=True, slots=True)
class Source:
    """An input after xacro expansion: the URDF text and where it came from."""

    label: str  # the path as the user gave it, "-" for stdin, "bundled:baxter"
    path: Path | None  # the file on disk, None for stdin
    sha256: str  # of the input file's bytes as read
    args: dict[str, str]
    is_xacro: bool
    urdf: str
    warnings: tuple[str, ...] = field(default=())  # xacro's own (shown with --verbose)
    notices: tuple[str, ...] = field(default=())  # shown always: arguments the description does not declare


def looks_like_xacro(path: str | os.PathLike | None, text: str) -> bool:
    """A .xacro file, or any file that uses the xacro namespace or xacro: elements."""
    if path is not None and str(path).endswith(".xacro"):
        return True
    if XACRO_NS in text or "<xacro:" in text:
        return True
    # The regex from the first "xmlns:xacro" on: searched from the start, each position of
    # the text would be tried (~0.3 ms for Baxter's 25 kB, once per batch file).
    start = text.find("xmlns:xacro")
    return start >= 0 and _XACRO_DECLARED.search(text, start) is not None


def load(
    path: str | os.PathLike | None = None,
    args: dict[str, str] | None = None,
    package_paths=(),
    *,
    stdin_text: str | None = None,
    sandbox: Sandbox | None = None,
) -> Source:
    """Read and expand one input: a file path, ``"-"`` with ``stdin_text``, or None (bundled Baxter).

    ``sandbox`` is what the description may read (default: ``sandbox.current()``, on).
    """
    return _start(path, args, package_paths, stdin_text=stdin_text, sandbox=sandbox)()


def _start(path, args, package_paths, *, stdin_text=None, sandbox=None):
    """``load``'s reading done and its expansion started (in a child process): a function that
    waits for the Source, with ``.kill`` to end the expansion unawaited."""
    args = dict(args or {})
    if path is None:
        file_path, label = BUNDLED_BAXTER, "bundled:baxter"
        data = read_bytes(file_path)
    elif str(path) == "-":
        file_path, label = None, "-"
        data = (stdin_text or "").encode("utf-8")
    else:
        file_path, label = Path(path), str(path)
        data = read_bytes(file_path)
    text = decode(data, label)
    sha = hashlib.sha256(data).hexdigest()
    xacro_input = looks_like_xacro(file_path, text)
    if not xacro_input:
        if args:
            names = ", ".join(sorted(args))
            raise XacroError(f"{label}: --arg {names} given, but the input is plain URDF, not xacro")

        def plain() -> Source:
            return Source(label, file_path, sha, args, False, text, ())

        plain.kill = lambda: None
        return plain
    expansion = _start_expansion(text, file_path, args, package_paths, label=label, sandbox=sandbox)

    def expanded() -> Source:
        urdf, warnings = expansion.result()
        _remember_locations(urdf, expansion.locations)
        return Source(label, file_path, sha, args, True, urdf, tuple(warnings), tuple(expansion.notices))

    expanded.kill = expansion.kill
    return expanded


def expand(
    path: str | os.PathLike,
    args: dict[str, str] | None = None,
    package_paths=(),
    *,
    sandbox: Sandbox | None = None,
) -> str:
    """Expand a xacro (or pass through a URDF) file to URDF text."""
    return load(path, args, package_paths, sandbox=sandbox).urdf


def limits() -> Limits:
    """The bounds of one expansion, as this module's XACRO_* values say now."""
    return Limits(XACRO_TIME_LIMIT, XACRO_MEMORY_LIMIT, XACRO_MACRO_CALLS, XACRO_TEXT_LIMIT, XACRO_RECURSION)


def _start_expansion(text, path, args, package_paths=(), *, label=None, sandbox=None):
    """xacro on ``text`` started in its child process (``xacro_expand.start_text``)."""
    return xacro_expand.start_text(
        text, path, args, package_paths, label=label, sandbox=sandbox, limits=limits()
    )


# The source lines of the elements of the last few expanded URDF texts (xacro_expand: file:line
# per element, in document order), found by the text itself: ``parse(source.urdf, source.label)``
# names the line of the file the user has, not of the expansion (which is one long line).
_LOCATIONS: dict[str, list] = {}
_LOCATIONS_KEPT = 8


def _remember_locations(urdf: str, locations: list) -> None:
    if len(_LOCATIONS) >= _LOCATIONS_KEPT:
        del _LOCATIONS[next(iter(_LOCATIONS))]
    _LOCATIONS[urdf] = locations


def prepare_parser() -> None:
    """Import yourdfpy now (~0.4 s, trimesh and scipy).

    xacro runs in a child process (``xacro_limits.Child``), whose expression sandbox installs
    its audit hook there, not here. ``load_and_parse`` starts the expansion first and imports
    yourdfpy while the child works: the fork is cheapest from the smaller process, and the two
    overlap. Ctrl-C and SIGTERM are held until the import ends (``interrupts.deferred``: one
    that lands inside a compiled extension's initialisation aborts the process).
    """
    if "yourdfpy" in sys.modules:
        return
    from baxter_dh_cli import interrupts

    with interrupts.deferred():
        import yourdfpy  # noqa: F401


def parse(text: str, filename: str = "<string>"):
    """URDF text -> ``yourdfpy.URDF`` (no meshes, no scene graph), after a strict check.

    The check (``urdfcheck``) gives errors with file, line and element that yourdfpy would
    either not notice or report as a Python exception. yourdfpy's dataclasses are then filled
    from the checked tree (``urdfmodel``: as yourdfpy's own parser fills them, without its
    trimesh arithmetic per <origin>): links (name, inertial) and joints only, as visuals,
    collisions and materials play no part in the kinematics.
    """
    root, defects, unlimited = urdfcheck.checked(text, filename, _LOCATIONS.get(text))
    rpy = urdfcheck.written_rpy(root)
    prepare_parser()
    import yourdfpy

    from baxter_dh_cli.source import urdfmodel  # (imports yourdfpy)

    try:
        urdf = yourdfpy.URDF(robot=urdfmodel.robot(root), build_scene_graph=False, load_meshes=False)
    except Exception as e:  # our check should have caught it; never show a traceback
        raise URDFError(f"{filename}: the URDF could not be read: {e}") from None
    urdfcheck.record(urdf, defects, unlimited)  # a broken mimic: an error on a chain only
    urdfcheck.record_written(urdf, rpy)  # the digits rounded angles are judged by
    return urdf


def load_and_parse(
    path: str | os.PathLike | None = None,
    args: dict[str, str] | None = None,
    package_paths=(),
    *,
    stdin_text: str | None = None,
    sandbox: Sandbox | None = None,
):
    """``load`` then ``parse`` (yourdfpy imported while xacro runs, see ``prepare_parser``):
    (Source, URDF)."""
    finish = _start(path, args, package_paths, stdin_text=stdin_text, sandbox=sandbox)
    try:
        prepare_parser()
    except BaseException:
        finish.kill()
        raise
    source = finish()
    return source, parse(source.urdf, source.label)


def stdin_text() -> str:
    """All of standard input as text (for INPUT ``-``)."""
    data = sys.stdin.buffer.read(MAX_INPUT_BYTES + 1)
    if len(data) > MAX_INPUT_BYTES:
        raise LimitError(f"-: larger than {MAX_INPUT_BYTES // (1024 * 1024)} MiB: not a robot description")
    return decode(data, "-")

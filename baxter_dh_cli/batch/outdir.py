"""The batch output folder: safe file names, and paths that stay inside it.

Output names are built from parts a description controls (its tip links) and the input's
file name, so they are hostile input. Every name is made from a safe alphabet (ASCII
letters, digits, ``_`` and ``-``), kept short enough for any file system, and every path is
checked to resolve inside the folder before it is opened (a symlink that leads out of it is
refused, for writing and for ``--check``'s reading alike). ``--check`` reads regular files
only; anything else is an error that names the path, never its content.
"""

from __future__ import annotations

import hashlib
import os
import re
import stat
from pathlib import Path

from baxter_dh_cli.errors import OutputError

# One path component, whatever the file system: the name and the ".<name>.XXXXXXXX.tmp" of
# output.write_atomic stay far below NAME_MAX (255 bytes on Linux, macOS, Windows).
NAME_MAX = 100
_UNSAFE = re.compile(r"[^A-Za-z0-9_-]")
_HASH = 10  # hex digits of sha256 that keep two shortened names apart
MAX_READ = 64 * 1024 * 1024  # a committed output larger than this is not one
# Names Windows reserves for devices, whatever the case and the extension (nul.json is NUL):
# a file of that name cannot be created or checked out there.
RESERVED = frozenset(
    ["CON", "PRN", "AUX", "NUL"] + [f"{dev}{n}" for dev in ("COM", "LPT") for n in range(10)]
)


class NotText(OutputError):
    """A committed output that is not UTF-8 text."""


def safe_part(text: str, limit: int = NAME_MAX) -> str:
    """``text`` in the safe alphabet, at most ``limit`` characters.

    Each other character becomes ``_`` (a leading ``-`` too: not an option to a later
    command). A longer result is cut and ends in ``-`` and a hash of the whole original
    text, so two long names that share a beginning stay two names.
    """
    safe = _UNSAFE.sub("_", text) or "_"
    if safe.startswith("-"):
        safe = "_" + safe[1:]
    if len(safe) > limit:
        digest = hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()[:_HASH]
        safe = safe[: limit - _HASH - 1] + "-" + digest
    return safe


def portable(name: str) -> str:
    """``name`` (a file name of the safe alphabet) with a ``_`` after a stem Windows reserves
    (``CON.json`` -> ``CON_.json``, ``nul_x.m`` stays): one that every file system can hold.

    Two such names that differ only in case are still one file on macOS and Windows: the
    batch refuses the second (``key``)."""
    stem, dot, rest = name.partition(".")
    return f"{stem}_{dot}{rest}" if stem.upper() in RESERVED else name


def key(name: str) -> str:
    """What makes two output names one file somewhere: case-insensitive file systems (macOS,
    Windows) hold ``Tip.json`` and ``tip.json`` as one."""
    return name.casefold()


def inside(folder: str | os.PathLike, name: str) -> Path:
    """The real path of ``folder/name``, or an OutputError if it is not a plain name of the
    safe alphabet or resolves (through a symlink) outside the folder."""
    if not name or name != Path(name).name or name in (".", "..") or "\x00" in name:
        raise OutputError(f"{folder}: refused output name {name!r}: not a plain file name")
    root = os.path.realpath(folder)
    target = os.path.join(root, name)
    real = os.path.realpath(target)
    if real == root or os.path.commonpath([real, root]) != root:
        raise OutputError(
            f"{target}: a symbolic link that leads outside --out-dir {folder} (to {real}); "
            f"batch outputs stay inside the folder: remove the link"
        )
    return Path(real)


def read_committed(folder: str | os.PathLike, name: str) -> str | None:
    """The text of a committed output ``folder/name``, None if there is none.

    Only a regular file inside the folder is read (opened without following a symlink that
    was swapped in after the check); an OutputError names anything else, and a file that is
    not UTF-8 text, without showing what it holds.
    """
    path = inside(folder, name)
    shown = os.path.join(str(folder), name)
    flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0)
    try:
        fd = os.open(path, flags)
    except FileNotFoundError:
        return None
    except OSError as e:
        raise OutputError(f"{shown}: cannot read the committed output: {e.strerror or e}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise OutputError(f"{shown}: not a regular file; --check reads regular files only")
        if info.st_size > MAX_READ:
            raise OutputError(f"{shown}: {info.st_size} bytes, too large for an output of baxter-dh")
        with os.fdopen(fd, "rb") as f:
            fd = -1
            data = f.read(MAX_READ + 1)
    except OSError as e:
        raise OutputError(f"{shown}: cannot read the committed output: {e.strerror or e}") from None
    finally:
        if fd >= 0:
            os.close(fd)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise NotText(
            f"{shown}: not UTF-8 text (byte {e.start}); an output of baxter-dh is UTF-8: regenerate it"
        ) from None


def prepare(folder: str | os.PathLike, create: bool) -> None:
    """Make sure ``folder`` is a folder, creating it (and its parents) when ``create``."""
    p = Path(folder)
    if p.is_dir():
        return
    if p.exists() or p.is_symlink():
        raise OutputError(f"--out-dir {folder}: exists and is not a folder")
    if not create:
        raise OutputError(f"--out-dir {folder}: the folder does not exist")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(f"--out-dir {folder}: cannot create the folder: {e.strerror or e}") from None

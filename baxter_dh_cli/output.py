"""Writing results: atomically, so a failure never leaves a partial or clobbered file."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import OutputError


def check_target(path: str | os.PathLike) -> Path:
    """Fail early, before any work, when the output cannot be written where asked."""
    p = Path(path)
    parent = p.parent
    if not parent.exists():
        raise OutputError(f"{path}: the output folder '{parent}' does not exist")
    if not parent.is_dir():
        raise OutputError(f"{path}: '{parent}' is not a folder")
    if p.is_dir():
        raise OutputError(f"{path}: is a directory; give a file name")
    return p


def write_atomic(path: str | os.PathLike, content: str | bytes) -> None:
    """Write text (UTF-8) or bytes to path via a temporary file in the same folder and a rename."""
    p = check_target(path)
    fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    try:
        if isinstance(content, bytes):
            with os.fdopen(fd, "wb") as f:
                f.write(content)
        else:
            with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
                f.write(content)
        if p.exists():
            os.chmod(tmp, p.stat().st_mode & 0o7777)
        else:
            os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, p)
    except OSError as e:
        _remove(tmp)
        raise OutputError(f"{path}: cannot write: {e.strerror or e}") from None
    except BaseException:
        _remove(tmp)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _remove(path: str) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass

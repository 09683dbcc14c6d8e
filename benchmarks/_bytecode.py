"""Compile the measured package's bytecode first, as ``pip install`` does.

An editable install, or a source tree with ``PYTHONDONTWRITEBYTECODE`` set (as on the CI
machine), has no ``__pycache__``: every run would compile ~6,000 lines of our source again
(~40 ms) where an installed tool reads its bytecode, and the benchmark would measure that
instead of the tool. py_compile writes bytecode whatever that variable says.
"""

from __future__ import annotations

import compileall
import subprocess
import sys
from pathlib import Path


def compile_package(cwd=None) -> Path:
    """Compile the ``baxter_dh_cli`` that ``python -m baxter_dh_cli`` would run from ``cwd``."""
    found = subprocess.run(
        [sys.executable, "-c", "import baxter_dh_cli; print(baxter_dh_cli.__file__)"],
        capture_output=True,
        text=True,
        check=True,
        cwd=cwd,
    )
    package = Path(found.stdout.strip()).parent
    compileall.compile_dir(str(package), quiet=1)
    return package

"""GNU Octave for the tests that run exported MATLAB code (CI installs it with apt-get).

Without Octave those tests skip, with a reason that says how to install it, so the README's
test command passes on a fresh machine. Where Octave is required (``CI=true``, or
``BAXTER_DH_REQUIRE_OCTAVE=1``, which ``.ci/run`` sets after installing it) a missing Octave
fails them: CI can never skip them silently.
"""

from __future__ import annotations

import os
import shutil
import subprocess

import pytest

INSTALL = (
    "GNU Octave is not installed: install octave-cli (Debian/Ubuntu: apt-get install -y octave, "
    "which provides octave-cli; macOS: brew install octave); the MATLAB exports are tested by "
    "running them in Octave"
)


def required() -> bool:
    """Whether a missing Octave is a failure here (CI), not a skip."""
    flag = os.environ.get("BAXTER_DH_REQUIRE_OCTAVE", "").strip().lower()
    ci = os.environ.get("CI", "").strip().lower()
    return flag not in ("", "0", "false", "no") or ci in ("1", "true", "yes")


def missing() -> bool:
    return shutil.which("octave-cli") is None and shutil.which("octave") is None


# For a test that needs Octave throughout: skipped without it, except where it is required (it
# then runs, and fails in executable(), as every other Octave test does).
needs = pytest.mark.skipif(missing() and not required(), reason=INSTALL)


def executable() -> str:
    """The Octave executable; without one, a skip (a failure where it is required) saying how to get it."""
    exe = shutil.which("octave-cli") or shutil.which("octave")
    if exe is None:
        if required():
            pytest.fail(INSTALL + " (required here: CI or BAXTER_DH_REQUIRE_OCTAVE is set)")
        pytest.skip(INSTALL)
    return exe


def run_script(code: str, folder, timeout: float = 120) -> subprocess.CompletedProcess:
    """Run code as a script file in ``folder``: Octave's --eval can exit 0 after an error in a loop."""
    script = folder / "check.m"
    script.write_text(code + "\n")
    command = [executable(), "--no-gui", "--norc", "--quiet", str(script)]
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout, cwd=folder)

"""Whether docs/performance.md's figures are those of the pipeline as it is now.

    python benchmarks/stale.py        # exit 1 if the package changed since the measured commit

docs/performance.md names the commit its runs measured ("measured at commit abc1234"). A change
to the package or its dependencies after that commit has not been measured: this lists the
changed files and exits 1, so that a change touching the pipeline reruns benchmarks/run.py and
updates the page (its date and commit) before it is merged. Not a timing: it reads git only.
Exits 0, with a note, where it cannot tell (no git, or a shallow clone without that commit).
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PAGE = REPO / "docs" / "performance.md"
# What the figures depend on: the package (its code and bundled data) and the dependencies.
MEASURED = ("baxter_dh_cli", "pyproject.toml")
COMMIT = re.compile(r"measured at commit `?([0-9a-f]{7,40})`?")


def measured_commit(text: str) -> str | None:
    """The commit the page's runs measured, or None if it names none."""
    found = COMMIT.search(text)
    return found.group(1) if found else None


def changed_since(commit: str) -> list[str] | None:
    """Files of MEASURED changed from ``commit`` to HEAD; None where git cannot tell."""
    try:
        known = subprocess.run(
            ["git", "cat-file", "-e", f"{commit}^{{commit}}"], cwd=REPO, capture_output=True
        ).returncode
        if known != 0:
            return None
        out = subprocess.run(
            ["git", "diff", "--name-only", commit, "HEAD", "--", *MEASURED],
            cwd=REPO,
            capture_output=True,
            text=True,
            check=True,
        )
    except (OSError, subprocess.CalledProcessError):
        return None
    return [line for line in out.stdout.splitlines() if line]


def main() -> int:
    commit = measured_commit(PAGE.read_text(encoding="utf-8"))
    if commit is None:
        print(f"{PAGE}: names no 'measured at commit ...': rerun benchmarks/run.py and say which")
        return 1
    changed = changed_since(commit)
    if changed is None:
        print(f"cannot tell: commit {commit} is not in this clone (or no git); not checked")
        return 0
    if changed:
        print(f"docs/performance.md measured {commit}; since then the pipeline changed:")
        for name in changed:
            print(f"  {name}")
        print(
            "rerun python benchmarks/run.py (twice) and update docs/performance.md with the date and commit"
        )
        return 1
    print(f"docs/performance.md measured {commit}: the package has not changed since")
    return 0


if __name__ == "__main__":
    sys.exit(main())

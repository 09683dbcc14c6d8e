"""docs/performance.md says what benchmarks/run.py checks: the same targets, and which commit
and date its figures were measured at (no timing here: speed is measured in benchmarks/).

A target changed in run.py and not on the page (or the reverse), or a page whose runs name no
commit, fails here; ``benchmarks/stale.py`` says whether the package changed since that commit.
"""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys

from paths import REPO

PAGE = REPO / "docs" / "performance.md"


def _module(name: str):
    path = REPO / "benchmarks" / f"{name}.py"
    sys.path.insert(0, str(path.parent))  # run.py imports its neighbour _bytecode
    try:
        spec = importlib.util.spec_from_file_location(f"bench_{name}", path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module  # (its dataclasses look their module up there)
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(path.parent))
    return module


def _section(text: str, title: str) -> str:
    start = text.index(f"## {title}\n")
    end = text.find("\n## ", start + 1)
    return text[start : end if end != -1 else len(text)]


def _rows(section: str) -> dict[str, list[str]]:
    """Table rows whose first cell starts with a `key`: key -> the cells."""
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        found = re.match(r"`([a-z0-9-]+)`", cells[0]) if line.startswith("|") else None
        if found:
            assert found.group(1) not in rows, f"{found.group(1)} listed twice"
            rows[found.group(1)] = cells
    return rows


def test_the_results_table_has_every_target_of_run_py_and_no_other():
    targets = _module("run").TARGETS
    rows = _rows(_section(PAGE.read_text(encoding="utf-8"), "Results"))
    assert set(rows) == set(targets)
    for key, target in targets.items():
        shown = rows[key][1].replace("≤", "<=").replace(" ", "")
        assert shown == target.shown().replace(" ", ""), (key, rows[key][1], target.shown())


def test_every_job_of_run_py_has_its_targets():
    run = _module("run")
    assert set(run.BENCHMARKS) >= {"convert", "help", "batch", "check", "verify"}
    assert all(t.limit > 0 and t.unit in ("", "s") for t in run.TARGETS.values())


def test_the_results_name_the_measured_commit_and_date():
    results = _section(PAGE.read_text(encoding="utf-8"), "Results")
    commit = _module("stale").measured_commit(results)
    assert commit is not None, "the Results section names no 'measured at commit ...'"
    assert re.search(r"\b20\d\d-\d\d-\d\d\b", results), "the Results section names no date"
    if (REPO / ".git").exists():  # a checkout with its history: the commit is one of it
        known = subprocess.run(
            ["git", "cat-file", "-e", f"{commit}^{{commit}}"], cwd=REPO, capture_output=True
        )
        shallow = subprocess.run(
            ["git", "rev-parse", "--is-shallow-repository"], cwd=REPO, capture_output=True, text=True
        )
        assert known.returncode == 0 or shallow.stdout.strip() == "true", f"no commit {commit} in the history"


def test_stale_lists_what_changed_since_a_commit():
    stale = _module("stale")
    first = subprocess.run(
        ["git", "rev-list", "--max-parents=0", "HEAD"], cwd=REPO, capture_output=True, text=True
    ).stdout.split()
    if not first:  # not a git checkout: stale.py says it cannot tell
        assert stale.changed_since("0" * 40) is None
        return
    assert "baxter_dh_cli/api.py" in (stale.changed_since(first[0]) or [])
    assert stale.changed_since("HEAD") == []
    assert stale.measured_commit("measured at commit `abc1234` on 2026-12-22") == "abc1234"

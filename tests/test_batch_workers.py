"""The batch's worker processes start with what every task needs already imported (issue 21):
``pool.Pool(prepare=...)`` runs in the parent before the fork, and only when there are
workers; ``batch.prepare_workers`` imports yourdfpy, so no worker imports it again. These
tests check which process imports what, not speed."""

from __future__ import annotations

import subprocess
import sys

from baxter_dh_cli.batch import pool

PREPARED: list[str] = []


def _prepare():
    PREPARED.append("parent")


def _seen(_item):
    return list(PREPARED)  # in a worker: what the parent had when it forked


def test_prepare_runs_in_the_parent_before_the_workers_are_forked():
    PREPARED.clear()
    if pool.cpu_count() < 2:  # one CPU: no workers, so nothing to prepare
        assert pool.run(_seen, [1, 2], 2, prepare=_prepare) == [(True, []), (True, [])]
        assert PREPARED == []
        return
    got = pool.run(_seen, [1, 2, 3], 2, prepare=_prepare)
    assert got == [(True, ["parent"])] * 3
    assert PREPARED == ["parent"]  # once, here


def test_without_workers_nothing_is_prepared():
    PREPARED.clear()
    assert pool.run(_seen, [1], 2, prepare=_prepare) == [(True, [])]  # one task: this process
    assert pool.run(_seen, [1, 2], 1, prepare=_prepare) == [(True, []), (True, [])]
    assert PREPARED == []


WORKER = """
import sys
from baxter_dh_cli.batch import run as batch
assert "yourdfpy" not in sys.modules
batch.prepare_workers()
assert "yourdfpy" in sys.modules and "baxter_dh_cli.export.to_json" in sys.modules
print("ok")
"""


def test_prepare_workers_imports_yourdfpy_and_the_json_export():
    out = subprocess.run([sys.executable, "-c", WORKER], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "ok"

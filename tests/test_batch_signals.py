"""Stopping a ``--jobs`` batch (issue 18, item 3): SIGTERM and Ctrl-C end every worker at once.

The workers are forked from a process whose SIGTERM handler raises SystemExit (the CLI's, so
that the parent unwinds). A worker must not inherit it: it would swallow the SystemExit as its
task's failure and then sit until it is killed, 2 s later. These tests check the mechanism,
the way the pool ends its workers, not speed: which signal ended each worker, and that one
grace is shared by all instead of one after the other.
"""

from __future__ import annotations

import os
import signal
import time

import pytest
from test_batch_safety import _group, start_long_batch

from baxter_dh_cli import cli
from baxter_dh_cli.batch import pool


def _sleep(seconds):
    time.sleep(seconds)
    return seconds


def _sleep_through_sigterm(seconds):
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    time.sleep(seconds)
    return seconds


@pytest.fixture
def cli_sigterm_handler():
    """This process with the CLI's SIGTERM handler, as `baxter-dh convert` runs a batch."""
    old = signal.getsignal(signal.SIGTERM)
    cli._stop_on_sigterm()
    yield
    signal.signal(signal.SIGTERM, old)


def _busy_workers(fn, n: int) -> list:
    workers = pool._start(fn, n, note=None)
    assert len(workers) == n
    for i, w in enumerate(workers):
        w.task = (i, 60)
        w.conn.send(w.task)
    time.sleep(0.3)  # each worker inside its task (if not, the test proves less, never fails)
    return workers


def _kill(processes) -> None:
    """Whatever a failing test left alive."""
    for p in processes:
        if p.is_alive():
            p.kill()
        p.join()


def test_workers_busy_on_a_task_are_ended_by_the_sigterm_they_are_sent(cli_sigterm_handler):
    """Not by the SIGKILL that follows the grace: the inherited handler is not theirs."""
    workers = _busy_workers(_sleep, 2)
    processes = [w.process for w in workers]
    try:
        pool._stop(workers)
    finally:
        _kill(processes)
    assert [p.exitcode for p in processes] == [-signal.SIGTERM] * 2


def test_workers_that_outlive_sigterm_share_one_grace_and_are_killed_together():
    """Three workers that ignore SIGTERM: all signalled, then waited for together. Waiting a
    grace for each in turn takes at least 3 graces; the bound is 2 (a structural check)."""
    workers = _busy_workers(_sleep_through_sigterm, 3)
    processes = [w.process for w in workers]
    start = time.monotonic()
    try:
        pool._stop(workers, grace=1.0)
    finally:
        took = time.monotonic() - start
        _kill(processes)
    assert [p.exitcode for p in processes] == [-signal.SIGKILL] * 3
    assert took < 2.0, took


@pytest.mark.parametrize("how", ["sigterm", "ctrl-c"])
def test_a_jobs_2_batch_stops_at_once(tmp_path, how):
    """The batch is stopped while both workers convert. Each ends by the parent's SIGTERM, so
    the parent never waits out the 2 s grace (today: 2 s for each worker, 4.1 s); 1.5 s is a
    generous bound that only a grace reached would exceed."""
    proc, out, report = start_long_batch(tmp_path)
    try:
        start = time.monotonic()
        if how == "sigterm":
            proc.terminate()
        else:
            os.killpg(proc.pid, signal.SIGINT)
        _, stderr = proc.communicate(timeout=20)
        took = time.monotonic() - start
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert _group(proc.pid) == []
    assert proc.returncode in (130, 143), (proc.returncode, stderr)
    assert took < 1.5, took
    assert list(out.iterdir()) == [] and not report.exists()

"""Ctrl-C and SIGTERM held across yourdfpy's import (interrupts.deferred): delivered after it,
never inside a compiled extension's initialisation, where nanobind aborts the process."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading

import pytest

from baxter_dh_cli import interrupts


def test_a_ctrl_c_in_the_block_is_raised_when_it_ends():
    reached = []
    with pytest.raises(KeyboardInterrupt):
        with interrupts.deferred():
            os.kill(os.getpid(), signal.SIGINT)
            reached.append("after the signal")  # not cut here
    assert reached == ["after the signal"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_a_held_signal_reaches_the_handler_in_place_before_once():
    got: list[int] = []
    before = signal.signal(signal.SIGTERM, lambda number, frame: got.append(number))
    try:
        with interrupts.deferred():
            os.kill(os.getpid(), signal.SIGTERM)
            os.kill(os.getpid(), signal.SIGTERM)
            assert got == []
        assert got == [signal.SIGTERM]
    finally:
        signal.signal(signal.SIGTERM, before)


def test_a_block_that_raises_still_restores_the_handlers():
    with pytest.raises(ValueError):
        with interrupts.deferred():
            raise ValueError("inside")
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_off_the_main_thread_the_block_runs_as_it_is():
    seen = []

    def run():
        with interrupts.deferred():
            seen.append(signal.getsignal(signal.SIGINT))

    t = threading.Thread(target=run)
    t.start()
    t.join()
    assert seen == [signal.default_int_handler]


IMPORT_UNDER_CTRL_C = """
import os, signal, sys, threading
from baxter_dh_cli.source import load
assert "yourdfpy" not in sys.modules
# Ctrl-C again and again while yourdfpy (trimesh, manifold3d, scipy) is imported
stop = threading.Event()
def press():
    while not stop.wait(0.02):
        os.kill(os.getpid(), signal.SIGINT)
threading.Thread(target=press, daemon=True).start()
try:
    load.prepare_parser()
    while True:
        signal.pause()
except KeyboardInterrupt:
    stop.set()
    print("interrupted after the import:", "yourdfpy" in sys.modules and "trimesh" in sys.modules)
"""


def test_ctrl_c_during_yourdfpys_import_unwinds_after_it():
    r = subprocess.run(
        [sys.executable, "-c", IMPORT_UNDER_CTRL_C], capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 0, r.stderr
    assert "nanobind" not in r.stderr and "Traceback" not in r.stderr
    assert r.stdout.strip() == "interrupted after the import: True"

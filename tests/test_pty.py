"""The command in a real terminal (a pseudo-terminal from the pty module), as a user runs it.

With stderr a terminal, rich draws styles and the batch progress display: under rich 15 the
progress display looped forever (its stderr proxy and our message stream wrote to each other).
No test saw it, as every other test redirects stderr. The guard below is a hang guard, not a
timing: a run that does not end in it has hung.
"""

from __future__ import annotations

import fcntl
import json
import os
import pty
import re
import select
import struct
import subprocess
import sys
import termios

import pytest
from paths import FIXTURES

THREE_LINK = str(FIXTURES / "three_link.urdf")
TWO_ARMS = str(FIXTURES / "two_arms.urdf")
HANG = 300  # s: far beyond any of these runs


def in_terminal(*args, cwd=None, columns=100):
    """``baxter-dh ARGS`` with stdin, stdout and stderr a pseudo-terminal: (exit code, what it showed)."""
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, columns, 0, 0))
    env = {k: v for k, v in os.environ.items() if k not in ("FORCE_COLOR", "NO_COLOR", "COLUMNS", "CI")}
    env["TERM"] = "xterm-256color"
    proc = subprocess.Popen(
        [sys.executable, "-m", "baxter_dh_cli", *map(str, args)],
        stdin=slave,
        stdout=slave,
        stderr=slave,
        cwd=cwd,
        env=env,
        close_fds=True,
        start_new_session=True,
    )
    os.close(slave)
    shown = bytearray()
    try:
        while True:
            ready, _, _ = select.select([master], [], [], HANG)
            if not ready:
                proc.kill()
                pytest.fail(
                    f"baxter-dh {' '.join(map(str, args))} hung in a terminal: {bytes(shown[-500:])!r}"
                )
            try:
                data = os.read(master, 65536)
            except OSError:  # EIO: the terminal's last writer is gone
                break
            if not data:
                break
            shown += data
    finally:
        os.close(master)
        code = proc.wait(timeout=HANG)
    return code, plain(shown.decode("utf-8", "replace"))


def plain(text: str) -> str:
    """What the terminal shows, without its control sequences (styles, cursor moves)."""
    text = re.sub(r"\x1b\[[0-9;?]*[A-Za-z]|\x1b\][^\x07]*\x07", "", text)
    return text.replace("\r\n", "\n").replace("\r", "\n")


def test_convert_prints_the_table_in_a_terminal():
    code, shown = in_terminal("convert", THREE_LINK, "-n", "5")
    assert code == 0, shown
    assert "(standard DH)" in shown and "│ i │ joint" in shown
    assert "verified on the zero pose + 5 random configurations" in shown


@pytest.mark.parametrize(
    "extra",
    [[], ["-q"], ["--jobs", "2"]],
    ids=["progress", "quiet", "jobs"],
)
def test_batch_finishes_in_a_terminal(tmp_path, extra):
    out = tmp_path / "out"
    out.mkdir()
    code, shown = in_terminal(
        "convert", THREE_LINK, TWO_ARMS, "--all-chains", "--out-dir", out, "-f", "json", "-n", "5", *extra
    )
    assert code == 0, shown
    written = sorted(out.glob("*.json"))
    assert len(written) == 3 and all(json.loads(f.read_text())["format"] == "baxter-dh/1" for f in written)
    if "-q" not in extra:
        assert "baxter-dh batch" in shown and re.search(r"\b3 ok\b", shown), shown


def test_batch_check_finishes_in_a_terminal(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    code, shown = in_terminal("convert", THREE_LINK, "--out-dir", out, "-f", "json", "-n", "5")
    assert code == 0, shown
    code, shown = in_terminal("convert", THREE_LINK, "--out-dir", out, "-f", "json", "-n", "5", "--check")
    assert code == 0, shown
    assert re.search(r"\b1 unchanged\b", shown), shown


def test_chains_in_a_terminal():
    code, shown = in_terminal("chains", TWO_ARMS)
    assert code == 0, shown
    assert "leaf chains" in shown and "left_tool" in shown and "right_tool" in shown


def test_compare_in_a_terminal():
    code, shown = in_terminal("compare", "--dh", "paper", "-n", "20")
    assert code == 0, shown
    assert "paper - URDF (formula (5))" in shown and "max |Δ|" in shown


def test_plot_in_a_terminal(tmp_path):
    figure = tmp_path / "pose.png"
    code, shown = in_terminal("plot", "--pose", "untuck", "-o", figure)
    assert code == 0, shown
    assert f"wrote {figure}" in shown.replace("\n", "")
    assert figure.read_bytes().startswith(b"\x89PNG")


def test_an_error_in_a_terminal_is_one_line():
    code, shown = in_terminal("convert", "missing.urdf")
    assert code == 1
    assert shown.strip().splitlines() == ["error: missing.urdf: no such file"], shown


def test_calibrate_in_a_terminal(tmp_path):
    log = FIXTURES / "calibration" / "baxter_left.csv"
    code, shown = in_terminal(
        "calibrate", "--chain", "left", "-m", log, "-n", "5", "--folds", "0", cwd=tmp_path
    )
    assert code == 0, shown
    assert "calibrated from 60 poses" in shown and "│ i │ joint" in shown
    assert list(tmp_path.iterdir()) == []  # the table went to the terminal

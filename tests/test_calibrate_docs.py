"""docs/calibration.md's example: the log regenerates from its script, and the page quotes what
the tool prints for it (the make_docs quotes of that page, without the other pages' Octave)."""

from __future__ import annotations

import importlib.util
import tempfile
from pathlib import Path

import numpy as np
from calibration_cases import make_log
from paths import REPO

LOGS = ("baxter_left.csv", "baxter_left_held_out.csv")


def _numbers(path: Path) -> tuple[list[str], np.ndarray]:
    lines = [s for s in path.read_text().splitlines() if s and not s.startswith("#")]
    return lines[0].split(","), np.array([[float(v) for v in s.split(",")] for s in lines[1:]])


def test_the_example_log_regenerates_from_its_script(tmp_path):
    make_log.main(tmp_path)
    for name in LOGS:
        head, values = _numbers(tmp_path / name)
        want_head, want = _numbers(REPO / "fixtures" / "calibration" / name)
        assert head == want_head and values.shape == want.shape
        assert np.allclose(values, want, rtol=0, atol=1e-11), name  # written to 12 digits


def test_the_documented_result_is_the_tools():
    spec = importlib.util.spec_from_file_location("make_docs", REPO / "docs" / "make_docs.py")
    make_docs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make_docs)
    page = REPO / "docs" / "calibration.md"
    text = page.read_text(encoding="utf-8")
    with tempfile.TemporaryDirectory() as tmp:
        ws = make_docs.Workspace(Path(tmp))
        blocks = {name: make(ws) for name, (p, make) in make_docs.QUOTES.items() if p == "calibration.md"}
    assert set(blocks) == {"calibrate-run", "calibrate-compare", "calibrate-json"}
    assert make_docs.splice(text, blocks, "calibration.md") == text, "run python docs/make_docs.py"
    # The page's expected result, in words, is what the quotes show.
    run = blocks["calibrate-run"]
    assert "before: RMS 3.009 mm, 5.396 mrad" in run and "after:  RMS 0.03455 mm, 0.07709 mrad" in run
    assert "3 mm and 5 mrad RMS" in text and "0.035 mm and 0.077 mrad RMS" in text
    assert "held out (5-fold cross-validation): RMS 0.04047 mm, 0.0836 mrad" in run
    assert "by 0.040 mm and 0.084 mrad" in text

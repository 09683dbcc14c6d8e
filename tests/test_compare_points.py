"""``compare --measured`` on a log of points alone (x y z, no orientation columns): position
errors only, in mm; the orientation parts of formula (5) are not computed (null in the JSON,
left out of the table and said so).

The model is a table ``calibrate`` fitted to points; the expectation is that table's own FK
(read back with tables.read, as ``compare --dh`` reads it) against the held-out points, and the
perturbed twin's yourdfpy poses of tests/calibration_cases.py.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from calibration_cases import CASES, FIT, NOISE_MM, make_log, simulation
from typer.testing import CliRunner

from baxter_dh_cli.analysis import compare as cmp
from baxter_dh_cli.cli import app
from baxter_dh_cli.model import kinematics
from baxter_dh_cli.tables import read as tables

runner = CliRunner()
CASE = CASES[0]  # the bundled Baxter's left arm


@pytest.fixture(scope="module")
def calibrated(tmp_path_factory):
    """A table calibrated from 60 points, and a log of the 40 held-out points."""
    tmp = tmp_path_factory.mktemp("points")
    sim = simulation(CASE)
    fit, held = tmp / "points.csv", tmp / "held_points.csv"
    fit.write_text(make_log.csv_text(sim, range(FIT), points=True))
    held.write_text(make_log.csv_text(sim, range(FIT, 100), points=True))
    out = tmp / "calibrated.json"
    r = runner.invoke(app, ["calibrate", *CASE.argv, "-m", str(fit), "-n", "20", "-o", str(out)])
    assert r.exit_code == 0, r.stderr
    return sim, out, held


def expected_deltas(sim, out) -> np.ndarray:
    """(40, 3) model - measured positions, m: the table's own FK and the log's points."""
    table = tables.read(out)
    predicted = kinematics.dh_fk(table, sim.readings[FIT:])[:, :3, 3]
    header = [line for line in make_log.csv_text(sim, range(FIT, 100), points=True).splitlines()]
    rows = [r.split(",") for r in header if r and not r.startswith("#")]
    columns = rows[0]
    assert "roll" not in columns and "qx" not in columns  # a log of points alone
    xyz = np.array([[float(r[columns.index(c)]) for c in "xyz"] for r in rows[1:]])
    return predicted - xyz


def test_points_log_gives_position_errors_only_in_json(calibrated):
    sim, out, held = calibrated
    r = runner.invoke(app, ["compare", *CASE.argv, "--dh", str(out), "--measured", str(held), "-f", "json"])
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    want = expected_deltas(sim, out) * 1e3
    assert doc["samples"] == 40 and doc["points"] is True
    np.testing.assert_allclose(doc["max"][:3], np.abs(want).max(axis=0), rtol=0, atol=1e-6)  # to a nanometre
    np.testing.assert_allclose(doc["mean"][:3], want.mean(axis=0), rtol=0, atol=1e-6)  # to a nanometre
    distance = np.linalg.norm(want, axis=1)
    assert doc["max_position_mm"] == pytest.approx(distance.max(), abs=1e-6)
    assert doc["mean_position_mm"] == pytest.approx(distance.mean(), abs=1e-6)
    assert doc["mean_position_mm"] < 2 * NOISE_MM  # held out, at the tracker's noise
    assert doc["max"][3:] == [None, None, None] and doc["mean"][3:] == [None, None, None]
    assert doc["mean_abs"][3:] == [None, None, None]
    assert doc["max_orientation_mrad"] is None and doc["mean_orientation_mrad"] is None
    assert doc["near_singular"] is None and "not measured" in doc["orientation"]
    assert "points of" in doc["reference"]["description"]


def test_points_log_table_says_position_only(calibrated):
    sim, out, held = calibrated
    r = runner.invoke(app, ["compare", *CASE.argv, "--dh", str(out), "--measured", str(held)])
    assert r.exit_code == 0, r.stderr
    table = r.stderr[r.stderr.index("formula (5)") :]  # after the idealisation notice
    assert "Δx (mm)" in table and "Δroll" not in table and "mrad" not in table
    assert "orientation not measured (a log of points): position errors only" in r.stderr


def test_a_pose_log_still_compares_orientation():
    """The library's Result for measured poses keeps every column (points=False is the default)."""
    sim = simulation(CASE)
    s = cmp.setup(None, base=CASE.base, tip=CASE.tip)
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as d:
        log = Path(d) / "poses.csv"
        log.write_text(make_log.csv_text(sim, range(FIT, 70)))
        result = cmp.run(s, measured=str(log))
    assert result.orientation and not np.isnan(result.delta).any()
    assert result.document()["points"] is False


def test_points_log_plot_draws_no_measured_orientation(calibrated, tmp_path):
    pytest.importorskip("matplotlib", reason="--plot needs the [plot] extra")
    sim, out, held = calibrated
    figure = tmp_path / "points.svg"
    r = runner.invoke(
        app, ["compare", *CASE.argv, "--dh", str(out), "--measured", str(held), "--plot", str(figure), "-q"]
    )
    assert r.exit_code == 0, r.stderr
    assert "orientation not measured (points): not computed" in figure.read_text()

"""``calibrate`` on several robots: a perturbed twin measured by a tracker, calibrated from 60
poses, must predict 40 held-out poses at the noise level (for poses and for points alone).

The truth is yourdfpy's forward kinematics of the perturbed URDF (tests/calibration_cases.py);
the predictions are the calibrated JSON table's own FK (read back as ``compare --dh`` reads it),
the corrected URDF's FK in yourdfpy, and ``compare --measured`` on the calibrated table.
"""

from __future__ import annotations

import io
import json

import numpy as np
import pytest
from calibration_cases import CASES, FIT, NOISE_MM, NOISE_MRAD, errors, make_log, simulation
from typer.testing import CliRunner

from baxter_dh_cli.cli import app
from baxter_dh_cli.model import kinematics
from baxter_dh_cli.tables import read as tables

runner = CliRunner()
# Held out, a calibrated model is the noise and a little estimation error: within 1.6 times it.
WITHIN = 1.6


def _calibrate(case, tmp_path, points: bool, *extra: str):
    sim = simulation(case)
    log = tmp_path / ("points.csv" if points else "poses.csv")
    log.write_text(make_log.csv_text(sim, range(FIT), points=points))
    out = tmp_path / "calibrated.json"
    r = runner.invoke(app, ["calibrate", *case.argv, "-m", str(log), "-n", "50", "-o", str(out), *extra])
    assert r.exit_code == 0, r.stderr
    return sim, json.loads(out.read_text()), out, r


def _predict(table_path, readings) -> np.ndarray:
    table = tables.read(table_path)
    return kinematics.dh_fk(table, readings)


@pytest.fixture(params=CASES, ids=[c.name for c in CASES])
def case(request):
    if not (request.param.path is None or request.param.path.is_file()):
        pytest.fail(f"{request.param.path}: missing (pybullet is a test dependency)")
    return request.param


def test_poses_held_out_at_the_noise_level(case, tmp_path):
    urdf_out = tmp_path / "calibrated.urdf"
    sim, doc, out, r = _calibrate(case, tmp_path, False, "--urdf-out", str(urdf_out))
    cal = doc["calibration"]
    held = range(FIT, 100)
    position, orientation = errors(_predict(out, sim.readings[FIT:]), sim.poses[FIT:])
    assert position < WITHIN * NOISE_MM and orientation < WITHIN * NOISE_MRAD, (position, orientation)
    assert cal["before"]["rms_mm"] > 10 * position  # the perturbation was worth calibrating
    assert cal["poses"] == FIT and cal["validation"]["method"] == "5-fold cross-validation"
    assert cal["validation"]["rms_mm"] < WITHIN * NOISE_MM
    assert cal["after"]["rms_mm"] < NOISE_MM and cal["after"]["outliers"] == []
    assert 1 <= cal["condition"] < 100
    assert all(p["std"] > 0 for p in cal["parameters"])
    _reads_as_the_nominal_table(doc, case)
    # The corrected URDF in yourdfpy, with the measurement frame and the marker: the same poses.
    poses = _urdf_poses(urdf_out, cal, sim, case)
    assert errors(poses, _predict(out, sim.readings[FIT:]))[0] < 1e-6  # the table, to a nm
    assert errors(poses, sim.poses[FIT:])[0] < WITHIN * NOISE_MM
    # ... and it converts exactly.
    again = runner.invoke(
        app, ["convert", str(urdf_out), "--base", case.base, "--tip", case.tip, "-f", "json"]
    )
    assert again.exit_code == 0, again.stderr
    assert json.loads(again.stdout)["verification"]["passed"]
    # compare --measured works on the calibrated table, in the log's own frame.
    held_log = tmp_path / "held.csv"
    held_log.write_text(make_log.csv_text(sim, held))
    cmp = runner.invoke(
        app, ["compare", *case.argv, "--dh", str(out), "--measured", str(held_log), "-f", "json"]
    )
    assert cmp.exit_code == 0, cmp.stderr
    found = json.loads(cmp.stdout)
    assert found["mean_position_mm"] < WITHIN * NOISE_MM and found["samples"] == 40


def _reads_as_the_nominal_table(doc, case):
    """The calibrated rows are the nominal table's plus corrections: the same frame directions
    (no x axis turned by 180 degrees, so no offset moved by pi, no a or alpha of the other sign).
    Between parallel axes (UR's shoulder, elbow and wrist 1) the common normal of the calibrated
    axes lies where it lies, so there only the directions are compared."""
    r = runner.invoke(app, ["convert", *case.argv, "--exact", "-f", "json"])
    assert r.exit_code == 0, r.stderr
    nominal = json.loads(r.stdout)["joints"]

    def turned(x, y):
        return abs(np.remainder(x - y + np.pi, 2 * np.pi) - np.pi)

    ill = {i for pair in doc["conditioning"] for i in pair["rows"]}  # nearly parallel: said so
    for i, (row, nom) in enumerate(zip(doc["joints"], nominal, strict=True), start=1):
        assert turned(row["alpha"], nom["alpha"]) < 0.02, (row["name"], row["alpha"], nom["alpha"])
        for key in ("theta", "offset"):
            assert turned(row[key], nom[key]) < np.pi / 2, (row["name"], key, row[key], nom[key])
        if abs(nom["a"]) > 0.01 and i not in ill:
            assert abs(row["a"] - nom["a"]) < 0.005, (row["name"], row["a"], nom["a"])


def test_points_held_out_at_the_noise_level(case, tmp_path):
    sim, doc, out, r = _calibrate(case, tmp_path, True)
    cal = doc["calibration"]
    predicted = _predict(out, sim.readings[FIT:])
    miss = np.linalg.norm(predicted[:, :3, 3] - sim.poses[FIT:, :3, 3], axis=1) * 1e3
    position = float(np.sqrt(np.mean(miss**2)))
    assert position < WITHIN * NOISE_MM, position
    assert cal["after"]["rms_mrad"] is None and cal["validation"]["rms_mrad"] is None
    # A point has no orientation: the marker's can't be fixed, and is said to be unidentifiable.
    held = {u["name"]: u["reason"] for u in cal["unidentifiable"]}
    for c in ("rx", "ry", "rz"):
        assert held[f"marker.{c}"] == "points carry no orientation"
    assert not any(p["name"].startswith("marker.r") for p in cal["parameters"])
    assert np.allclose(np.array(cal["marker"])[:3, :3], np.eye(3))
    assert "unidentifiable" in r.stderr


def test_a_known_measurement_frame_and_marker_are_kept_and_not_identified(tmp_path):
    case = CASES[0]
    sim = simulation(case)
    # With the marker known, the tail of the chain must be as the URDF says: only the moving
    # joints' origins are perturbed in this twin.
    twin = make_log.simulate(case.text(), case.base, case.tip, 100, 11, moving_only=True)
    log = tmp_path / "poses.csv"
    log.write_text(make_log.csv_text(twin, range(FIT)))
    frame = ",".join(repr(v) for v in make_log.TRACKER)
    first = tmp_path / "first.json"
    r = runner.invoke(
        app,
        ["calibrate", *case.argv, "-m", str(log), "-n", "20", "-o", str(first), "--measurement-frame", frame],
    )
    assert r.exit_code == 0, r.stderr
    cal = json.loads(first.read_text())["calibration"]
    assert np.allclose(cal["measurement_frame"], make_log.transform(make_log.TRACKER), atol=1e-15)
    assert not any(p["name"].startswith("measurement_frame") for p in cal["parameters"])
    # The first joint's origin is then identifiable in full (no frame to hide behind): 34 still.
    assert len(cal["parameters"]) == 34
    # Both given (the marker from a calibrated JSON's own block): the chain's own base and tail
    # are then told apart from the frames, and the count is the chain's, 4·7 + 6 again.
    marker = tmp_path / "marker.json"
    marker.write_text(json.dumps({"calibration": {"marker": make_log.transform(make_log.MARKER).tolist()}}))
    out = tmp_path / "both.json"
    r = runner.invoke(
        app,
        [
            "calibrate", *case.argv, "-m", str(log), "-n", "20", "-o", str(out),
            "--measurement-frame", frame, "--marker", str(marker), "--urdf-out", str(tmp_path / "cal.urdf"),
        ],
    )  # fmt: skip
    assert r.exit_code == 0, r.stderr
    both = json.loads(out.read_text())["calibration"]
    assert np.allclose(both["marker"], make_log.transform(make_log.MARKER), atol=1e-15)
    assert len(both["parameters"]) == 34
    assert any(p["name"].startswith("tool.") for p in both["parameters"])
    position, orientation = errors(_predict(out, twin.readings[FIT:]), twin.poses[FIT:])
    assert position < WITHIN * NOISE_MM and orientation < WITHIN * NOISE_MRAD
    # The tail's correction went into the fixed joint at the tip: the URDF predicts as the table.
    assert (
        errors(_urdf_poses(tmp_path / "cal.urdf", both, twin, case), _predict(out, twin.readings[FIT:]))[0]
        < 1e-6
    )
    del sim


def _urdf_poses(path, cal, sim, case) -> np.ndarray:
    import yourdfpy

    robot = yourdfpy.URDF.load(io.StringIO(path.read_text()), load_meshes=False, build_scene_graph=True)
    w, x = np.array(cal["measurement_frame"]), np.array(cal["marker"])
    poses = []
    for q in sim.readings[FIT:]:
        robot.update_cfg(dict(zip(sim.variables, q, strict=True)))
        poses.append(w @ robot.get_transform(frame_to=case.tip, frame_from=case.base) @ x)
    return np.array(poses)


def test_a_frame_option_that_is_not_a_frame_is_a_usage_error(tmp_path):
    log = tmp_path / "poses.csv"
    log.write_text(make_log.csv_text(simulation(CASES[0]), range(FIT)))
    r = runner.invoke(app, ["calibrate", "--chain", "left", "-m", str(log), "--marker", "1,2"])
    assert r.exit_code == 1 and "--marker 1,2: expected x,y,z or x,y,z,roll,pitch,yaw" in r.stderr
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps([[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]))
    r = runner.invoke(app, ["calibrate", "--chain", "left", "-m", str(log), "--measurement-frame", str(bad)])
    assert r.exit_code == 1 and "not a rigid transform" in r.stderr


def test_the_plot_shows_each_pose_before_after_and_held_out(tmp_path):
    pytest.importorskip("matplotlib", reason="matplotlib is a test dependency and the plot extra")
    figure = tmp_path / "residuals.png"
    _, doc, _, r = _calibrate(CASES[0], tmp_path, False, "--plot", str(figure))
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f"wrote {figure}" in r.stderr

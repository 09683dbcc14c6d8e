"""Bad logs: one line on stderr, exit 1, nothing written (issue 19, item 6), and what the fit
says about the poses it is given."""

from __future__ import annotations

import numpy as np
import pytest
from calibration_cases import CASES, FIT, make_log, simulation
from typer.testing import CliRunner

from baxter_dh_cli.cli import app

runner = CliRunner()
BAXTER = CASES[0]


@pytest.fixture(scope="module")
def sim():
    return simulation(BAXTER)


def _lines(sim, rows=range(FIT), points=False):
    return make_log.csv_text(sim, rows, points=points).splitlines()


def _refused(tmp_path, lines, *needles, extra=()):
    log = tmp_path / "log.csv"
    log.write_text("\n".join(lines) + "\n")
    outputs = [tmp_path / "out.m", tmp_path / "out.urdf", tmp_path / "out.png"]
    argv = [
        "calibrate",
        "--chain",
        "left",
        "-m",
        str(log),
        "-o",
        str(outputs[0]),
        "--urdf-out",
        str(outputs[1]),
    ]
    r = runner.invoke(app, [*argv, "--plot", str(outputs[2]), *extra])
    assert r.exit_code == 1, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    for needle in needles:
        assert needle in r.stderr, r.stderr
    assert not any(p.exists() for p in outputs)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["log.csv"]  # no temporary file either
    return r.stderr


def _edit(lines, column: str, change):
    head = lines[0].split(",")
    k = head.index(column)
    out = [lines[0]]
    for i, line in enumerate(lines[1:]):
        cells = line.split(",")
        cells[k] = change(i, cells[k])
        out.append(",".join(cells))
    return out


def test_too_few_poses_name_the_number_needed(sim, tmp_path):
    # 7 revolute joints, unknown frame and marker: 4·7 + 6 = 34 parameters; 6 numbers a pose.
    _refused(tmp_path, _lines(sim, range(5)), "5 poses", "34 parameters", "at least 6")
    # Points give 3 numbers each, and the marker's orientation drops out: 31, so 11 points.
    _refused(tmp_path, _lines(sim, range(10), points=True), "10 points", "31 parameters", "at least 11")


def test_a_missing_joint_column(sim, tmp_path):
    lines = _lines(sim)
    head = lines[0].split(",")
    k = head.index("left_w2")
    dropped = [",".join(c for i, c in enumerate(line.split(",")) if i != k) for line in lines]
    _refused(tmp_path, dropped, "no column for joint left_w2")


def test_a_nan(sim, tmp_path):
    lines = _edit(_lines(sim), "left_e1", lambda i, v: "nan" if i == 7 else v)
    _refused(tmp_path, lines, "log.csv:9", "left_e1", "not a finite number")


def test_an_orientation_that_is_not_a_rotation(sim, tmp_path):
    lines = _lines(sim)
    head = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:]]
    quat = [
        line[: head.index("roll")] + ["0", "0", "0.6", "1.2" if i == 3 else "0.8"]
        for i, line in enumerate(rows)
    ]
    text = [",".join(head[: head.index("roll")] + ["qx", "qy", "qz", "qw"])] + [",".join(r) for r in quat]
    _refused(tmp_path, text, "log.csv:5", "quaternion norm", "not a rotation")


def test_millimetres_read_as_metres(sim, tmp_path):
    lines = _lines(sim)
    for axis in ("x", "y", "z"):
        lines = _edit(lines, axis, lambda i, v: repr(float(v) * 1000))
    _refused(tmp_path, lines, "millimetres read as metres", "x_mm")


def test_degrees_read_as_radians(sim, tmp_path):
    lines = _edit(_lines(sim), "left_e0", lambda i, v: repr(float(np.degrees(float(v)))))
    _refused(tmp_path, lines, "left_e0", "degrees read as radians")


def test_swapped_columns_leave_a_residual_far_above_the_noise(sim, tmp_path):
    lines = _lines(sim)
    head = lines[0].split(",")
    a, b = head.index("left_s1"), head.index("left_e1")
    head[a], head[b] = head[b], head[a]
    lines[0] = ",".join(head)
    _refused(tmp_path, lines, "far above", "wrong chain, a wrong unit, or swapped columns")


def test_an_outlier_is_reported_with_its_line(sim, tmp_path):
    lines = _edit(_lines(sim), "z", lambda i, v: repr(float(v) + 0.002) if i == 20 else v)
    log = tmp_path / "log.csv"
    log.write_text("\n".join(lines) + "\n")
    out = tmp_path / "cal.json"
    r = runner.invoke(app, ["calibrate", "--chain", "left", "-m", str(log), "-n", "20", "-o", str(out)])
    assert r.exit_code == 0, r.stderr
    assert f"outlier: {log}:22:" in r.stderr  # header on line 1, the 21st pose on line 22
    robust = runner.invoke(
        app, ["calibrate", "--chain", "left", "-m", str(log), "-n", "20", "--loss", "soft_l1", "-f", "json"]
    )
    assert robust.exit_code == 0, robust.stderr
    import json

    after = json.loads(robust.stdout)["calibration"]["after"]
    assert [o["line"] for o in after["outliers"]] == [22] and after["outliers"][0]["position_mm"] > 1.5


def test_a_joint_that_never_moves_leaves_its_zero_undetermined(tmp_path):
    from baxter_dh_cli.calibration import errormodel, identify
    from baxter_dh_cli.calibration.log import Log
    from baxter_dh_cli.model import chain, verify
    from baxter_dh_cli.source import load

    source, urdf = load.load_and_parse(None)
    left = chain.extract(urdf, "left_arm_mount", "left_gripper")
    q = verify.configurations(left, 80, 3)[1:]
    q[:, 6] = 0.4  # left_w2 stays put: the chain is then 6 joints and a fixed one, 4·6 + 6 = 30
    truth = errormodel.Model(left, False)
    x = np.random.default_rng(1).normal(0, 1e-3, truth.size)
    result = identify.calibrate(left, Log("still.csv", q, truth.predict(x, q), False, tuple(range(2, 82))))
    undetermined = [k for k, why in result.unidentifiable if why == "not determined by these poses"]
    assert len(result.identified) == 30 and len(undetermined) == 34 - 30
    assert any("not determined by these poses" in n for n in result.notices)


def test_badly_spread_poses_are_said_so():
    from baxter_dh_cli.calibration import errormodel, identify
    from baxter_dh_cli.calibration.log import Log
    from baxter_dh_cli.model import chain
    from baxter_dh_cli.source import load

    source, urdf = load.load_and_parse(None)
    left = chain.extract(urdf, "left_arm_mount", "left_gripper")
    q = 0.3 + np.random.default_rng(2).uniform(-0.05, 0.05, (60, 7))  # every joint within ±3°
    truth = errormodel.Model(left, False)
    x = np.random.default_rng(1).normal(0, 1e-3, truth.size)
    result = identify.calibrate(left, Log("tight.csv", q, truth.predict(x, q), False, tuple(range(2, 62))))
    assert result.condition > identify.BADLY_SPREAD
    assert any("badly spread" in n and "condition number" in n for n in result.notices)


def test_a_fit_stopped_before_it_converged_is_one_line_and_writes_nothing(sim, tmp_path):
    """--max-evaluations caps scipy's least_squares: stopped at 3 evaluations, far from the
    minimum of a log 3 mm off the URDF, the fit has not converged (scipy's status 0)."""
    err = _refused(
        tmp_path,
        _lines(sim),
        "the fit did not converge",
        "--max-evaluations 3",
        extra=("--max-evaluations", "3"),
    )
    assert "log.csv" in err and "Traceback" not in err


def test_the_evaluation_limit_through_the_library(sim):
    """The same condition from Python, and a limit high enough leaves the fit as it was."""
    import tempfile
    from pathlib import Path

    from baxter_dh_cli.analysis import trajectory
    from baxter_dh_cli.calibration import identify
    from baxter_dh_cli.calibration import log as log_mod
    from baxter_dh_cli.errors import CalibrationError
    from baxter_dh_cli.model import chain
    from baxter_dh_cli.source import load

    _, urdf = load.load_and_parse(None)
    left = chain.extract(urdf, "left_arm_mount", "left_gripper")
    with tempfile.TemporaryDirectory() as tmp:
        path = str(Path(tmp) / "log.csv")
        Path(path).write_text(make_log.csv_text(sim, range(FIT)))
        log = log_mod.from_measured(path, trajectory.read_measured(path, left.variables, points=True))
    with pytest.raises(CalibrationError, match=r"did not converge \(stopped at --max-evaluations 1 "):
        identify.calibrate(left, log, identify.Options(max_evaluations=1, folds=0))
    free = identify.calibrate(left, log, identify.Options(folds=0))
    capped = identify.calibrate(left, log, identify.Options(max_evaluations=10_000, folds=0))
    np.testing.assert_array_equal(capped.x, free.x)
    assert free.after.rms_mm < 0.05  # converged, at the tracker's noise

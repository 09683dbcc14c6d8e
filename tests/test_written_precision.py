"""Rounding judged by the digits a number is written with (issue 19, item 3).

An <origin rpy> value is a right angle rounded when k·pi/2 lies within idealise.MARGIN units of
its last written digit (3 significant digits or more); a value written to 16 digits is a
calibration and kept. The expectations are the numbers' own decimal expansions, worked out by
hand in the comments; the end-to-end tests measure the table against the URDF's FK as written.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from paths import FIXTURES
from test_schema import validate

from baxter_dh_cli import api
from baxter_dh_cli.model import conditioning, idealise, kinematics, verify

CALIBRATED = FIXTURES / "calibrated" / "ur5e_calibrated.urdf"
ARM5 = FIXTURES / "rounded" / "arm5_1_5708.urdf"

# (written, quarter turns meant or None): miss from k·pi/2 in units of the last digit in brackets.
PINNED = [
    ("1.5708", 1),  # 3.67e-6 short of pi/2 (0.04 units of 1e-4): rounded
    ("1.570796325", 1),  # 1.79e-9 (1.79 units of 1e-9): pi/2 from a cut pi, 3.14159265 / 2
    ("1.57079632679", 1),  # 4.9e-12 (0.49 units)
    ("3.14159", 2),  # 2.65e-6 (0.27 units of 1e-5)
    ("1.57", 1),  # 7.96e-4 (0.08 units of 1e-2): pi/2 at 3 digits
    ("-1.5707963", -1),  # 2.68e-8 (0.27 units)
    ("3.141592653", 2),  # 5.9e-10 (0.59 units): pi cut
    ("1.5707", 1),  # 9.6e-5 (0.96 units of 1e-4): pi/2 cut, not rounded
    ("1.5706", 1),  # 1.96 units: inside the margin
    ("4.7124", 3),  # 3pi/2 = 4.712389 (0.11 units)
    ("1.5707963267948966", 1),  # a xacro ${pi/2}: the float nearest pi/2
    ("6.123233995736766e-17", 0),  # cos(pi/2) as a float: noise, made 0
    ("1.5705", None),  # 2.96 units: outside
    ("1.55", None),  # 2.08 units of 1e-2
    ("1.57075", None),  # 4.63 units of 1e-5 (minitaur): deliberate or not, not pi/2 as written
    ("1.570574628716651", None),  # a UR calibration, 2.2e-4 off, 16 digits
    ("-1.548008713043976e-05", None),  # 16 digits near 0: never 0 at its precision
    ("1.570796326589793", 1),  # 16 digits, 2.05e-10 short (ur_description): below idealise.FLOOR
    ("1.570796316794897", None),  # 16 digits, 1e-8 short of pi/2: a calibration's value, kept
    ("0.00001", None),  # 1 significant digit: 1e-5 is not 0 written to 5 decimals
    ("-1.5e-05", None),  # 2 significant digits, 15 units from 0
    ("1.6", None),  # 2 significant digits: an angle someone chose
    ("3", None),
    ("0", 0),  # exactly 0: exact already
]


@pytest.mark.parametrize(("text", "turns"), PINNED)
def test_a_value_is_a_right_angle_only_at_the_precision_written(text, turns):
    assert idealise.quarter_turns(text) == turns


def test_digits_are_counted_as_written():
    assert idealise.digits("1.5708") == (5, pytest.approx(1e-4))
    assert idealise.digits("-1.5e-05") == (2, pytest.approx(1e-6))
    assert idealise.digits("0.0012") == (2, pytest.approx(1e-4))
    assert idealise.digits("0") == (0, 1.0)
    assert idealise.digits("1.570574628716651") == (16, pytest.approx(1e-15))


def _old_window(text: str, tol: float) -> bool:
    """The rule before: idealised when a rotation entry of Rx(value) misses 0 by at most tol."""
    v = float(text)
    entries = np.abs([math.cos(v), math.sin(v)])
    return bool(((entries <= tol) & (entries != 0)).any())


@pytest.mark.parametrize("tol", [1e-4, 2e-3, 1e-5])
def test_a_window_around_ideal_values_fails_the_pinned_rule(tol):
    """A window, at the old 1e-4 or raised to 2e-3 or lowered, disagrees with the digits."""
    wrong = [text for text, turns in PINNED if _old_window(text, tol) != (turns not in (None, 0))]
    assert wrong, f"a window of {tol:g} rad passes the pinned rule"


@pytest.mark.parametrize(
    ("name", "value"),
    [("MARGIN", 1.0), ("MARGIN", 5.0), ("MARGIN", 0.5), ("MIN_DIGITS", 2), ("FLOOR", 1e-8), ("FLOOR", 1e-10)],
)
def test_mutated_constants_fail_the_pinned_rule(monkeypatch, name, value):
    monkeypatch.setattr(idealise, name, value)
    wrong = [text for text, turns in PINNED if idealise.quarter_turns(text) != turns]
    assert wrong, f"{name} = {value} passes the pinned rule"


def test_a_calibrated_description_converts_as_calibrated():
    """UR5e with a factory calibration written to 16 digits: nothing is idealised; the table is
    exact against the file as written, and its ill-conditioned rows are said."""
    conv = api.convert(str(CALIBRATED), base="base", tip="tool0", samples=200)
    assert conv.idealisation is None and conv.report.passed
    q = np.random.default_rng(3).uniform(-3, 3, size=(50, 6))
    np.testing.assert_allclose(
        kinematics.dh_fk(conv.model, q), kinematics.chain_fk(conv.chain, q), rtol=0, atol=1e-9
    )
    pairs = {c.rows: c for c in conv.conditioning}
    assert set(pairs) == {(2, 3), (3, 4)}
    for c in pairs.values():  # the axes, from the chain's own frames at the zero pose
        frames = kinematics.chain_frames(conv.chain, np.zeros(6))
        i, j = c.rows[0] - 1, c.rows[1] - 1
        u = frames[i][:3, :3] @ conv.chain.joints[i].axis
        v = frames[j][:3, :3] @ conv.chain.joints[j].axis
        assert c.angle == pytest.approx(math.asin(np.linalg.norm(np.cross(u, v))), rel=1e-9)
        assert c.distance > conditioning.size(conv.chain) and c.d_per_urad == pytest.approx(
            c.distance / c.angle * 1e-6
        )
        assert max(abs(conv.model.rows[i].d), abs(conv.model.rows[j].d)) > 100
    lines = [n for n in conv.notices if n.startswith("ill-conditioned rows")]
    assert len(lines) == 2 and all("µrad" in n and "rtb-python-ets" in n and "--urdf-out" in n for n in lines)


def test_the_conditioning_is_in_the_json(tmp_path):
    from typer.testing import CliRunner

    from baxter_dh_cli.cli import app

    r = CliRunner().invoke(
        app, ["convert", str(CALIBRATED), "--base", "base", "--tip", "tool0", "-f", "json", "-n", "20"]
    )
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    validate(doc)
    assert doc["idealisation"] is None
    assert [c["rows"] for c in doc["conditioning"]] == [[2, 3], [3, 4]]
    assert all(c["d_per_urad_m"] > 0.01 for c in doc["conditioning"])
    assert "ill-conditioned rows 2, 3" in r.stderr


def test_a_well_conditioned_table_has_no_conditioning_notice():
    conv = api.convert(None, chain="left", samples=0)
    assert conv.conditioning == () and not any(n.startswith("ill-conditioned") for n in conv.notices)


def test_1_57_is_pi_over_2_and_the_notice_says_how_far_that_moves_the_table(tmp_path):
    path = tmp_path / "arm5_1_57.urdf"
    path.write_text(ARM5.read_text().replace("1.5708", "1.57"))
    conv = api.convert(str(path), samples=200)
    rows = conv.model.rows
    assert rows[1].d == 0 and rows[3].d == 0  # the axes meant parallel are parallel
    assert conv.idealisation is not None
    assert set(conv.idealisation.rounding.values) == {"shoulder", "wrist_roll"}
    # The distance said is the table's from the URDF as written: 7.96e-4 rad over the arm.
    distance = verify.check(conv.idealisation.written_chain, conv.model, samples=200)
    assert distance.max_orientation == pytest.approx(conv.idealisation.distance.max_orientation)
    assert distance.max_orientation > 7e-4
    (notice,) = conv.notices
    assert "shoulder, wrist_roll (written 1.57)" in notice and f"{distance.max_position_mm:.3g} mm" in notice
    assert f"{distance.max_orientation_mrad:.3g} mrad" in notice


def test_1_5705_is_kept_as_written(tmp_path):
    path = tmp_path / "arm5_1_5705.urdf"
    path.write_text(ARM5.read_text().replace("1.5708", "1.5705"))
    conv = api.convert(str(path), samples=100)
    assert conv.idealisation is None and conv.report.passed
    # alpha1 is the 1.5705 written (3e-4 short of a right angle), not pi/2, and the wrist's d
    # carries what that costs: 0.01 m * (1 - cos 2.96e-4) and 0.05 m * sin 2.96e-4 as written.
    assert conv.model.rows[0].alpha == 1.5705 and conv.model.rows[3].alpha == 1.5705
    assert conv.model.rows[3].d != 0


def test_a_calibration_beyond_what_a_table_can_hold_is_refused_saying_why(tmp_path):
    """2.7e-8 rad written to 16 digits (above FLOOR): kept, and the exact table would need d =
    0.1 m / 2.7e-8 = 3.7e6 m, beyond what a description may hold; the error says what to use."""
    import urdfgen
    from urdfgen import J

    from baxter_dh_cli.errors import ConversionError

    joints = [J(), J(xyz=(0.1, 0.0, 0.0), rpy=(0.0, 1.570796299999999, 0.0), axis=(-1, 0, 0)), J()]
    path = tmp_path / "near.urdf"
    path.write_text(urdfgen.serial(joints))
    with pytest.raises(ConversionError, match=r"d = 3\.73\d*e\+06 m.*not rounding.*rtb-python-ets"):
        api.convert(str(path), samples=0)


@pytest.mark.parametrize("tol", [1e-4, 2e-3])
def test_the_end_to_end_tests_catch_a_window_rule(monkeypatch, tmp_path, tol):
    """With the old window rule put back (an angle within tol of a right angle is one), the
    calibrated UR5e is idealised (1e-4: its 1.5e-5 and 2.1e-6 misses) or 1.57 (2e-3) is: one of
    the two end-to-end verdicts above flips."""

    def window(text, value=None):
        v = float(text) if value is None else value
        k = round(v / (math.pi / 2))
        return k if abs(v - k * math.pi / 2) <= tol else None

    monkeypatch.setattr(idealise, "quarter_turns", window)
    calibrated = api.convert(str(CALIBRATED), base="base", tip="tool0", samples=0)
    path = tmp_path / "arm5_1_57.urdf"
    path.write_text(ARM5.read_text().replace("1.5708", "1.57"))
    rounded = api.convert(str(path), samples=0)
    assert calibrated.idealisation is not None or rounded.idealisation is None

"""The conventional placement: random chains verify in both placements, with no more offset.

For random chains (the generator of test_properties.py) both placements verify to 1e-12 as the
solver computes them, the written table (numbers.written) within its stated bound, and the
conventional table's sum of |offset| (revolute offsets and prismatic thetas, wrapped to
(-pi, pi]) is never larger than the joint placement's.
"""

from __future__ import annotations

import math

import numpy as np
import urdfgen
from hypothesis import HealthCheck, given, settings
from test_properties import pair_sines, random_chains

from baxter_dh_cli import api
from baxter_dh_cli.model import dh, numbers, verify

EXACT = 1e-12
SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def offset_sum(model) -> float:
    angles = [r.offset if r.type == "revolute" else r.theta for r in model.rows]
    return sum(abs(math.remainder(a, 2 * math.pi)) for a in angles)


@SETTINGS
@given(random_chains)
def test_both_placements_verify_and_conventional_has_no_more_offset(joints):
    if any(1e-12 < s < 1e-3 for s in pair_sines(joints)):  # nearly parallel: see test_solver.py
        return
    chain = urdfgen.extract(urdfgen.serial(joints))
    for convention in dh.CONVENTIONS:
        conventional = dh.solve(chain, convention, "conventional")
        joint = dh.solve(chain, convention, "joint")
        for model in (conventional, joint):
            report = verify.check(chain, model, samples=30, seed=3, tolerance=EXACT)
            assert report.passed, (convention, report.max_position, report.max_orientation)
            written = numbers.written(model)
            bound = (2 * len(model.rows) + 2) * numbers.BOUND + EXACT
            report = verify.check(chain, written, samples=30, seed=3, tolerance=bound)
            assert report.passed, (convention, "written", report.max_position, report.max_orientation)
        assert offset_sum(conventional) <= offset_sum(joint) + 1e-9


def test_baxter_keeps_the_papers_table_and_base():
    conv = api.convert(chain="left", samples=50)
    assert [r.d for r in conv.model.rows] == [0.27035, 0, 0.36442, 0, 0.37429, 0, 0.387225]
    assert [r.a for r in conv.model.rows] == [0.069, 0, 0.069, 0, 0.01, 0, 0]
    assert [r.offset for r in conv.model.rows] == [0, math.pi / 2, 0, 0, 0, 0, 0]
    np.testing.assert_array_equal(conv.model.base[:3, 3], [0.055695, 0, 0.011038])
    assert conv.placement == "conventional"


def test_frame0_on_the_base_when_axis1_is_its_z_axis():
    # Joint 1 0.4 m up the base's z axis: d1 = 0.4 and base = identity; the joint placement puts
    # the 0.4 in base instead. Off the axis (x = 0.1), frame 0 stays at joint 1 in both.
    up = [urdfgen.J(xyz=(0, 0, 0.4)), urdfgen.J(xyz=(0.3, 0, 0), axis=(0, 0, 1))]
    chain = urdfgen.extract(urdfgen.serial(up))
    model = dh.solve(chain, "standard")
    assert model.rows[0].d == 0.4 and np.allclose(model.base, np.eye(4))
    old = dh.solve(chain, "standard", "joint")
    assert old.rows[0].d == 0 and old.base[2, 3] == 0.4
    aside = [urdfgen.J(xyz=(0.1, 0, 0.4)), urdfgen.J(xyz=(0.3, 0, 0), axis=(0, 0, 1))]
    chain = urdfgen.extract(urdfgen.serial(aside))
    assert dh.solve(chain, "standard").base[0, 3] == 0.1


def test_x_direction_takes_the_sign_that_zeroes_the_offset():
    # Two parallel z axes with the second 0.3 m along -x: the joint placement writes a = 0.3 and
    # offset 180°; the conventional one a = -0.3 and offset 0.
    joints = [urdfgen.J(), urdfgen.J(xyz=(-0.3, 0, 0))]
    chain = urdfgen.extract(urdfgen.serial(joints))
    conventional, joint = dh.solve(chain, "standard"), dh.solve(chain, "standard", "joint")
    assert conventional.rows[0].a == -0.3 and conventional.rows[0].offset == 0
    assert joint.rows[0].a == 0.3 and abs(joint.rows[0].offset) == math.pi


def _old_table(tmp_path, fmt, convention="standard"):
    """A table as the tool wrote it before the conventional placement: the solver's joint
    placement of the URDF as written, unrounded, without the new JSON fields."""
    import dataclasses

    from baxter_dh_cli import export

    conv = api.convert(chain="left", convention=convention, samples=0, placement="joint", exact=True)
    conv = dataclasses.replace(conv, model=dh.solve(conv.chain, convention, "joint"))
    text = export.render(conv, fmt)
    if fmt == "json":
        import json

        doc = json.loads(text)
        del doc["placement"], doc["idealisation"]
        text = json.dumps(doc)
    path = tmp_path / f"old.{fmt}"
    path.write_text(text)
    return path


def test_a_table_written_before_still_compares_exact(tmp_path):
    from baxter_dh_cli.analysis import compare

    for convention in dh.CONVENTIONS:
        for fmt in ("json", "csv"):
            path = _old_table(tmp_path, fmt, convention)
            assert "e-13" in path.read_text()  # the old float noise is there
            for exact, bound_mm in ((True, 1e-9), (False, 1e-6)):  # as written; idealised (1e-9 m)
                doc = compare.compare(
                    dh_table=str(path), chain="left", convention=convention, samples=100, exact=exact
                ).document()
                assert doc["max_position_mm"] < bound_mm, (convention, fmt, exact)
                assert doc["max_orientation_mrad"] < bound_mm, (convention, fmt, exact)


def test_check_says_placement_changed(tmp_path):
    from baxter_dh_cli import export
    from baxter_dh_cli.analysis import drift

    old = _old_table(tmp_path, "json").read_text()
    ur = str(__import__("paths").FIXTURES / "datasheets" / "ur5.urdf")
    new = export.render(api.convert(chain="left", samples=0, placement="joint"), "json")
    assert drift.placement_changed(old, new) is None  # same placement: numbers only
    new = export.render(api.convert(chain="left", samples=0), "json")
    assert drift.placement_changed(old, new) == "joint -> conventional"
    # UR5: every row's numbers move, the model does not: one line instead of the diff.
    before = export.render(api.convert(ur, base="base", tip="tool0", samples=0, placement="joint"), "json")
    after = export.render(api.convert(ur, base="base", tip="tool0", samples=0), "json")
    assert drift.differs(before, after, 1e-9)
    message = drift.diff(before, after, "ur5.json")
    assert message.startswith("ur5.json: placement changed (joint -> conventional)") and "\n" not in message
    # A real change of the model is still a diff.
    import json

    doc = json.loads(after)
    doc["joints"][0]["d"] += 0.001
    assert drift.placement_changed(before, json.dumps(doc)) is None


def test_check_of_a_folder_written_with_the_old_placement(tmp_path):
    from typer.testing import CliRunner

    from baxter_dh_cli.cli import app

    ur = str(__import__("paths").FIXTURES / "datasheets" / "ur5.urdf")
    out = tmp_path / "models"
    out.mkdir()
    runner = CliRunner()
    r = runner.invoke(
        app, ["convert", ur, "--chain", "arm", "-d", str(out), "-n", "20", "--placement", "joint"]
    )
    assert r.exit_code == 0, r.stderr
    r = runner.invoke(app, ["convert", ur, "--chain", "arm", "-d", str(out), "-n", "20", "--check"])
    assert r.exit_code == 1
    said = " ".join(r.stderr.split())  # the console wraps long lines at its width
    assert "placement changed (joint -> conventional)" in said
    assert "@@" not in r.stderr  # no diff of the numbers
    r = runner.invoke(
        app, ["convert", ur, "--chain", "arm", "-d", str(out), "-n", "20", "--check", "--placement", "joint"]
    )
    assert r.exit_code == 0, r.stderr


def test_check_says_placement_changed_in_every_format(tmp_path):
    """CSV and the scripts carry no placement field: --check renders them in the other placement
    too, and a committed file equal to that is one line, not a diff of every number."""
    from typer.testing import CliRunner

    from baxter_dh_cli.cli import app

    ur = str(__import__("paths").FIXTURES / "datasheets" / "ur5.urdf")
    out = tmp_path / "m"
    formats = ["-f", "json", "-f", "csv", "-f", "rtb-matlab", "-f", "rtb-python"]
    written = CliRunner().invoke(
        app, ["convert", ur, "--out-dir", str(out), *formats, "--placement", "joint", "-n", "5"]
    )
    assert written.exit_code == 0, written.stderr
    r = CliRunner().invoke(app, ["convert", ur, "--out-dir", str(out), *formats, "-n", "5", "--check"])
    assert r.exit_code == 1  # still a difference: the committed files need regenerating
    lines = r.stderr.splitlines()
    for name in ("ur5_arm.json", "ur5_arm.csv", "ur5_arm.m", "ur5_arm.py"):
        assert any(name in line and "placement changed (joint -> conventional)" in line for line in lines), (
            name
        )
    assert not any(line.startswith(("+", "-", "@@")) for line in lines), r.stderr
    # a real change of the model is still a diff, in any format
    csv = out / "ur5_arm.csv"
    csv.write_text(csv.read_text().replace("0.10914999998", "0.2"))
    r = CliRunner().invoke(app, ["convert", ur, "--out-dir", str(out), *formats, "-n", "5", "--check"])
    assert r.exit_code == 1 and any(line.startswith("+") for line in r.stderr.splitlines())


def test_a_tool_that_turns_anyway_frees_the_last_x():
    """UR5 to its flange (x along tool0's z): frame 6 is tool0, rigidly attached to the same
    joint, so no row needs a 180° offset and the rows are tool0's (to tool0 the tool is the
    identity)."""
    ur = str(__import__("paths").FIXTURES / "datasheets" / "ur5.urdf")
    conv = api.convert(ur, base="base", tip="flange", samples=200)
    assert conv.report.passed
    assert [row.offset for row in conv.model.rows] == [0.0] * 6
    turn = conv.model.tool[:3, :3]
    assert not np.allclose(turn, np.eye(3))  # the flange's frame is not frame 6's
    to_tool0 = api.convert(ur, base="base", tip="tool0", samples=200)
    assert to_tool0.report.passed and np.allclose(to_tool0.model.tool[:3, :3], np.eye(3))
    # the same rows as the datasheet's (only the tool changes with the tip)
    assert conv.model.rows == to_tool0.model.rows


def test_a_free_last_frame_has_no_offset():
    """No link on the last joint is a DH frame (a tip turned about an oblique axis): frame n
    is free, x_n along x_{n-1}, so row n has no offset and the tool carries the turn."""
    joints = [
        urdfgen.J(),
        urdfgen.J(xyz=(0.3, 0, 0.1), rpy=(0.3, 0.2, 0.1)),
        urdfgen.J(type="fixed", xyz=(0.05, 0.02, 0.1), rpy=(0.4, -0.7, 1.1)),
    ]
    chain = urdfgen.extract(urdfgen.serial(joints))
    for convention in dh.CONVENTIONS:
        model = dh.solve(chain, convention)
        last = model.rows[-1]
        assert last.offset == 0 and (convention == "modified" or (last.a, last.alpha) == (0, 0))
        assert verify.check(chain, model, samples=50, seed=1, tolerance=EXACT).passed

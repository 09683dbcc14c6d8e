"""``plot --pose NAME`` and ``compare --pose``/``--trajectory A,B`` take an SRDF's named poses
(``--srdf``, or the bundled Baxter's own), beside the built-in zero, tuck and untuck.

The expected configurations are the SRDF's numbers read here with lxml (test_srdf_poses), the
poses the URDF's forward kinematics (yourdfpy) at those numbers.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from paths import FIXTURES
from test_srdf_poses import srdf_states
from typer.testing import CliRunner

from baxter_dh_cli.analysis import compare as cmp
from baxter_dh_cli.analysis import trajectory
from baxter_dh_cli.cli import app

UR5 = FIXTURES / "datasheets" / "ur5.urdf"
UR5_SRDF = FIXTURES / "srdf" / "ur5.srdf"
UR5_JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint",
              "wrist_3_joint")  # fmt: skip
runner = CliRunner()

READY = """<?xml version="1.0"?>
<robot name="baxter">
  <group_state name="ready" group="left_arm">
    <joint name="left_s0" value="0.3"/><joint name="left_s1" value="-0.4"/>
    <joint name="left_e0" value="0.5"/><joint name="left_e1" value="1.1"/>
    <joint name="left_w0" value="-0.2"/><joint name="left_w1" value="0.6"/>
    <joint name="left_w2" value="0.7"/>
  </group_state>
</robot>
"""


def srdf_q(name: str) -> list[float]:
    state = srdf_states(UR5_SRDF)[name]
    return [state[j] for j in UR5_JOINTS]


@pytest.fixture(scope="module")
def ur5_table(tmp_path_factory):
    out = tmp_path_factory.mktemp("ur5") / "ur5.json"
    r = runner.invoke(app, ["convert", str(UR5), "--tip", "tool0", "-n", "10", "-o", str(out)])
    assert r.exit_code == 0, r.stderr
    return out


def urdf_tip(q) -> np.ndarray:
    import yourdfpy

    robot = yourdfpy.URDF.load(str(UR5), load_meshes=False, build_scene_graph=True)
    robot.update_cfg(dict(zip(UR5_JOINTS, q, strict=True)))
    return robot.get_transform("tool0", "base_link")


def test_compare_pose_takes_the_srdf_names(ur5_table):
    result = cmp.compare(
        str(UR5), tip="tool0", srdf=str(UR5_SRDF), dh_table=str(ur5_table), poses=["home", "up"]
    )
    np.testing.assert_array_equal(result.q, [srdf_q("home"), srdf_q("up")])
    for k, name in enumerate(("home", "up")):  # the URDF's own FK at the SRDF's numbers (to the
        # URDF as written: compare's is idealised, its rounded angles made exact, 2e-10 away)
        np.testing.assert_allclose(result.reference_poses[k], urdf_tip(srdf_q(name)), atol=1e-9)
    argv = ["compare", str(UR5), "--tip", "tool0", "--srdf", str(UR5_SRDF), "--dh", str(ur5_table)]
    r = runner.invoke(app, [*argv, "--pose", "home", "--pose", "up", "-f", "json"])
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["samples"] == 2 and doc["configurations"] == {"kind": "poses", "poses": ["home", "up"]}
    assert doc["max_position_mm"] < 1e-6  # the exact table at those poses
    assert "home -> up, 2 configurations" in r.stderr


def test_compare_trajectory_through_named_poses(ur5_table):
    result = cmp.compare(str(UR5), tip="tool0", srdf=str(UR5_SRDF), dh_table=str(ur5_table),
                         trajectory_kind="home,up,home", steps=4)  # fmt: skip
    home, up = np.array(srdf_q("home")), np.array(srdf_q("up"))
    assert result.q.shape == (9, 6)
    np.testing.assert_allclose(result.q[0], home, atol=1e-15)
    np.testing.assert_allclose(result.q[2], (home + up) / 2, atol=1e-15)
    np.testing.assert_allclose(result.q[4], up, atol=1e-15)
    np.testing.assert_allclose(result.q[8], home, atol=1e-15)


def test_an_unknown_name_lists_the_known_ones(ur5_table, tmp_path):
    base = ["compare", str(UR5), "--tip", "tool0", "--srdf", str(UR5_SRDF), "--dh", str(ur5_table)]
    for extra in (["--pose", "nope"], ["-t", "home,nope"]):
        r = runner.invoke(app, [*base, *extra])
        assert r.exit_code == 1 and len(r.stderr.strip().splitlines()) == 1, r.stderr
        assert "nope" in r.stderr and "zero, home, up" in r.stderr and "Traceback" not in r.output
    out = tmp_path / "x.png"
    r = runner.invoke(app, ["plot", str(UR5), "--tip", "tool0", "--srdf", str(UR5_SRDF), "--pose", "nope",
                            "-o", str(out)])  # fmt: skip
    assert r.exit_code == 1 and "expected zero, home, up" in r.stderr and not out.exists()


def test_plot_pose_takes_an_srdf_name(tmp_path):
    pytest.importorskip("matplotlib", reason="plot needs the [plot] extra")
    out = tmp_path / "up.svg"
    r = runner.invoke(app, ["plot", str(UR5), "--tip", "tool0", "--srdf", str(UR5_SRDF), "--pose", "up",
                            "-o", str(out)])  # fmt: skip
    assert r.exit_code == 0, r.stderr
    assert "q = up" in out.read_text()  # the title names the pose, not [up]
    s = cmp.setup(str(UR5), tip="tool0", srdf=str(UR5_SRDF))
    np.testing.assert_array_equal(
        trajectory.parse_q("up", s.chain.variables, s.side, named=s.poses), srdf_q("up")
    )


def test_the_bundled_baxter_takes_its_srdf_and_another_one_beside_the_builtins(tmp_path):
    s = cmp.setup(None, chain="left")
    assert set(s.poses) == {"tuck", "untuck"}  # the bundled SRDF's, equal to the built-in table
    for name in ("tuck", "untuck"):
        np.testing.assert_array_equal(s.poses[name], trajectory.baxter_pose(name, s.chain.variables, "left"))
    srdf = tmp_path / "ready.srdf"
    srdf.write_text(READY)
    mine = cmp.setup(None, chain="left", srdf=str(srdf))
    assert set(mine.poses) == {"ready"}
    q = trajectory.parse_q("ready", mine.chain.variables, mine.side, named=mine.poses)
    np.testing.assert_array_equal(q, [0.3, -0.4, 0.5, 1.1, -0.2, 0.6, 0.7])
    tuck = trajectory.parse_q("tuck", mine.chain.variables, mine.side, named=mine.poses)  # still built in
    np.testing.assert_array_equal(tuck, trajectory.baxter_pose("tuck", mine.chain.variables, "left"))
    r = runner.invoke(app, ["compare", "--chain", "left", "--dh", "paper", "--srdf", str(srdf),
                            "--pose", "ready", "--pose", "tuck", "-f", "json"])  # fmt: skip
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["samples"] == 2 and doc["configurations"]["poses"] == ["ready", "tuck"]
    bad = runner.invoke(
        app, ["compare", "--chain", "left", "--dh", "paper", "--srdf", str(srdf), "--pose", "x"]
    )
    assert bad.exit_code == 1 and "expected zero, ready, tuck, untuck" in bad.stderr

"""The engineer's defaults (issue 18.5): the chain taken without --tip, and the messages that say
what to type next.

- A description with one arm (where the tree branches into a hand's fingers) converts that arm
  by default; a candidates list puts arms first and leaves out chains that would be refused.
- A --tip that does not exist lists the tips; a folder without --out-dir says to add it; a
  floating joint names the link to pass as --base; ``chains`` of a description without moving
  joints says so; a mimic row shows its master's q.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pybullet_data
import pytest
import urdfgen
from paths import FIXTURES
from typer.testing import CliRunner

from baxter_dh_cli import api
from baxter_dh_cli.cli import app
from baxter_dh_cli.errors import ChainError

runner = CliRunner()
PANDA_HAND = FIXTURES / "datasheets" / "panda_hand.urdf"
XARM = Path(pybullet_data.getDataPath()) / "xarm" / "xarm6_with_gripper.urdf"


def run(*args: str):
    return runner.invoke(app, list(args))


def test_panda_with_its_hand_defaults_to_the_arm():
    r = run("convert", str(PANDA_HAND), "-f", "json", "-n", "20", "-q")
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    assert (doc["base_link"], doc["tip_link"]) == ("panda_link0", "panda_hand")
    assert [j["name"] for j in doc["joints"]] == [f"panda_joint{i}" for i in range(1, 8)]
    # the same arm `chains` shows
    found = json.loads(run("chains", str(PANDA_HAND), "-f", "json").stdout)
    (arm,) = found["arms"]
    assert arm["tip"] == doc["tip_link"]


def test_xarm_with_its_gripper_defaults_to_the_arm():
    conv = api.convert(str(XARM), samples=20)
    found = json.loads(run("chains", str(XARM), "-f", "json").stdout)
    (arm,) = found["arms"]
    assert (conv.model.base_link, conv.model.tip_link) == (arm["base"], arm["tip"])
    assert list(conv.model.joint_names) == arm["joints"] == [f"joint{i}" for i in range(1, 7)]
    assert conv.report.passed


def two_pandas(tmp_path) -> Path:
    """Two Panda arms with hands on one table: two arms, so no default."""
    text = PANDA_HAND.read_text()
    body = text[text.index("<robot") : text.index("</robot>")]
    body = body[body.index(">") + 1 :]
    parts = []
    for prefix in ("a_", "b_"):
        parts.append(body.replace('"panda_', f'"{prefix}panda_'))
    mounts = "".join(
        f'<joint name="{p}mount" type="fixed"><parent link="table"/><child link="{p}panda_link0"/>'
        f'<origin xyz="0 {y} 0"/></joint>'
        for p, y in (("a_", 0.5), ("b_", -0.5))
    )
    path = tmp_path / "two_pandas.urdf"
    path.write_text(f'<robot name="two_pandas"><link name="table"/>{"".join(parts)}{mounts}</robot>')
    return path


def test_candidates_list_arms_first_without_refused_chains(tmp_path):
    path = two_pandas(tmp_path)
    with pytest.raises(ChainError) as e:
        api.convert(str(path), samples=0)
    message = str(e.value)
    listed = message[message.index(": ", message.index("--chain")) + 2 :]
    entries = listed.split("; ")
    assert entries[0].startswith("table -> a_panda_hand (arm, 7 joints)")
    assert entries[1].startswith("table -> b_panda_hand (arm, 7 joints)")
    assert "leftfinger" in listed  # a finger chain is a chain one may convert
    assert "rightfinger" not in listed  # it mimics the left finger, off its chain: refused
    assert "4 candidate chains" in message and "baxter-dh chains" in message
    # each chain the list offers converts
    for entry in entries:
        tip = entry.split(" -> ")[1].split(" (")[0]
        assert api.convert(str(path), tip=tip, samples=5).report.passed


def test_an_unknown_tip_lists_the_tips_and_points_to_chains():
    r = run("convert", str(FIXTURES / "datasheets" / "ur5.urdf"), "--tip", "tool1", "-q")
    assert r.exit_code == 1
    line = r.stderr.strip()
    assert "\n" not in line and "no link 'tool1'" in line
    assert "tips: tool0" in line and "flange" in line and "baxter-dh chains" in line


def test_a_folder_without_out_dir_says_to_add_it():
    r = run("convert", str(FIXTURES / "datasheets"), "-q")
    assert r.exit_code == 1
    assert "is a directory" in r.stderr and "add --out-dir" in r.stderr


def test_a_floating_joint_on_the_default_chain_names_the_base():
    joints = [urdfgen.J(type="floating", limit=None, axis=None, name="free"), urdfgen.J(), urdfgen.J()]
    xml = urdfgen.serial(joints)
    r = runner.invoke(app, ["convert", "-", "-q"], input=xml)
    assert r.exit_code == 1, r.stderr
    assert "joint 'free' is floating" in r.stderr and "--base link1" in r.stderr
    # and that base converts
    r = runner.invoke(app, ["convert", "-", "--base", "link1", "-q", "-f", "json"], input=xml)
    assert r.exit_code == 0, r.stderr


def test_chains_without_moving_joints_says_so():
    xml = urdfgen.serial([urdfgen.J(type="fixed"), urdfgen.J(type="fixed")])
    r = runner.invoke(app, ["chains", "-"], input=xml)
    assert r.exit_code == 0, r.stderr
    assert "no moving joints" in r.stdout


def mimic_robot() -> str:
    """Seven joints, drive_joint the 7th, a finger that follows it 49.8° on."""
    joints = [urdfgen.J(xyz=(0, 0, 0.1)) for _ in range(6)]
    joints.append(urdfgen.J(xyz=(0.1, 0, 0), name="drive_joint"))
    joints.append(urdfgen.J(xyz=(0.05, 0, 0), name="finger", mimic=("drive_joint", 1.0, math.radians(49.8))))
    return urdfgen.serial(joints)


@pytest.mark.parametrize("fmt", ["table", "markdown"])
def test_a_mimic_row_shows_its_master(fmt):
    r = runner.invoke(app, ["convert", "-", "-f", fmt, "-n", "5", "-q"], input=mimic_robot())
    assert r.exit_code == 0, r.stderr
    (row,) = [line for line in r.stdout.splitlines() if "finger (mimic" in line]
    assert "q7 + 49.8°" in row and "q8" not in row


def test_a_mimic_row_shows_its_master_in_latex():
    r = runner.invoke(app, ["convert", "-", "-f", "latex", "-n", "5", "-q"], input=mimic_robot())
    assert r.exit_code == 0, r.stderr
    (row,) = [line for line in r.stdout.splitlines() if line.startswith("8 & finger")]
    assert "q_7 + " in row and "q_8" not in row

"""Manufacturers' DH tables come out of the URDFs row for row, base and tool the identity.

Typed from the manufacturers' documents:

- Universal Robots, "DH Parameters for calculations of kinematics and dynamics"
  (universal-robots.com, articles/ur/application-installation): UR5 (CB3) d1 = 0.089159,
  a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823; UR10 (CB3) d1 = 0.1273,
  a2 = -0.612, a3 = -0.5723, d4 = 0.163941, d5 = 0.1157, d6 = 0.0922; alpha = [pi/2, 0, 0, pi/2,
  -pi/2, 0], theta offsets 0. Standard DH, from the controller's 'base' frame to 'tool0'.
- Franka Emika, Panda robot, "Denavit-Hartenberg parameters" (the FCI documentation, control
  parameters): modified (Craig) DH, d = [0.333, 0, 0.316, 0, 0.384, 0, 0],
  a = [0, 0, 0, 0.0825, -0.0825, 0, 0.088], alpha = [0, -90, 90, 90, -90, 90, 90] degrees,
  offsets 0, then the flange d = 0.107.

The UR URDFs are fixtures/datasheets/ur5.urdf and ur10.urdf (ur_description's layout and its
default_kinematics.yaml numbers; rtb-data does not ship UR) and ur5_ros1.urdf (ROS 1's layout:
a world link, the pan joint straight on base_link, ee_link); the Panda is rtb-data's
qut_frankie_description panda_arm.urdf.xacro, as tests/test_real_robots.py reads it, and
fixtures/datasheets/panda_hand.urdf (franka_description's layout, with the hand and fingers).

With ``--tip`` alone (the base is then the root) the rows are the datasheet's too: frame 0 is
looked for among the links rigidly attached to the root (UR: ``base``), and ``base`` carries the
root -> that link. And every tip rigidly attached to the last joint gives the same rows.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from paths import FIXTURES
from test_real_robots import RTB_PACKAGES, RTB_XACRO

from baxter_dh_cli import api

TOL = 1e-6
HALF = math.pi / 2
UR_ALPHA = (HALF, 0.0, 0.0, HALF, -HALF, 0.0)
UR = {
    "ur5": ((0.089159, 0, 0, 0.10915, 0.09465, 0.0823), (0, -0.425, -0.39225, 0, 0, 0)),
    "ur10": ((0.1273, 0, 0, 0.163941, 0.1157, 0.0922), (0, -0.612, -0.5723, 0, 0, 0)),
}
PANDA = RTB_XACRO / "qut_frankie_description" / "robots" / "panda_arm.urdf.xacro"
PANDA_D = (0.333, 0, 0.316, 0, 0.384, 0, 0)
PANDA_A = (0, 0, 0, 0.0825, -0.0825, 0, 0.088)
PANDA_ALPHA = tuple(math.radians(v) for v in (0, -90, 90, 90, -90, 90, 90))
FLANGE = 0.107
PANDA_HAND = FIXTURES / "datasheets" / "panda_hand.urdf"
RZ_PI = np.diag([-1.0, -1.0, 1.0, 1.0])  # UR's 'base' in base_link (and world): pi about z


def rows(conv):
    return [(r.d, r.a, r.alpha, r.offset) for r in conv.model.rows]


def assert_table(conv, d, a, alpha, base=None, tool=None):
    got = np.array(rows(conv))
    expected = np.array([(di, ai, al, 0.0) for di, ai, al in zip(d, a, alpha, strict=True)])
    np.testing.assert_allclose(got, expected, atol=TOL)
    np.testing.assert_allclose(conv.model.base, np.eye(4) if base is None else base, atol=TOL)
    np.testing.assert_allclose(conv.model.tool, np.eye(4) if tool is None else tool, atol=TOL)
    assert conv.report.passed
    assert conv.report.max_position < 1e-12 and conv.report.max_orientation < 1e-12


@pytest.mark.parametrize("robot", sorted(UR))
def test_universal_robots_table_from_base_to_tool0(robot):
    d, a = UR[robot]
    path = str(FIXTURES / "datasheets" / f"{robot}.urdf")
    conv = api.convert(path, base="base", tip="tool0", samples=200)
    assert_table(conv, d, a, UR_ALPHA)
    # Written as a person writes it: the datasheet's own decimals, right angles exactly pi/2.
    assert [r.a for r in conv.model.rows][1:3] == list(a[1:3])
    assert [r.alpha for r in conv.model.rows] == list(UR_ALPHA)
    # The preset names the same frames.
    preset = api.convert(path, chain="arm", samples=0)
    assert (preset.model.base_link, preset.model.tip_link) == ("base", "tool0")


def test_universal_robots_joint_placement_is_the_old_table():
    # The joint placement (the tool's tables before): frame 0 at joint 1, its height in base,
    # a >= 0 paid with 180° offsets (rows 2 and 3 of the UR5).
    path = str(FIXTURES / "datasheets" / "ur5.urdf")
    conv = api.convert(path, base="base", tip="tool0", placement="joint")
    first, second, third = conv.model.rows[:3]
    assert first.d == 0 and conv.model.base[2, 3] == pytest.approx(0.089159)
    assert second.a == pytest.approx(0.425) and third.a == pytest.approx(0.39225)
    assert abs(abs(second.offset) - math.pi) < 1e-12
    assert conv.report.passed


def test_universal_robots_from_base_link_keeps_d1_and_turns_the_base():
    # From ROS's base_link (x forward, pi about z from the controller's base): frame 0 keeps
    # joint 1's x (offset 0) on base_link's z axis, so d1 is the height and base = Rz(pi).
    conv = api.convert(str(FIXTURES / "datasheets" / "ur5.urdf"), base="base_link", tip="tool0")
    assert conv.model.rows[0].d == 0.089159 and conv.model.rows[0].offset == 0
    np.testing.assert_allclose(conv.model.base, np.diag([-1.0, -1.0, 1.0, 1.0]), atol=1e-15)


def tz(d):
    t = np.eye(4)
    t[2, 3] = d
    return t


def test_panda_modified_table():
    # To the flange (panda_link8): the flange's d joins row 7, the tool stays the identity.
    conv = api.convert(
        str(PANDA), package_paths=RTB_PACKAGES, base="panda_link0", tip="panda_link8", convention="modified"
    )
    assert_table(conv, (*PANDA_D[:6], FLANGE), PANDA_A, PANDA_ALPHA)
    # To panda_link7, the same joint: the same rows; the tool comes back from the flange.
    conv = api.convert(
        str(PANDA), package_paths=RTB_PACKAGES, base="panda_link0", tip="panda_link7", convention="modified"
    )
    assert_table(conv, (*PANDA_D[:6], FLANGE), PANDA_A, PANDA_ALPHA, tool=tz(-FLANGE))


UR_TIP_ALONE = [
    ("ur5.urdf", "ur5", "base_link"),
    ("ur10.urdf", "ur10", "base_link"),
    ("ur5_ros1.urdf", "ur5", "world"),  # ROS 1's layout: the pan joint on base_link, under world
]


@pytest.mark.parametrize(("name", "robot", "root"), UR_TIP_ALONE, ids=[n for n, _, _ in UR_TIP_ALONE])
def test_universal_robots_table_with_tip_alone(name, robot, root):
    """--tip tool0 alone (the README's example): the root is the base, frame 0 is UR's 'base'
    frame (rigidly attached to it, pi about z), which ``base`` carries: the datasheet's rows."""
    d, a = UR[robot]
    conv = api.convert(str(FIXTURES / "datasheets" / name), tip="tool0", samples=200)
    assert conv.model.base_link == root
    assert_table(conv, d, a, UR_ALPHA, base=RZ_PI)
    assert [r.a for r in conv.model.rows][1:3] == list(a[1:3])
    assert [r.alpha for r in conv.model.rows] == list(UR_ALPHA)


@pytest.mark.parametrize(
    "path", [PANDA, PANDA_HAND], ids=["rtb-data/panda_arm.urdf.xacro", "fixtures/panda_hand.urdf"]
)
def test_panda_table_with_tip_alone(path):
    conv = api.convert(str(path), package_paths=RTB_PACKAGES, tip="panda_link8", convention="modified")
    assert conv.model.base_link == "panda_link0"
    assert_table(conv, (*PANDA_D[:6], FLANGE), PANDA_A, PANDA_ALPHA)


def rz(angle):
    c, s = math.cos(angle), math.sin(angle)
    t = np.eye(4)
    t[:2, :2] = [[c, -s], [s, c]]
    return t


def test_panda_with_its_hand_converts_the_arm_by_default():
    """No --tip: the arm (panda_link0 -> panda_hand, where the fingers branch) is the default,
    with the datasheet's rows (no -45° on row 7: the hand's turn is in the tool)."""
    conv = api.convert(str(PANDA_HAND), convention="modified", samples=200)
    assert (conv.model.base_link, conv.model.tip_link) == ("panda_link0", "panda_hand")
    assert_table(conv, (*PANDA_D[:6], FLANGE), PANDA_A, PANDA_ALPHA, tool=rz(-math.pi / 4))


@pytest.mark.parametrize(
    ("name", "tips", "convention"),
    [
        ("ur5.urdf", ("tool0", "flange", "wrist_3_link", "ft_frame"), "standard"),
        ("ur5_ros1.urdf", ("tool0", "ee_link", "wrist_3_link"), "standard"),
        ("panda_hand.urdf", ("panda_link8", "panda_link7", "panda_hand", "panda_hand_tcp"), "modified"),
        ("panda_hand.urdf", ("panda_link8", "panda_link7", "panda_hand", "panda_hand_tcp"), "standard"),
    ],
)
def test_tips_on_the_same_last_joint_give_the_same_rows(name, tips, convention):
    """Only the tool changes with the tip (usage.md): the rows of the first tip (the datasheet
    frame) for every tip, each tool the fixed transform from that frame to the tip, exact."""
    from baxter_dh_cli.model import kinematics

    path = str(FIXTURES / "datasheets" / name)
    first = api.convert(path, tip=tips[0], convention=convention, samples=100)
    for tip in tips[1:]:
        conv = api.convert(path, tip=tip, convention=convention, samples=100)
        assert conv.model.rows == first.model.rows, tip
        np.testing.assert_array_equal(conv.model.base, first.model.base)
        # the tool is frame n -> tip: first's tip pose, then the URDF's first tip -> this tip
        q = np.zeros(len(conv.chain.variables))
        between = np.linalg.inv(kinematics.chain_fk(first.chain, q)) @ kinematics.chain_fk(conv.chain, q)
        np.testing.assert_allclose(conv.model.tool, first.model.tool @ between, atol=1e-12)
        assert conv.report.max_position < 1e-12 and conv.report.max_orientation < 1e-12, tip


def test_base_beside_the_chain_carries_its_fixed_transform():
    # base -> tool0 against base_link -> tool0: the same tip poses once base's pi about z is applied.
    from baxter_dh_cli.model import kinematics

    path = str(FIXTURES / "datasheets" / "ur5.urdf")
    beside = api.convert(path, base="base", tip="tool0", samples=0)
    above = api.convert(path, base="base_link", tip="tool0", samples=0)
    q = np.random.default_rng(4).uniform(-3, 3, size=(20, 6))
    rz = np.diag([-1.0, -1.0, 1.0, 1.0])  # base in base_link: Rz(pi)
    np.testing.assert_allclose(
        rz @ kinematics.chain_fk(beside.chain, q), kinematics.chain_fk(above.chain, q), atol=1e-12
    )
    np.testing.assert_allclose(
        rz @ kinematics.dh_fk(beside.model, q), kinematics.dh_fk(above.model, q), atol=1e-9
    )


def test_chains_lists_the_datasheet_frames():
    from baxter_dh_cli import listing

    found = listing.chains(str(FIXTURES / "datasheets" / "ur10.urdf"))
    named = [{k: v for k, v in c.items() if k != "also"} for c in found["named"]]
    assert named == [
        {
            "name": "arm",
            "base": "base",
            "tip": "tool0",
            "joints": [
                "shoulder_pan_joint",
                "shoulder_lift_joint",
                "elbow_joint",
                "wrist_1_joint",
                "wrist_2_joint",
                "wrist_3_joint",
            ],
        }
    ]


def test_a_base_below_a_moving_joint_is_refused_in_one_line():
    from baxter_dh_cli.errors import ChainError

    with pytest.raises(ChainError, match="runs up through the moving joint 'wrist_3_joint'") as e:
        api.convert(str(FIXTURES / "datasheets" / "ur5.urdf"), base="tool0", tip="base_link_inertia")
    assert "\n" not in str(e.value)

"""Real third-party robot descriptions, converted and verified, with pinocchio as a second opinion.

Every URDF and xacro file that two PyPI packages ship is read: rtb-data (the Robotics Toolbox's
xacro descriptions: KUKA, ABB, Puma 560, Lynxmotion, Trossen, Frankie/Panda, Ridgeback, xArm)
and pybullet (pybullet_data). Every root-to-leaf chain of every description is converted to
standard and modified DH and its forward kinematics compared, at the zero pose and 100 random
configurations, with the URDF chain's (``verify``) and with pinocchio's, an independent URDF
parser and FK engine: base-relative poses ``oMf[base]^-1 · oMf[tip]``, mimic joints computed by
pinocchio itself. Each chain is exact to 1e-9 or refused with a ConversionError; the refusals
are listed below with the reason for each, and the test asserts they are exactly these.

The trap each real file holds is also tested on a small inline URDF, so it stays covered if a
package changes. ``python tests/test_real_robots.py`` prints the results table of
docs/real-robots.md.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio
import pybullet_data
import pytest
import rtbdata

from baxter_dh_cli.errors import ChainError, ConversionError
from baxter_dh_cli.model import chain as chain_mod
from baxter_dh_cli.model import dh, kinematics, verify
from baxter_dh_cli.source import load

SAMPLES = 100
SEED = 7
TOL = 1e-9
CONVENTIONS = ("standard", "modified")

RTB = Path(rtbdata.__file__).resolve().parent
PYBULLET = Path(pybullet_data.getDataPath()).resolve()
RTB_XACRO = RTB / "xacro"
KUKA = RTB_XACRO / "kuka_description"
# rtb-data ships ROS packages under other folder names, without package.xml: the xacros ask
# for abb_irb140 and kuka_*_support, which live in abb_irb140_description and kuka_*.
RTB_PACKAGES = (
    str(RTB_XACRO),
    f"abb_irb140={RTB_XACRO / 'abb_irb140_description'}",
    *(
        f"kuka_{name}_support={KUKA / ('kuka_' + name)}"
        for name in ("kr3", "kr5", "kr6", "kr10", "kr16", "kr120", "kr150", "kr210", "lbr_iiwa")
    ),
)


# --- what the packages ship, and what is expected of each file ---------------------------


@functools.cache
def shipped() -> dict[str, Path]:
    """label -> file: every .urdf/.xacro of rtb-data, every .urdf of pybullet_data.

    pybullet_data's random_urdfs/ (1000 single-link objects) are checked separately.
    """
    files = {f"rtbdata/{p.relative_to(RTB)}": p for p in RTB.rglob("*") if p.suffix in (".urdf", ".xacro")}
    for p in PYBULLET.rglob("*.urdf"):
        if "random_urdfs" not in p.relative_to(PYBULLET).parts:
            files[f"pybullet_data/{p.relative_to(PYBULLET)}"] = p
    return dict(sorted(files.items()))


def _expect(message: str, reason: str, *labels: str) -> dict[str, tuple[str, str]]:
    return {label: (message, reason) for label in labels}


MACRO = "a macro library included by the robot's top-level file, not a robot by itself"
KUKA_MACROS = [
    f"rtbdata/xacro/kuka_description/kuka_{d}/urdf/{f}_macro.xacro"
    for d, f in [
        ("kr10", "kr10r1100sixx"),
        ("kr120", "kr120r2500pro"),
        ("kr150", "kr150_2"),
        ("kr16", "kr16_2"),
        ("kr210", "kr210l150"),
        ("kr3", "kr3r540"),
        ("kr5", "kr5_arc"),
        ("kr6", "kr6r700sixx"),
        ("kr6", "kr6r900sixx"),
        ("lbr_iiwa", "lbr_iiwa_14_r820"),
    ]
]
FRANKIE = "rtbdata/xacro/qut_frankie_description/robots"

# Files that are refused as a whole: label -> (text of the one-line error, why).
EXPECTED_FILE_REFUSALS: dict[str, tuple[str, str]] = {
    **_expect(
        "<robot> has no 'name' attribute",
        MACRO,
        "rtbdata/armer_xarm/data/xacro/robots/xarm6/xarm6_macro.xacro",
        "rtbdata/xacro/abb_irb140_description/urdf/irb140_macro.xacro",
        *KUKA_MACROS,
        "rtbdata/xacro/kuka_description/kuka_resources/urdf/common_colours.xacro",
        "rtbdata/xacro/kuka_description/kuka_resources/urdf/common_constants.xacro",
        "rtbdata/xacro/kuka_description/kuka_resources/urdf/common_materials.xacro",
        "rtbdata/xacro/clearpath_ridgeback_description/urdf/accessories/hokuyo_ust-10lx_mount.urdf.xacro",
        "rtbdata/xacro/clearpath_ridgeback_description/urdf/accessories/microstrain_imu.urdf.xacro",
    ),
    **_expect(
        "<robot> has no <link> elements",
        MACRO,
        f"{FRANKIE}/frankie_arm.xacro",
        f"{FRANKIE}/frankieOmni_arm.xacro",
        f"{FRANKIE}/hand.xacro",
        f"{FRANKIE}/panda_arm.xacro",
    ),
    **_expect(
        "package 'lms1xx' not found",
        "an accessory macro that includes the lms1xx package, which rtb-data does not ship",
        "rtbdata/xacro/clearpath_ridgeback_description/urdf/accessories/sick_lms1xx_mount.urdf.xacro",
        "rtbdata/xacro/clearpath_ridgeback_description/urdf/accessories/sick_s300_mount.urdf.xacro",
    ),
    **_expect(
        "name 'deg' is not defined",
        'ROS 1 legacy syntax: an unprefixed <property name="deg"> that the ROS 2 xacro on PyPI '
        "ignores; the same robot is verified from the kr210l150.urdf rtb-data ships beside it",
        "rtbdata/xacro/kuka_description/kuka_kr210/urdf/kr210l150.xacro",
    ),
    **_expect(
        "malformed XML",
        "not a robot description: the file holds the text 'hello'",
        "rtbdata/data/test.urdf",
    ),
    **_expect(
        "not 3 numbers",
        'malformed: <origin xyz="0.07, 0, -0.69"> separates numbers by commas (urdfdom refuses it too)',
        "pybullet_data/bicycle/bike.urdf",
    ),
    **_expect(
        "not 1 numbers",
        'malformed: <limit lower="-1.57."> is not a number (urdfdom refuses it too)',
        "pybullet_data/biped/biped2d_pybullet.urdf",
    ),
    **_expect(
        "4 numbers, expected 3",
        'a malformed file: <origin rpy="-3.14159 1.57079 0 0"> has four numbers (urdfdom refuses it too)',
        "pybullet_data/quadruped/microtaur/microtaur.urdf",
    ),
    **_expect(
        "<robot> has no <link> elements",
        "a deformable body (<deformable>), no links or joints",
        "pybullet_data/torus_deform.urdf",
    ),
}

# Root-to-leaf chains refused in files that load: (label, tip) -> (error text, why). No real
# description has a floating or planar joint on a chain (their refusal is tested inline).
SPHERICAL = (
    "Bullet's own 'spherical' joint type, not URDF, on the chain (the file's only joint; the "
    "humanoid's chest, neck, shoulders and hips, so every chain of it)"
)
FRANKIE_ROBOTS = "rtbdata/xacro/qut_frankie_description/robots"
OFF_CHAIN_MASTER = (
    "a finger that mimics the other finger, whose joint is on another branch: the row would have "
    "no free variable and stand still while the gripper moves (issue 13)"
)
EXPECTED_CHAIN_REFUSALS: dict[tuple[str, str], tuple[str, str]] = {
    ("pybullet_data/spherical_joint_limit.urdf", "neck"): ("is spherical", SPHERICAL),
    **{
        ("pybullet_data/humanoid/humanoid.urdf", tip): ("is spherical", SPHERICAL)
        for tip in ("neck", "left_wrist", "right_wrist", "left_ankle", "right_ankle")
    },
    **{
        (label, tip): ("which is not on the chain", OFF_CHAIN_MASTER)
        for label, tip in (
            ("pybullet_data/franka_panda/panda.urdf", "panda_rightfinger"),
            *(
                ("pybullet_data/xarm/xarm6_with_gripper.urdf", tip)
                for tip in ("left_inner_knuckle", "right_inner_knuckle", "right_finger")
            ),
            (f"{FRANKIE_ROBOTS}/dual_panda_example.urdf.xacro", "panda_1_rightfinger"),
            (f"{FRANKIE_ROBOTS}/dual_panda_example.urdf.xacro", "panda_2_rightfinger"),
            (f"{FRANKIE_ROBOTS}/frankieOmni_arm_hand.urdf.xacro", "frankie_rightfinger"),
            (f"{FRANKIE_ROBOTS}/frankie_arm_hand.urdf.xacro", "frankie_rightfinger"),
            (f"{FRANKIE_ROBOTS}/hand.urdf.xacro", "panda_rightfinger"),
            (f"{FRANKIE_ROBOTS}/panda_arm_hand.urdf.xacro", "panda_rightfinger"),
            *(
                (f"rtbdata/xacro/trossen_descriptions/urdf/{arm}.urdf.xacro", "/right_finger_link")
                for arm in (
                    *("px100", "px150", "rx150", "rx200", "vx250"),
                    *("vx300", "vx300s", "wx200", "wx250", "wx250s"),
                )
            ),
        )
    },
}

# --- pinocchio: the second opinion ---------------------------------------------------------


@functools.cache
def pinocchio_model(urdf_text: str):
    """pinocchio's model of a URDF, mimic joints as pinocchio's own mimic joints."""
    model = pinocchio.buildModelFromXML(urdf_text, mimic=True)
    return model, model.createData()


def pinocchio_poses(urdf_text: str, chain, q: np.ndarray, mimic: bool = True) -> np.ndarray:
    """Pose of the chain's tip in its base by pinocchio, (k, 4, 4), for q of shape (k, m).

    ``mimic=True``: q holds the chain's independent variables and pinocchio computes the mimic
    joints. ``mimic=False``: pinocchio reads every joint as independent and q holds a value for
    every chain joint (the caller's coupling). Joints outside the chain stay at pinocchio's
    neutral configuration (0; a continuous joint's (cos, sin) = (1, 0)).
    """
    if mimic:
        model, data = pinocchio_model(urdf_text)
        names = chain.variables
    else:
        model = pinocchio.buildModelFromXML(urdf_text)
        data = model.createData()
        names = tuple(j.name for j in chain.joints)
    slots = []
    for name in names:
        jid = model.getJointId(name)
        assert jid < model.njoints, f"pinocchio has no joint {name!r}"
        joint = model.joints[jid]
        assert joint.nq in (1, 2), f"pinocchio joint {name!r}: nq={joint.nq}"
        slots.append((joint.idx_q, joint.nq))
    frames = []
    for link in (chain.base_link, chain.tip_link):
        fid = model.getFrameId(link, pinocchio.FrameType.BODY)
        assert fid < model.nframes, f"pinocchio has no link {link!r}"
        frames.append(fid)
    q = np.atleast_2d(np.asarray(q, dtype=float))
    out = np.empty((len(q), 4, 4))
    for k, values in enumerate(q):
        config = pinocchio.neutral(model)
        for (idx, nq), v in zip(slots, values, strict=True):
            if nq == 1:
                config[idx] = v
            else:  # continuous joints: a point on the unit circle
                config[idx], config[idx + 1] = math.cos(v), math.sin(v)
        pinocchio.framesForwardKinematics(model, data, config)
        out[k] = (data.oMf[frames[0]].inverse() * data.oMf[frames[1]]).homogeneous
    return out


def pose_error(a: np.ndarray, b: np.ndarray) -> float:
    """Largest difference of two pose stacks: position (m) and rotation-matrix entries."""
    return float(np.max(np.abs(a[..., :3, :] - b[..., :3, :]))) if len(a) else 0.0


# --- converting one description ------------------------------------------------------------


@dataclass
class ChainResult:
    base: str
    tip: str
    joints: int
    variables: int
    mimic: int
    error_urdf: float = 0.0  # DH FK vs the URDF chain's FK (verify), both conventions
    error_pinocchio: float = 0.0  # DH FK vs pinocchio, both conventions


@dataclass
class FileResult:
    label: str
    robot: str = ""
    refused: str | None = None  # the one-line error when the file is refused
    chains: list[ChainResult] = field(default_factory=list)
    chain_refusals: dict[str, str] = field(default_factory=dict)  # tip -> error

    @property
    def max_error(self) -> float:
        return max((max(c.error_urdf, c.error_pinocchio) for c in self.chains), default=0.0)


def chains_of(tree: chain_mod.Tree) -> list[tuple[str, str]]:
    """(base, tip) of every root-to-leaf chain with a moving joint, and of the same chain from
    the first moving joint's child link (a base that is not the root, with a joint above it)."""
    out = []
    for leaf in tree.leaves():
        path = tree.path(tree.root, leaf)
        moving = [j for j in path if j.type != "fixed"]
        if not moving:
            continue
        out.append((tree.root, leaf))
        if len(moving) >= 2:
            out.append((moving[0].child, leaf))
    return out


def check_chain(urdf_text: str, chain) -> ChainResult:
    """Both conventions against the URDF chain and against pinocchio, at SAMPLES configurations."""
    q = verify.configurations(chain, SAMPLES, SEED)
    full = chain.expand(q)
    reference = pinocchio_poses(urdf_text, chain, q)
    result = ChainResult(
        chain.base_link,
        chain.tip_link,
        len(chain.joints),
        len(chain.variables),
        sum(j.mimic is not None for j in chain.joints),
    )
    for convention in CONVENTIONS:
        model = dh.solve(chain, convention)
        report = verify.check(chain, model, samples=SAMPLES, seed=SEED)
        result.error_urdf = max(result.error_urdf, report.max_position, report.max_orientation)
        result.error_pinocchio = max(
            result.error_pinocchio, pose_error(kinematics.dh_fk(model, full), reference)
        )
    return result


@functools.cache
def convert_file(label: str) -> FileResult:
    """Load one shipped file and convert every chain of it; refusals are recorded, not raised."""
    path = shipped()[label]
    result = FileResult(label)
    try:
        source = load.load(path, package_paths=RTB_PACKAGES)
        text = source.urdf
        urdf = load.parse(text, label)
    except ConversionError as e:
        result.refused = str(e)
        return result
    tree = chain_mod.Tree(urdf)
    result.robot = tree.name
    for base, tip in chains_of(tree):
        try:
            chain = chain_mod.extract(urdf, base, tip)
        except ConversionError as e:
            result.chain_refusals[tip] = str(e)
            continue
        result.chains.append(check_chain(text, chain))
    return result


LABELS = list(shipped())


@pytest.mark.parametrize("label", LABELS)
def test_every_chain_is_exact_or_refused_as_expected(label):
    result = convert_file(label)
    if label in EXPECTED_FILE_REFUSALS:
        message, reason = EXPECTED_FILE_REFUSALS[label]
        assert result.refused is not None, f"{label} loads now; remove it from EXPECTED_FILE_REFUSALS"
        assert message in result.refused, result.refused
        assert "\n" not in result.refused and label.split("/")[-1] in result.refused
        return
    assert result.refused is None, f"{label} refused: {result.refused}"
    for tip, error in result.chain_refusals.items():
        assert (label, tip) in EXPECTED_CHAIN_REFUSALS, f"{label}: chain to {tip!r} refused: {error}"
        assert EXPECTED_CHAIN_REFUSALS[(label, tip)][0] in error
    for c in result.chains:
        assert c.error_urdf <= TOL, f"{label}: {c.base} -> {c.tip}: DH vs URDF {c.error_urdf:.3g}"
        assert c.error_pinocchio <= TOL, (
            f"{label}: {c.base} -> {c.tip}: DH vs pinocchio {c.error_pinocchio:.3g}"
        )


def test_refusals_are_exactly_the_expected_ones():
    results = [convert_file(label) for label in LABELS]
    refused = {r.label for r in results if r.refused}
    chain_refused = {(r.label, tip) for r in results for tip in r.chain_refusals}
    table = summary_markdown(results)
    print("\n" + table)
    assert refused == set(EXPECTED_FILE_REFUSALS)
    assert chain_refused == set(EXPECTED_CHAIN_REFUSALS)
    # docs/real-robots.md quotes this table (python tests/test_real_robots.py): every row but the
    # errors at the 1e-16 level, which move with the BLAS kernel, must be what the tool gives now.
    page = (Path(__file__).resolve().parents[1] / "docs" / "real-robots.md").read_text()
    start = table.splitlines()[0]
    page = page[page.index(start) : page.index("Chains converted and verified", page.index(start))]

    def rows(text):
        return [
            [cell for i, cell in enumerate(line.split(" | ")) if i != 5]
            for line in text.splitlines()
            if line.startswith("| `")
        ]

    assert rows(page) == rows(table), "docs/real-robots.md is stale: run python tests/test_real_robots.py"


def test_the_packages_hold_the_robots_this_test_is_about():
    """A package update that drops or renames descriptions must not pass unnoticed."""
    by_robot: dict[str, int] = {}
    for label in LABELS:
        r = convert_file(label)
        if r.chains:
            by_robot[r.robot] = by_robot.get(r.robot, 0) + len(r.chains)
    expected = {
        "kuka_kr210",
        "kuka_lbr_iiwa_14_r820",
        "abb_irb140",
        "Puma560",
        "AL5D",
        "px100",
        "wx250s",
        "vx300s",
        "frankie",
        "panda",
        "ridgeback",
        "xarm6",
        "xarm6_urdf",
        "lbr_iiwa",
        "mini_cheetah",
        "quadruped",
        "husky_robot",
        "racecar",
        "physics",  # r2d2.urdf, pr2_gripper.urdf, cartpole.urdf
    }
    assert expected <= set(by_robot), sorted(expected - set(by_robot))
    assert sum(by_robot.values()) >= 300
    # Trossen's grippers: right_finger mimics left_finger, on another branch (master outside):
    # that chain is refused (EXPECTED_CHAIN_REFUSALS), the left finger's converts.
    px100 = convert_file("rtbdata/xacro/trossen_descriptions/urdf/px100.urdf.xacro")
    assert not [c for c in px100.chains if c.tip == "/right_finger_link"]
    assert [c for c in px100.chains if c.tip == "/left_finger_link"]


def test_random_urdfs_are_single_link_objects():
    """pybullet_data/random_urdfs: 1000 objects of one link each, no joints: no chain to convert."""
    files = sorted((PYBULLET / "random_urdfs").rglob("*.urdf"))
    assert len(files) >= 1000
    for path in files:
        text = path.read_text()
        assert "<joint" not in text and text.count("<link") == 1, path


def summary_markdown(results: list[FileResult] | None = None) -> str:
    """The results table: one row per description that has chains, then the refusals."""
    results = results if results is not None else [convert_file(label) for label in LABELS]
    lines = [
        "| description | robot | chains | joints per chain | mimic | max error (m, rad) | note |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in results:
        if r.refused or not r.chains:
            continue
        sizes = sorted({c.joints for c in r.chains})
        span = f"{sizes[0]}" if len(sizes) == 1 else f"{sizes[0]}-{sizes[-1]}"
        mimic = sum(1 for c in r.chains if c.mimic)
        note = ""
        cells = [
            f"`{r.label}`",
            r.robot,
            str(len(r.chains)),
            span,
            str(mimic or ""),
            f"{r.max_error:.1e}",
            note,
        ]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "| refused file | error | why |", "| --- | --- | --- |"]
    for r in results:
        if r.refused:
            message, reason = EXPECTED_FILE_REFUSALS.get(r.label, ("", "UNEXPECTED"))
            lines.append(f"| `{r.label}` | {message or r.refused} | {reason} |")
    no_chain = [r.label for r in results if not r.refused and not r.chains]
    lines += ["", f"Files with no moving joint (nothing to convert): {len(no_chain)}."]
    total = sum(len(r.chains) for r in results)
    worst = max(r.max_error for r in results)
    lines.append(f"Chains converted and verified: {total}; largest error {worst:.1e}.")
    return "\n".join(lines)


# --- the traps of these files, each on a small inline URDF ----------------------------------


def _urdf(body: str, robot: str = "inline") -> str:
    return f'<?xml version="1.0"?>\n<robot name="{robot}">\n{body}\n</robot>\n'


def _link(*names: str) -> str:
    return "".join(f'<link name="{n}"/>' for n in names)


def _joint(
    name, parent, child, type="revolute", xyz="0 0 0", rpy="0 0 0", axis="0 0 1", limit=(-2, 2), extra=""
):
    lim = "" if limit is None else f'<limit lower="{limit[0]}" upper="{limit[1]}" effort="1" velocity="1"/>'
    return (
        f'<joint name="{name}" type="{type}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>{lim}</joint>'
    )


def _convert_inline(text: str, base: str | None = None, tip: str | None = None):
    urdf = load.parse(text, "inline")
    chain = chain_mod.extract(urdf, base, tip)
    result = check_chain(text, chain)
    assert result.error_urdf <= TOL and result.error_pinocchio <= TOL, result
    return chain, result


def test_rpy_written_as_1_5708():
    """π/2 written 1.5708 (and 1.570796325, and π as 3.141592653): the file's numbers are kept."""
    text = _urdf(
        _link("base", "l1", "l2", "l3", "tip")
        + _joint("j1", "base", "l1", xyz="0 0 0.3", rpy="1.5708 0 0")
        + _joint("j2", "l1", "l2", xyz="0.2 0 0", rpy="0 1.570796325 -1.5708")
        + _joint("j3", "l2", "l3", xyz="0.15 0 0", rpy="0 3.141592653 1.57")
        + _joint("tool", "l3", "tip", type="fixed", xyz="0.05 0 0", rpy="1.5708 0 1.5708")
    )
    chain, _ = _convert_inline(text)
    # The file's 1.5708 is kept, not rounded to π/2: cos(1.5708) = -3.67e-6, not 0.
    assert chain.joints[0].origin[1, 1] == pytest.approx(math.cos(1.5708), abs=1e-16)
    assert abs(chain.joints[0].origin[1, 1]) > 1e-6


def test_names_beginning_with_a_slash():
    text = _urdf(
        _link("/world", "/arm/base_link", "/arm/shoulder_link", "/arm/ee")
        + _joint("/arm/fixed", "/world", "/arm/base_link", type="fixed", xyz="0 0 0.1")
        + _joint("/arm/waist", "/arm/base_link", "/arm/shoulder_link", xyz="0 0 0.07")
        + _joint("/arm/shoulder", "/arm/shoulder_link", "/arm/ee", xyz="0.1 0 0", axis="0 1 0")
    )
    chain, _ = _convert_inline(text)
    assert chain.base_link == "/world" and chain.variables == ("/arm/waist", "/arm/shoulder")


def test_a_link_and_a_joint_sharing_a_name():
    text = _urdf(
        _link("base", "shoulder", "elbow", "hand")
        + _joint("shoulder", "base", "shoulder", xyz="0 0 0.2")
        + _joint("elbow", "shoulder", "elbow", xyz="0 0 0.3", axis="0 1 0")
        + _joint("hand", "elbow", "hand", type="fixed", xyz="0.25 0 0")
    )
    chain, _ = _convert_inline(text, "base", "hand")
    assert [j.name for j in chain.joints] == ["shoulder", "elbow"] and chain.fixed_joints == ("hand",)


def test_world_root_with_a_fixed_joint_without_origin():
    """Gazebo's `world` link, joined to the robot by a joint named `fixed` without <origin>."""
    text = _urdf(
        _link("world", "base", "l1", "l2")
        + '<joint name="fixed" type="fixed"><parent link="world"/><child link="base"/></joint>'
        + _joint("j1", "base", "l1", xyz="0.1 0.2 0.3", rpy="0.1 0.2 0.3")
        + _joint("j2", "l1", "l2", xyz="0 0 0.4", axis="1 0 0")
    )
    chain, _ = _convert_inline(text)
    assert chain.base_link == "world" and chain.fixed_joints == ("fixed",)
    # And from the robot's own base, below the world root.
    chain, _ = _convert_inline(text, "base", "l2")
    assert chain.links[0] == "base"


def test_unlimited_limits_are_sampled_in_a_useful_range():
    """±999999 ("unlimited", rtb-data's Frankie and Ridgeback) and continuous joints are sampled
    over two turns, prismatic ones over ±PRISMATIC_SPAN: the FK check stays meaningful."""
    text = _urdf(
        _link("base", "x", "y", "yaw", "wheel", "tip")
        + _joint("vx", "base", "x", type="prismatic", axis="1 0 0", limit=(-999999, 999999))
        + _joint("vy", "x", "y", type="prismatic", axis="0 1 0", limit=(-999999, 999999))
        + _joint("vyaw", "y", "yaw", limit=(-999999, 999999))
        + _joint("wheel", "yaw", "wheel", type="continuous", xyz="0.3 0 0.1", axis="0 1 0", limit=None)
        + _joint("tool", "wheel", "tip", type="fixed", xyz="0 0 0.2")
    )
    chain, _ = _convert_inline(text)
    assert chain.joints[0].qlim == (-999999.0, 999999.0) and chain.joints[3].qlim is None
    bounds = verify.sample_ranges(chain)
    assert bounds.tolist() == [
        [-verify.PRISMATIC_SPAN, verify.PRISMATIC_SPAN],
        [-verify.PRISMATIC_SPAN, verify.PRISMATIC_SPAN],
        [-verify.REVOLUTE_SPAN, verify.REVOLUTE_SPAN],
        [-verify.REVOLUTE_SPAN, verify.REVOLUTE_SPAN],
    ]
    q = verify.configurations(chain, SAMPLES, SEED)
    assert np.all(np.abs(q[:, :2]) <= verify.PRISMATIC_SPAN) and np.all(np.abs(q[:, 2:]) <= 2 * math.pi)
    assert np.abs(q[:, 2:]).max() > math.pi  # beyond one half turn: the wrap-around is exercised


def test_lower_above_upper_is_read_as_unlimited_naming_the_joint():
    """pybullet_data's cube_no_rotation.urdf writes lower="1" upper="-1" (Bullet's "no limit",
    undefined in URDF): read as unlimited, as a continuous joint, with a notice naming the joint
    (issue 18; refused before); lower = upper locks a joint."""
    text = _urdf(
        _link("world", "x", "cube")
        + _joint("x_to_world", "world", "x", type="prismatic", axis="1 0 0", limit=(1, -1))
        + _joint("spin", "x", "cube", limit=(0.5, 0.5))
    )
    chain, _ = _convert_inline(text)
    assert [j.qlim for j in chain.joints] == [None, (0.5, 0.5)]
    (notice,) = chain.warnings
    assert 'x_to_world">: <limit lower="1" upper="-1">: lower is above upper' in notice, notice
    assert notice.endswith("read as unlimited")


def test_cube_no_rotation_converts_its_prismatic_joints_as_unlimited():
    from baxter_dh_cli import api

    conv = api.convert(PYBULLET / "cube_no_rotation.urdf", samples=50)
    assert [j.type for j in conv.chain.joints][:3] == ["prismatic"] * 3
    assert all(row.qlim is None for row in conv.model.rows)
    named = [n.split('<joint name="')[1].split('"')[0] for n in conv.warnings]
    assert named == ["x_to_world", "y_to_x", "z_to_y"]
    assert conv.report is not None and conv.report.passed


@pytest.mark.parametrize("tilt", [0.0, 1e-4, 1e-7])
def test_near_parallel_axes_0_4_mm_apart(tilt):
    """Two axes 0.4 mm apart, parallel or tilted by a small angle, between ordinary joints."""
    text = _urdf(
        _link("base", "l1", "l2", "l3", "tip")
        + _joint("j1", "base", "l1", xyz="0 0 0.2", axis="0 1 0")
        + _joint("j2", "l1", "l2", xyz="0.0004 0 0", rpy=f"0 0 {tilt!r}", axis="0 1 0")
        + _joint("j3", "l2", "l3", xyz="0.3 0 0", axis="1 0 0")
        + _joint("tool", "l3", "tip", type="fixed", xyz="0.1 0 0")
    )
    _convert_inline(text)


def test_transmissions_gazebo_blocks_and_ros2_control_are_ignored():
    text = _urdf(
        _link("base", "l1", "l2")
        + _joint("j1", "base", "l1", xyz="0 0 0.1")
        + _joint("j2", "l1", "l2", xyz="0 0.1 0", axis="0 0 -1")
        + """
  <transmission name="t1">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="j1"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="m1"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="l1"><material>Gazebo/Orange</material><selfCollide>true</selfCollide></gazebo>
  <gazebo>
    <plugin name="control" filename="libgazebo_ros_control.so"><robotNamespace>/</robotNamespace></plugin>
  </gazebo>
  <ros2_control name="hw" type="system">
    <joint name="j1"><command_interface name="position"/></joint>
  </ros2_control>
"""
    )
    chain, _ = _convert_inline(text)
    assert chain.variables == ("j1", "j2")


def test_undeclared_namespace_prefixes_in_gazebo_blocks():
    """Old Gazebo blocks use prefixes such as sensor: and controller: without declaring them."""
    text = _urdf(
        _link("base", "l1", "cam")
        + _joint("j1", "base", "l1", xyz="0 0 0.1")
        + _joint("cam_joint", "l1", "cam", type="fixed", xyz="0.05 0 0")
        + '<gazebo reference="cam"><sensor:camera name="c"><sensor:imageSize>640 480</sensor:imageSize>'
        + '<controller:gazebo_ros_camera name="cc"><interface:camera name="i"/>'
        + "</controller:gazebo_ros_camera>"
        + "</sensor:camera></gazebo>"
    )
    chain, _ = _convert_inline(text)
    assert chain.tip_link == "cam"


def test_xacro_packages_without_package_xml(tmp_path):
    """rtb-data's layout: $(find pkg) and package:// resolve to a folder named like the package."""
    pkg = tmp_path / "share" / "my_arm_support" / "urdf"
    pkg.mkdir(parents=True)
    (pkg / "arm_macro.xacro").write_text(
        '<robot xmlns:xacro="http://www.ros.org/wiki/xacro">'
        '<xacro:property name="deg" value="0.017453293"/>'
        '<xacro:macro name="arm" params="prefix">'
        + _link("${prefix}base", "${prefix}l1", "${prefix}l2")
        + _joint(
            "${prefix}j1", "${prefix}base", "${prefix}l1", xyz="0 0 0.4", limit=("${-185*deg}", "${3*deg}")
        )
        + _joint("${prefix}j2", "${prefix}l1", "${prefix}l2", xyz="0.025 0 0", axis="0 1 0")
        + '<link name="mesh_user"><visual><geometry>'
        '<mesh filename="package://my_arm_support/meshes/base.stl"/></geometry></visual></link>'
        '<joint name="mesh_mount" type="fixed"><parent link="${prefix}l2"/><child link="mesh_user"/></joint>'
        "</xacro:macro></robot>"
    )
    top = tmp_path / "robot.xacro"
    top.write_text(
        '<robot name="my_arm" xmlns:xacro="http://wiki.ros.org/xacro">'
        '<xacro:include filename="$(find my_arm_support)/urdf/arm_macro.xacro"/>'
        '<xacro:arm prefix=""/></robot>'
    )
    assert not any(tmp_path.rglob("package.xml"))
    source = load.load(top, package_paths=[str(tmp_path / "share")])
    chain, _ = _convert_inline(source.urdf, "base", "mesh_user")
    assert chain.joints[0].qlim == pytest.approx((-185 * 0.017453293, 3 * 0.017453293))


def test_continuous_and_prismatic_joints_against_pinocchio():
    """Continuous joints are (cos, sin) pairs in pinocchio; prismatic axes not of unit length."""
    text = _urdf(
        _link("base", "l1", "l2", "l3", "l4", "tip")
        + _joint("spin", "base", "l1", type="continuous", xyz="0 0 0.1", axis="0 0 -1", limit=None)
        + _joint("lift", "l1", "l2", type="prismatic", xyz="0.1 0 0", axis="0 0 2", limit=(0, 0.5))
        + _joint(
            "reach", "l2", "l3", type="prismatic", xyz="0 0 0", rpy="0.3 0 0", axis="1 1 0", limit=(-0.2, 0.2)
        )
        + _joint("wrist", "l3", "l4", type="continuous", xyz="0.1 0 0", axis="0.3 -0.4 1", limit=None)
        + _joint("tool", "l4", "tip", type="fixed", xyz="0 0 0.05", rpy="0 1.5708 0")
    )
    chain, _ = _convert_inline(text)
    assert [j.urdf_type for j in chain.joints] == ["continuous", "prismatic", "prismatic", "continuous"]
    assert [j.type for j in chain.joints] == ["revolute", "prismatic", "prismatic", "revolute"]


@pytest.mark.parametrize("kind", ["floating", "planar"])
def test_floating_and_planar_joints_are_refused_by_name(kind):
    text = _urdf(
        _link("world", "base", "l1", "l2")
        + f'<joint name="free_base" type="{kind}"><parent link="world"/><child link="base"/>'
        + '<axis xyz="0 0 1"/></joint>'
        + _joint("j1", "base", "l1", xyz="0 0 0.2")
        + _joint("j2", "l1", "l2", xyz="0.3 0 0", axis="0 1 0")
    )
    urdf = load.parse(text, "inline")
    with pytest.raises(ChainError, match=f"joint 'free_base' is {kind}: a DH row describes one"):
        chain_mod.extract(urdf, "world", "l2")
    # The chain below it converts, and pinocchio agrees from the robot's base.
    model = pinocchio.buildModelFromXML(text)
    assert model.nq == (7 if kind == "floating" else 4) + 2
    _convert_inline(text, "base", "l2")


if __name__ == "__main__":
    print(summary_markdown())

"""Tests that fail when the core is broken: each one kills a deliberate small bug (a mutant).

Every mutant named here passed the rest of the suite once. The expectations are independent of
the code under test: the URDF's forward kinematics from ``urdfgen`` (its own Rodrigues and rpy
code), a DH product written from elementary matrices, and numbers derived by hand from the
geometry of a chain built for the purpose.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import urdfgen
from typer.testing import CliRunner
from urdfgen import J

from baxter_dh_cli import api
from baxter_dh_cli.analysis import compare
from baxter_dh_cli.cli import app
from baxter_dh_cli.errors import VerificationError
from baxter_dh_cli.model import chain as chain_mod
from baxter_dh_cli.model import dh, verify
from baxter_dh_cli.source import load

HALF_PI = math.pi / 2
runner = CliRunner()

# A four-joint arm, nothing degenerate about it: the model is exact, so any error a test sees
# is the one it put in.
ARM = [
    J(xyz=(0.0, 0.0, 0.3)),
    J(xyz=(0.1, 0.0, 0.2), rpy=(HALF_PI, 0.0, 0.0)),
    J(xyz=(0.4, 0.05, 0.0), rpy=(0.0, 0.3, 0.0)),
    J(xyz=(0.0, 0.3, 0.1), rpy=(-HALF_PI, 0.0, 0.2)),
    J("fixed", xyz=(0.05, 0.0, 0.1)),
]


def _rz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    t = np.eye(4)
    t[:2, :2] = [[c, -s], [s, c]]
    return t


@pytest.fixture(scope="module")
def arm():
    chain = urdfgen.extract(urdfgen.serial(ARM))
    return chain, dh.solve(chain, "standard")


def _independent_errors(model, q):
    """Position distance (m) per configuration: urdfgen's URDF FK against its DH product."""
    return np.array(
        [np.linalg.norm(urdfgen.fk(ARM, qi)[:3, 3] - urdfgen.dh_pose(model, qi)[:3, 3]) for qi in q]
    )


# --- verification: orientation ---------------------------------------------------------------
# Mutants: ``tf.rotation_angle(urdf, urdf)`` in verify.errors; ``Report.passed`` without the
# orientation bound.

TURN = 1e-6  # rad: the tool turned about its own z axis at its own origin


def _turned(model):
    """The model with its tool turned by TURN about the tool's z: the tip does not move."""
    return dataclasses.replace(model, tool=model.tool @ _rz(TURN))


def test_an_orientation_only_error_is_measured_and_fails(arm):
    chain, model = arm
    report = verify.check(chain, _turned(model), samples=50, seed=3)
    # Every configuration is off by exactly TURN in orientation and not at all in position.
    assert report.max_orientation == pytest.approx(TURN, rel=1e-6)
    assert report.mean_orientation == pytest.approx(TURN, rel=1e-6)
    assert report.max_position <= 1e-12
    assert not report.passed
    with pytest.raises(VerificationError, match="mrad"):
        verify.require(report, "arm.urdf")


def test_convert_exits_3_on_an_orientation_only_error(tmp_path, monkeypatch):
    solve = dh.solve
    monkeypatch.setattr(
        dh, "solve", lambda chain, convention="standard", *a: _turned(solve(chain, convention, *a))
    )
    robot = tmp_path / "arm.urdf"
    robot.write_text(urdfgen.serial(ARM))
    out = tmp_path / "arm.json"
    r = runner.invoke(app, ["convert", str(robot), "-o", str(out), "-n", "20", "-q"])
    assert r.exit_code == 3, r.stderr
    assert "DH model differs from the URDF" in r.stderr and "mrad" in r.stderr
    assert not out.exists()


# --- verification and comparison: the largest and the mean ---------------------------------
# Mutants: ``position.mean()`` -> ``position.max()`` in verify.check; in compare's document,
# ``np.argmax(dist)`` -> ``np.argmin(dist)`` and ``dist.mean()`` -> ``dist.max()``.


def _tilted(model):
    """Row 1's offset 1e-4 rad off: the tip moves by 1e-4 times its distance from axis 1, which
    changes with the configuration."""
    rows = list(model.rows)
    rows[0] = dataclasses.replace(rows[0], offset=rows[0].offset + 1e-4)
    return dataclasses.replace(model, rows=tuple(rows))


def test_verification_max_and_mean_are_those_of_the_errors(arm):
    chain, model = arm
    wrong = _tilted(model)
    report = verify.check(chain, wrong, samples=40, seed=7)
    expected = _independent_errors(wrong, verify.configurations(chain, 40, seed=7))
    assert expected.mean() < 0.9 * expected.max()  # the two differ: the test can tell them apart
    assert report.max_position == pytest.approx(expected.max(), rel=1e-9)
    assert report.mean_position == pytest.approx(expected.mean(), rel=1e-9)
    assert report.mean_position_mm == pytest.approx(expected.mean() * 1e3, rel=1e-9)


def test_comparison_worst_and_mean_are_those_of_the_distances(arm, tmp_path):
    robot = tmp_path / "arm.urdf"
    robot.write_text(urdfgen.serial(ARM))
    setup = compare.setup(str(robot))
    wrong = _tilted(setup.derived)
    q = np.random.default_rng(11).uniform(-2.0, 2.0, size=(60, 4))
    doc = compare.run(setup, wrong, q=q).document()
    expected = _independent_errors(wrong, q)
    worst = int(np.argmax(expected))
    assert int(np.argmin(expected)) != worst  # the mutant would name another configuration
    assert doc["worst"]["index"] == worst
    assert doc["worst"]["q"] == pytest.approx(list(q[worst]), abs=0)
    assert doc["max_position_mm"] == pytest.approx(expected.max() * 1e3, rel=1e-9)
    assert doc["mean_position_mm"] == pytest.approx(expected.mean() * 1e3, rel=1e-9)
    assert expected.mean() < 0.9 * expected.max()


# --- dh.py: the last frame of standard DH ----------------------------------------------------


def test_intersecting_tip_keeps_the_tip_x():
    # Mutant: the x flip of _last_standard skipped (``if False and ...``).
    # The tip is joint 2's frame moved 0.25 along joint 2's axis and turned -0.6 rad about its x:
    # it IS the DH frame of row 2 (theta = q2, d = 0.25, a = 0, alpha = -0.6), so the tool is the
    # identity. u × z_tip points along -x_tip here; only the flip picks the normal along +x_tip.
    joints = [
        J(),
        J(xyz=(0.3, 0.0, 0.2), rpy=(HALF_PI, 0.0, 0.0)),
        J("fixed", xyz=(0.0, 0.0, 0.25), rpy=(-0.6, 0.0, 0.0)),
    ]
    (_, u), tip = urdfgen.axis_lines(joints)[-1], urdfgen.fk(joints, [0.0, 0.0])
    normal = np.cross(u, tip[:3, 2])
    assert np.dot(normal, tip[:3, 0]) / np.linalg.norm(normal) < -0.99  # the case the flip is for
    chain = urdfgen.extract(urdfgen.serial(joints))
    model = dh.solve(chain, "standard")
    np.testing.assert_allclose(model.tool, np.eye(4), rtol=0, atol=1e-12)
    last = model.rows[-1]
    assert (last.theta + last.offset, last.d, last.a, last.alpha) == pytest.approx(
        (0.0, 0.25, 0.0, -0.6), abs=1e-12
    )
    assert verify.check(chain, model, samples=50).max_position <= 1e-12


def test_a_small_robot_still_takes_the_tip_z_line_within_1_m():
    # Mutant: the 1 m floor of dh._reach lowered to 0.1 m.
    # One joint about z at the origin; the tip 3 cm out along x, its z tilted back towards the
    # axis by phi (sin phi = 0.06): the tip's z line meets the axis 0.5 m below the tip, further
    # than the robot is long (3 cm) but within 1 m. Standard DH then puts frame 1 there, on the
    # tip's z line: the tool is Tz(0.5) and nothing else, row 1 has d = -0.5 cos(phi), alpha = phi.
    phi = math.asin(0.06)
    joints = [J(), J("fixed", xyz=(0.03, 0.0, 0.0), rpy=(0.0, -phi, 0.0))]
    tip = urdfgen.fk(joints, [0.0])
    s = -0.03 / tip[0, 2]  # where the tip's z line crosses x = 0
    assert s == pytest.approx(0.5, rel=1e-12) or s == pytest.approx(-0.5, rel=1e-12)
    chain = urdfgen.extract(urdfgen.serial(joints))
    # The joint placement puts frame n by the tip (the conventional one by the links rigidly
    # attached to joint 1's child: here that child itself, with the tool the fixed joint).
    model = dh.solve(chain, "standard", "joint")
    tool = model.tool
    np.testing.assert_allclose(tool[:3, 2], (0.0, 0.0, 1.0), rtol=0, atol=1e-12)
    np.testing.assert_allclose(tool[:3, 3], (0.0, 0.0, -s), rtol=0, atol=1e-12)
    row = model.rows[0]
    assert abs(row.d) == pytest.approx(0.5 * math.cos(phi), abs=1e-12)
    assert row.a == pytest.approx(0, abs=1e-12)
    assert abs(row.alpha) == pytest.approx(phi, abs=1e-12)
    assert verify.check(chain, model, samples=50).passed


# --- chain.py: the default tip -----------------------------------------------------------------


def _branched(deep_first: bool) -> str:
    """One revolute joint, then two fixed branches: a short one (1 joint), a long one (2)."""
    short = [
        '<link name="short_tool"/>',
        '<joint name="f_short" type="fixed"><parent link="l1"/><child link="short_tool"/></joint>',
    ]
    deep = [
        '<link name="flange"/><link name="deep_tool"/>',
        '<joint name="f_flange" type="fixed"><parent link="l1"/><child link="flange"/></joint>'
        '<joint name="f_deep" type="fixed"><parent link="flange"/><child link="deep_tool"/></joint>',
    ]
    branches = deep + short if deep_first else short + deep
    return (
        '<robot name="branched"><link name="l0"/><link name="l1"/>'
        '<joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>' + "".join(branches) + "</robot>"
    )


@pytest.mark.parametrize("deep_first", [False, True])
def test_leaves_sharing_the_joints_default_to_the_deepest(deep_first):
    # Mutant: ``length > maximal[moving][1]`` -> ``length <`` in Tree.candidates.
    urdf = load.parse(_branched(deep_first), "branched.urdf")
    tree = chain_mod.Tree(urdf)
    assert [(c.tip_link, c.moving) for c in tree.candidates()] == [("deep_tool", ("j1",))]
    assert chain_mod.extract(urdf).tip_link == "deep_tool"


def test_api_convert_defaults_to_the_deepest_leaf(tmp_path):
    robot = tmp_path / "branched.urdf"
    robot.write_text(_branched(False))
    conv = api.convert(str(robot), samples=5)
    assert conv.chain.tip_link == "deep_tool" and conv.chain.fixed_joints == ("f_flange", "f_deep")


# --- dh.py: the two fixes its docstring advertises -------------------------------------------
# Mutants: in _common_normal, ``start = ref`` (a parallel normal through the current origin even
# where that lies out on a far normal, instead of level with the next joint); in the row
# read-off, d and a projected on the ideal DH axes instead of _along's decomposition along the
# frames' actual axes (standard ``d, a = m[2, 3], p · x``; modified ``a, d = m[0, 3], p · z``).
#
# The chain: axes 1-2 tilted 1e-5 rad within their common plane, 0.1 m apart (the exact common
# normal is 0.1 / sin(1e-5) = 1e4 m away, and kept: its rounding costs ~2.5e-12 m); axes 2-3
# tilted 1e-9 rad (treated as parallel: the dropped angle costs 1e-9 over the 1 m floor of the
# reach); axes 3-4 tilted back by 1e-5. docs/solver.md bounds a nearly parallel pair's position
# error by min(2.5e-16 r / eps, eps * reach): 2.5e-12 + 1e-9 + 2.5e-12 m here, and every d and
# a by the way out to the far normal and back, 1e4 m plus the reach.
FAR = 1e-5
DROPPED = 1e-9
FAR_PAR_FAR = [
    J(),
    J(xyz=(0.1, 0.0, 0.0), rpy=(0.0, FAR, 0.0)),
    J(xyz=(0.2, 0.05, 0.1), rpy=(0.0, DROPPED, 0.0)),
    J(xyz=(0.1, 0.0, 0.0), rpy=(0.0, -FAR, 0.0)),
    J("fixed", xyz=(0.1, 0.0, 0.1)),
]


@pytest.mark.parametrize("convention", dh.CONVENTIONS)
def test_a_far_normal_then_a_parallel_pair_keeps_the_documented_bound(convention):
    chain = urdfgen.extract(urdfgen.serial(FAR_PAR_FAR))
    model = dh.solve(chain, convention)
    bound = 2 * (2 * 2.5e-16 * 0.1 / FAR + DROPPED * 1.0)  # twice the documented estimate
    longest = 0.1 / math.sin(FAR) + 1.0
    assert max(max(abs(r.d), abs(r.a)) for r in model.rows) <= longest
    rng = np.random.default_rng(5)
    for q in [np.zeros(4), *rng.uniform(-math.pi, math.pi, size=(100, 4))]:
        urdf, table = urdfgen.fk(FAR_PAR_FAR, q), urdfgen.dh_pose(model, q)
        assert np.linalg.norm(urdf[:3, 3] - table[:3, 3]) <= bound, q
    report = verify.check(chain, model, samples=200, seed=2)
    assert report.max_position <= bound
    assert report.max_orientation <= 1.01 * DROPPED  # the angle dropped, nothing more


# --- chain.py: a loop of mimic joints ----------------------------------------------------------


def test_a_mimic_loop_in_a_urdf_from_elsewhere_is_refused_by_extract(tmp_path):
    # Mutant: chain.extract's one mimic-cycle check (Chain.expand at zero) dropped. urdfcheck
    # refuses the loop first for a parsed description; a yourdfpy URDF loaded by the caller
    # reaches extract with it.
    import yourdfpy

    from baxter_dh_cli.errors import ChainError

    limit = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'
    path = tmp_path / "loop.urdf"
    path.write_text(
        '<robot name="r"><link name="l0"/><link name="l1"/><link name="l2"/>'
        f'<joint name="a" type="revolute"><parent link="l0"/><child link="l1"/><axis xyz="0 0 1"/>{limit}'
        '<mimic joint="b"/></joint>'
        f'<joint name="b" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/>{limit}'
        '<mimic joint="a"/></joint></robot>'
    )
    urdf = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    with pytest.raises(ChainError, match=r"mimic joints form a cycle: (a -> b -> a|b -> a -> b)"):
        chain_mod.extract(urdf)

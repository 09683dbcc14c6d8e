"""``baxter-dh urdf``: a URDF from a DH table, verified before it is written.

The written URDF is read back with yourdfpy's own scene graph (``get_transform``) and compared
with the table's forward kinematics from urdfgen's elementary rotations (not this package's
kinematics); the round trip URDF -> DH -> URDF -> DH must give the same rows.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import urdfgen
import yourdfpy
from _chains_matlab import random_conversion, random_urdf
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from lxml import etree
from paths import FIXTURES
from test_properties import random_chains

from baxter_dh_cli import api
from baxter_dh_cli.errors import ConversionError, InputError
from baxter_dh_cli.export import escape, to_csv, to_json, to_urdf
from baxter_dh_cli.model import dh
from baxter_dh_cli.source import load
from baxter_dh_cli.tables import read, references

EXACT = 1e-12


def cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "baxter_dh_cli", *args], capture_output=True, text=True, cwd=cwd, timeout=300
    )


def urdf_poses(text: str, base: str, tip: str, variables, q) -> np.ndarray:
    """yourdfpy's FK of the written text: tip in base at each configuration."""
    robot = yourdfpy.URDF(
        robot=load.parse(text, "written.urdf").robot, build_scene_graph=True, load_meshes=False
    )
    out = []
    for row in np.atleast_2d(q):
        robot.update_cfg(dict(zip(variables, row, strict=True)))
        out.append(robot.get_transform(frame_to=tip, frame_from=base))
    return np.array(out)


def table_poses(model, q) -> np.ndarray:
    return np.array([urdfgen.dh_pose(model, row) for row in np.atleast_2d(q)])


def _q(model, count=12, seed=0):
    return np.random.default_rng(seed).uniform(-2.0, 2.0, size=(count, len(model.rows)))


@pytest.mark.parametrize("name", references.NAMES)
@pytest.mark.parametrize("side", references.SIDES)
def test_reference_tables_become_urdfs_with_their_fk(name, side):
    model = references.get(name, side)
    n = to_urdf.names(model, "x", f"{name}_")
    text = to_urdf.render(model, robot="x", prefix=f"{name}_")
    q = _q(model, seed=len(name))
    got = urdf_poses(text, n.base_link, n.tip_link, [r.joint for r in model.rows], q)
    assert np.max(np.abs(got - table_poses(model, q))) <= EXACT
    check = to_urdf.verify(text, model, robot="x", prefix=f"{name}_", samples=50)
    assert check.passed and check.report.max_position <= EXACT


def test_dh_paper_from_the_command_line(tmp_path):
    """--dh paper: its own robot and link names (beside the real one), the robot's joint names."""
    out = tmp_path / "baxter_paper_left.urdf"
    r = cli("urdf", "--dh", "paper", "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert "wrote" in r.stderr and "verified on the zero pose + 1000 random configurations" in r.stderr
    root = etree.fromstring(out.read_bytes())
    assert root.get("name") == "baxter_paper_left"
    links = [e.get("name") for e in root.iter("link")]
    assert all(name.startswith("paper_") for name in links)
    assert "paper_left_arm_mount" in links and "paper_left_gripper" in links
    moving = [e.get("name") for e in root.iter("joint") if e.get("type") != "fixed"]
    assert moving == [f"left_{j}" for j in references.JOINTS]
    # Right arm, to stdout.
    r = cli("urdf", "--dh", "paper", "--chain", "right", "-q")
    assert r.returncode == 0 and r.stderr == ""
    assert etree.fromstring(r.stdout.encode()).get("name") == "baxter_paper_right"


CASES = [("baxter", side, c) for side in ("left", "right") for c in dh.CONVENTIONS]
CASES += [("ur5", None, c) for c in dh.CONVENTIONS] + [("gantry", None, c) for c in dh.CONVENTIONS]
CASES += [("random", seed, c) for seed in range(4) for c in dh.CONVENTIONS]
CASES += [("mimic", 2, "standard")]


def _conversion(kind, which, convention):
    if kind == "baxter":
        return api.convert(chain=which, convention=convention, samples=20)
    if kind == "ur5":
        return api.convert(str(FIXTURES / "datasheets" / "ur5.urdf"), convention=convention, samples=20)
    if kind == "gantry":
        return api.convert(
            str(FIXTURES / "chains" / "gantry_prismatic.urdf"), convention=convention, samples=20
        )
    text = random_urdf(which, n_moving=3 + which % 4, mimic=kind == "mimic")
    return api.convert("-", stdin_text=text, convention=convention, base="base", tip="tip", samples=20)


def _same_rows(a, b, tol=1e-9, links=True):
    assert [r.joint for r in a.rows] == [r.joint for r in b.rows]
    for x, y in zip(a.rows, b.rows, strict=True):
        assert x.type == y.type and x.qlim == y.qlim and x.mimic == y.mimic, (x, y)
        for k in ("theta", "d", "a", "alpha", "offset"):
            assert abs(getattr(x, k) - getattr(y, k)) <= tol, (k, x, y)
    assert np.max(np.abs(a.base - b.base)) <= tol and np.max(np.abs(a.tool - b.tool)) <= tol
    assert not links or (a.base_link, a.tip_link) == (b.base_link, b.tip_link)


@pytest.mark.parametrize(("kind", "which", "convention"), CASES, ids=[f"{k}-{w}-{c}" for k, w, c in CASES])
def test_round_trip_gives_the_same_rows(kind, which, convention):
    """URDF -> DH (JSON) -> URDF -> DH: the same rows, limits, mimic rows, base, tool, masses."""
    first = _conversion(kind, which, convention)
    text = to_json.render(first)
    model = read.from_json(text, "first.json")
    inertials = read.inertials_from_json(text, "first.json")
    written = to_urdf.render(model, inertials)
    check = to_urdf.verify(written, model, inertials, samples=100)
    report = check.report
    assert check.passed and check.mass_difference <= 1e-9
    assert report.max_position <= EXACT and report.max_orientation <= EXACT
    # The written URDF's FK, by yourdfpy, is the table's (urdfgen's DH product).
    full = first.chain.expand(_q(model, count=6, seed=5)[:, : len(first.chain.variables)])
    got = urdf_poses(written, model.base_link, model.tip_link, first.chain.variables, full[:, _vars(first)])
    assert np.max(np.abs(got - table_poses(model, full))) <= 1e-9
    second = api.convert(
        "-", stdin_text=written, convention=convention, base=model.base_link, tip=model.tip_link
    )
    _same_rows(first.model, second.model)
    for a, b in zip(first.dynamics.inertials, second.dynamics.inertials, strict=True):
        assert abs(a.m - b.m) <= 1e-9 and np.max(np.abs(a.I - b.I)) <= 1e-9
        assert a.m == 0 or np.max(np.abs(a.r - b.r)) <= 1e-9  # (a massless body has no centre)
    third = to_urdf.render(read.from_json(to_json.render(second), "second.json"))
    assert to_urdf.verify(third, second.model, samples=20).passed


def _vars(conv):
    names = [j.name for j in conv.chain.joints]
    return [names.index(v) for v in conv.chain.variables]


def test_csv_table_round_trips_with_its_convention(tmp_path):
    conv = api.convert(chain="left", convention="modified", samples=10)
    table = tmp_path / "left.csv"
    table.write_text(to_csv.render(conv))
    out = tmp_path / "left.urdf"
    r = cli("urdf", str(table), "-c", "modified", "-o", str(out), "-q")
    assert r.returncode == 0, r.stderr
    model = read.from_csv(table.read_text(), "left.csv", "modified")
    # A CSV has no link names or base and tool: base_link -> tip_link, the identity at both ends.
    again = api.convert(str(out), convention="modified", base="base_link", tip="tip_link", samples=10)
    _same_rows(model, again.model, links=False)


def test_limits_mimic_and_mass_are_written():
    conv = random_conversion(2, "standard", n_moving=5, mimic=True)
    text = to_json.render(conv)
    model, inertials = read.from_json(text), read.inertials_from_json(text)
    root = etree.fromstring(to_urdf.render(model, inertials).encode())
    joints = {e.get("name"): e for e in root.iter("joint")}
    for row in model.rows:
        e = joints[row.joint]
        if row.qlim is None:
            assert e.get("type") == "continuous" and e.find("limit") is None
        else:
            limit = e.find("limit")
            assert (float(limit.get("lower")), float(limit.get("upper"))) == row.qlim
        if row.mimic is not None:
            m = e.find("mimic")
            assert m.get("joint") == row.mimic.joint and float(m.get("multiplier")) == row.mimic.multiplier
    masses = [
        float(e.find("inertial/mass").get("value"))
        for e in root.iter("link")
        if e.find("inertial") is not None
    ]
    assert sorted(masses) == sorted(b.m for b in inertials if b.m != 0)


@settings(max_examples=200, deadline=None)
@given(st.text(min_size=1, max_size=30))
def test_xml_attribute_round_trips_through_lxml(text):
    if escape.xml_unrepresentable(text) is not None:
        with pytest.raises(ValueError, match="cannot be written in XML"):
            escape.xml_attribute(text)
        return
    doc = f'<robot name="{escape.xml_attribute(text)}" other="x"/>'
    root = etree.fromstring(doc.encode("utf-8"))
    assert root.get("name") == text and root.get("other") == "x"


@settings(max_examples=100, deadline=None)
@given(st.text(min_size=0, max_size=40))
def test_xml_comment_never_ends_the_comment(text):
    shown = escape.xml_comment(text)
    assert "--" not in shown and not shown.endswith("-")
    root = etree.fromstring(f"<robot><!--{shown}--></robot>".encode())
    assert root[0].text == shown
    # The one-line form again once each \x2d it added is a hyphen (one_line doubles real backslashes).
    assert shown.replace("\\x2d", "-") == escape.one_line(text)


def test_hostile_names_round_trip():
    conv = random_conversion(1, "standard", n_moving=3)
    hostile = ['a"b', "<c>&'d", "e  f g", "\u202eh"]
    rows = tuple(
        r.__class__(hostile[i], r.type, r.theta, r.d, r.a, r.alpha, r.offset, r.qlim, None)
        for i, r in enumerate(conv.model.rows)
    )
    model = dh.DHModel(
        "bot</robot>", conv.model.convention, "ba<se", 'ti"p', rows, conv.model.base, conv.model.tool, ()
    )
    text = to_urdf.render(model)
    root = etree.fromstring(text.encode())
    assert root.get("name") == "bot</robot>"
    moving = [e.get("name") for e in root.iter("joint") if e.get("type") != "fixed"]
    assert moving == hostile[: len(rows)]
    assert to_urdf.verify(text, model, samples=10).passed


def test_errors_are_one_line_and_nothing_is_written(tmp_path):
    out = tmp_path / "x.urdf"
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "baxter-dh/1", "convention": "standard", "joints": []}')
    r = cli("urdf", str(bad), "-o", str(out))
    assert r.returncode == 1 and "'joints' must be a non-empty list" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and not out.exists()
    r = cli("urdf", str(tmp_path / "missing.json"), "-o", str(out))
    assert r.returncode == 1 and "missing.json" in r.stderr and not out.exists()
    r = cli("urdf", "-o", str(out))
    assert r.returncode == 2 and "give a TABLE file or --dh NAME" in r.stderr
    r = cli("urdf", "--dh", "nope")
    assert r.returncode == 1 and "no such built-in table" in r.stderr
    # A prismatic row without limits; a mimic of a joint the table lacks; two rows of one name.
    csv = tmp_path / "t.csv"
    csv.write_text("joint,type,theta,d,a,alpha,offset\ns,prismatic,0,0,0,0,0\n")
    r = cli("urdf", str(csv), "-o", str(out))
    assert r.returncode == 1 and "prismatic row without qlim" in r.stderr and not out.exists()
    csv.write_text(
        "joint,type,theta,d,a,alpha,offset,qlim_lower,qlim_upper,mimic_joint,mimic_multiplier,mimic_offset\n"
        "j,revolute,0,0,0.1,0,0,,,,,\nk,revolute,0,0,0,0,0,,,zz,1,0\n"
    )
    r = cli("urdf", str(csv), "-o", str(out))
    assert r.returncode == 1 and "mimics 'zz', which is not a row" in r.stderr
    csv.write_text("joint,type,theta,d,a,alpha,offset\nj,revolute,0,0,0,0,0\nj,revolute,0,0,0,0,0\n")
    r = cli("urdf", str(csv), "-o", str(out))
    assert r.returncode == 1 and "appears twice" in r.stderr and not out.exists()


def test_verification_failure_exits_3_and_writes_nothing(tmp_path):
    """A base 1e-7 off orthonormal (read accepts 1e-6): no rpy writes it, the URDF is off."""
    conv = api.convert(chain="left", samples=5)
    doc = json.loads(to_json.render(conv))
    doc["base"][0][1] = 3e-7
    table = tmp_path / "skew.json"
    table.write_text(json.dumps(doc))
    out = tmp_path / "skew.urdf"
    r = cli("urdf", str(table), "-o", str(out))
    assert r.returncode == 3 and "nothing written" in r.stderr and not out.exists()
    r = cli("urdf", str(table), "-o", str(out), "--force", "-q")
    assert r.returncode == 3 and out.exists()


@pytest.mark.parametrize("name", ["r\x00", "tab\there", "del\x7f"])
def test_library_refuses_unwritable_names(name):
    """XML cannot hold a NUL; a tab it can, but a URDF name with a control character is refused
    by the reader (urdfcheck) and would break every export: refused here, with the name."""
    model = references.get("paper", "left")
    bad = dh.DHModel(name, model.convention, "b", "t", model.rows, model.base, model.tool, model.variables)
    with pytest.raises(InputError, match="cannot be written in a URDF"):
        to_urdf.render(bad)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_chains, st.sampled_from(dh.CONVENTIONS))
def test_random_chains_round_trip(joints, convention):
    """Hypothesis chains (test_properties' generator): URDF -> DH -> URDF -> DH, the same rows."""
    try:
        first = api.convert("-", stdin_text=urdfgen.serial(joints), convention=convention, samples=10)
    except ConversionError:
        assume(False)  # a chain convert refuses: no table to write
    assume(first.report.passed)  # (nearly parallel grid axes: test_solver.py's bounds, not this)
    model = read.from_json(to_json.render(first))
    written = to_urdf.render(model)
    assert to_urdf.verify(written, model, samples=20).passed
    second = api.convert(
        "-", stdin_text=written, convention=convention, base=model.base_link, tip=model.tip_link, samples=10
    )
    _same_rows(first.model, second.model)

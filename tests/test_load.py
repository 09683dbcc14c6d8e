"""Input reading, xacro expansion and package resolution without a ROS install."""

from __future__ import annotations

import hashlib
import shutil
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from paths import FIXTURES, UPSTREAM_XACRO

from baxter_dh_cli.errors import ChainError, InputError, URDFError, XacroError
from baxter_dh_cli.model import chain as chain_mod
from baxter_dh_cli.source import load
from baxter_dh_cli.source.packages import PackageIndex

WS = FIXTURES / "ws"
DEMO = WS / "src" / "demo_description" / "urdf" / "demo.urdf.xacro"
PARTS = WS / "src" / "demo_parts"


@pytest.fixture
def lone_demo(tmp_path):
    """The demo xacro copied away from its packages: $(find demo_parts) must come from options."""
    path = tmp_path / "demo.urdf.xacro"
    shutil.copy(DEMO, path)
    return path


def test_find_from_package_path_folder(lone_demo):
    text = load.expand(lone_demo, package_paths=[str(WS)])
    assert 'name="j1"' in text and "xacro:" not in text


def test_find_from_explicit_name_dir(lone_demo):
    assert 'name="j2"' in load.expand(lone_demo, package_paths=[f"demo_parts={PARTS}"])


def test_find_from_ros_package_path(lone_demo, monkeypatch):
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(WS / "src"))
    assert 'name="j2"' in load.expand(lone_demo)


def test_find_from_ament_prefix_path(lone_demo, tmp_path, monkeypatch):
    prefix = tmp_path / "install"
    shutil.copytree(PARTS, prefix / "share" / "demo_parts")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    assert 'name="j2"' in load.expand(lone_demo)


def test_find_from_folders_around_the_input():
    # demo_description holds a package.xml; its sibling demo_parts is found without options.
    assert 'name="j2"' in load.expand(DEMO)


def test_sub_folder_named_like_the_package_without_package_xml(lone_demo, tmp_path):
    bare = tmp_path / "repos" / "demo_parts"
    shutil.copytree(PARTS, bare)
    (bare / "package.xml").unlink()
    assert 'name="j2"' in load.expand(lone_demo, package_paths=[str(tmp_path / "repos")])


def test_explicit_entry_wins_over_search_folders(tmp_path):
    other = tmp_path / "other" / "demo_parts"
    other.mkdir(parents=True)
    index = PackageIndex.build([str(WS), f"demo_parts={other}"], environ={})
    assert index.find("demo_parts") == other.resolve()
    assert PackageIndex.build([str(WS)], environ={}).find("demo_parts") == PARTS.resolve()


def test_unresolved_package_names_it_and_the_places_searched(lone_demo, tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    with pytest.raises(XacroError) as err:
        load.expand(lone_demo, package_paths=[str(tmp_path / "empty")])
    msg = str(err.value)
    assert "package 'demo_parts' not found" in msg and str(tmp_path / "empty") in msg
    assert "\n" not in msg


def test_package_url_in_include(tmp_path):
    (tmp_path / "top.urdf.xacro").write_text(
        '<robot name="t" xmlns:xacro="http://www.ros.org/wiki/xacro">'
        '<xacro:include filename="package://demo_parts/urdf/parts.xacro"/>'
        '<link name="b"/><xacro:rz_joint name="j" parent="b" child="c" x="0" z="0"/></robot>'
    )
    assert 'name="j"' in load.expand(tmp_path / "top.urdf.xacro", package_paths=[str(WS)])


def test_xacro_detected_by_namespace_without_suffix(tmp_path):
    path = tmp_path / "robot.urdf"
    path.write_text(
        '<robot name="t" xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:property name="l" value="0.5"/>'
        '<link name="a"/><link name="b"/><joint name="j" type="continuous"><parent link="a"/>'
        '<child link="b"/><origin xyz="${l} 0 0"/></joint></robot>'
    )
    source = load.load(path)
    assert source.is_xacro and 'xyz="0.5 0 0"' in source.urdf


def test_args_on_plain_urdf_are_refused():
    with pytest.raises(XacroError, match="plain URDF"):
        load.load(FIXTURES / "three_link.urdf", {"x": "1"})


def test_upstream_expands_with_and_without_left_gripper(upstream):
    with_gripper = load.expand(UPSTREAM_XACRO, package_paths=[str(upstream)])
    without = load.expand(UPSTREAM_XACRO, {"left_electric_gripper": "false"}, [str(upstream)])
    assert 'name="l_gripper_l_finger_joint"' in with_gripper
    assert 'name="l_gripper_l_finger_joint"' not in without and 'name="left_gripper"' in without


def test_missing_include_is_a_clear_error(upstream):
    broken = (
        upstream / "rethink_ee_description" / "urdf" / "pneumatic_gripper" / "example_end_effector.urdf.xacro"
    )
    with pytest.raises(XacroError, match="cannot include .*rethink_pneumatic_gripper.xacro"):
        load.expand(broken, package_paths=[str(upstream)])


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (b"", "empty"),
        (b"   \n", "empty"),
        (b"\x00\x01\x02binary", "binary"),
        (b"\xff\xfe<robot/>", "not UTF-8"),
    ],
)
def test_unreadable_content(tmp_path, content, message):
    path = tmp_path / "x.urdf"
    path.write_bytes(content)
    with pytest.raises(InputError, match=message):
        load.load(path)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        load.load(tmp_path / "nope.urdf")
    with pytest.raises(InputError, match="is a directory"):
        load.load(tmp_path)


@pytest.mark.parametrize(
    ("xml", "message"),
    [
        ("<robot name='r'><link name='a'/>", "malformed XML"),
        ("<html/>", "not a URDF"),
        ("<robot><link name='a'/></robot>", "no 'name'"),
        ("<robot name='r'><link name='a'/><link name='a'/></robot>", "duplicate link"),
        (
            "<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='revolute'>"
            "<parent link='a'/><child link='c'/></joint></robot>",
            "no such link",
        ),
        (
            "<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='hinge'>"
            "<parent link='a'/><child link='b'/></joint></robot>",
            "type 'hinge'",
        ),
        (
            "<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='fixed'>"
            "<parent link='a'/><child link='b'/><origin xyz='0 0 inf'/></joint></robot>",
            "not a finite number",
        ),
        (
            "<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='fixed'>"
            "<parent link='a'/><child link='b'/><origin xyz='0 0'/></joint></robot>",
            "expected 3",
        ),
        (
            "<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='revolute'>"
            "<parent link='a'/><child link='b'/><axis xyz='0 0 0'/></joint></robot>",
            "zero vector",
        ),
    ],
)
def test_urdf_defects_name_file_line_and_element(xml, message):
    with pytest.raises(URDFError, match=message) as err:
        load.parse(xml, "robot.urdf")
    assert str(err.value).startswith("robot.urdf")


def test_entities_are_refused():
    xml = '<!DOCTYPE r [<!ENTITY a "aaaa">]><robot name="&a;"><link name="l"/></robot>'
    with pytest.raises(URDFError, match="entity"):
        load.parse(xml, "bomb.urdf")


def test_bundled_baxter_is_package_data():
    assert load.BUNDLED_BAXTER.is_file()
    source = load.load()
    assert source.label == "bundled:baxter" and source.is_xacro and len(source.sha256) == 64


# --- what pybullet_data's files hold: declarations libxml2 refuses, a trailing NUL, Bullet joints

XACRO_NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'
TWO_LINKS = (
    "<robot name='r'>\n<link name='a'/><link name='b'/>\n<joint name='j' type='revolute'>"
    "<parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
    "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint>\n</robot>\n"
)


@pytest.mark.parametrize(
    "head",
    [
        '<?xml version="0.0" ?>\n',  # Bullet's exporter: libxml2 says "Unsupported version '0.0'"
        '\n\n\n<?xml version="1.0"?>\n',  # "XML declaration allowed only at the start"
        "<!-- a comment first -->\n<?xml version='1.0'?>\n",
        '\ufeff<?xml version="1.0" encoding="ISO-8859-1" standalone="yes"?>\n',
    ],
)
@pytest.mark.parametrize("kind", ["urdf", "xacro"])
def test_xml_declarations_libxml2_or_expat_refuse_are_dropped(tmp_path, head, kind):
    text = (
        TWO_LINKS if kind == "urdf" else TWO_LINKS.replace("<robot name='r'>", f"<robot name='r' {XACRO_NS}>")
    )
    path = tmp_path / f"r.{kind}"
    path.write_text(head + text, encoding="utf-8")
    source = load.load(path)
    assert source.is_xacro == (kind == "xacro")
    urdf = load.parse(source.urdf, str(path))
    assert [j.name for j in urdf.robot.joints] == ["j"] and urdf.robot.joints[0].limit.upper == 1.0


def test_line_numbers_stay_right_and_truncated_xml_is_still_refused():
    head = '\n<?xml version="0.0"\n ?>\n'  # a declaration over two lines, after a blank one
    bad = head + TWO_LINKS.replace("<axis xyz='0 0 1'/>", "<axis xyz='0 0'/>")
    with pytest.raises(URDFError, match=r"^r\.urdf:6: <joint name=\"j\">"):  # line 6 of the file
        load.parse(bad, "r.urdf")
    for truncated in (head + TWO_LINKS[:-12], '<?xml version="0.0"?>', '<?xml version="1.0"'):
        with pytest.raises(URDFError, match="malformed XML"):
            load.parse(truncated, "r.urdf")


def test_nul_bytes_after_the_root_element_are_dropped_elsewhere_refused(tmp_path):
    path = tmp_path / "r.urdf"
    data = TWO_LINKS.encode() + b"\x00\x00"  # humanoid.urdf ends in "</robot>\r\n\0"
    path.write_bytes(data)
    source = load.load(path)
    assert source.sha256 == hashlib.sha256(data).hexdigest()  # of the bytes as read
    assert [j.name for j in load.parse(source.urdf, "r.urdf").robot.joints] == ["j"]
    for content in (b"<robot name='r'>\x00<link name='a'/></robot>", b"\x00\x00\x00", b"\n\x00"):
        path.write_bytes(content)
        with pytest.raises(InputError, match="binary data"):
            load.load(path)


def test_a_spherical_joint_is_read_and_refused_only_on_a_chain_through_it():
    text = TWO_LINKS.replace(
        "</robot>",
        "<link name='c'/><link name='d'/><joint name='ball' type='spherical'><parent link='b'/>"
        "<child link='c'/></joint><joint name='k' type='revolute'><parent link='c'/><child link='d'/>"
        "<origin xyz='0 0 0.3'/>"
        "<axis xyz='0 1 0'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>",
    )
    urdf = load.parse(text, "ball.urdf")
    assert {j.name: j.type for j in urdf.robot.joints}["ball"] == "spherical"
    with pytest.raises(ChainError, match="joint 'ball' is spherical"):
        chain_mod.extract(urdf, "a", "d")
    below = chain_mod.extract(urdf, "c", "d")
    assert below.variables == ("k",) and below.joints[0].origin[2, 3] == 0.3


@pytest.mark.parametrize(
    "name",
    ["humanoid/humanoid.urdf", "plane.urdf", "quadruped/minitaur.urdf", "differential/diff_ring.urdf"],
)
def test_pybullet_data_files_load_as_they_are(name):
    pybullet_data = pytest.importorskip("pybullet_data")
    path = Path(pybullet_data.getDataPath()) / name
    urdf = load.parse(load.load(path).urdf, name)
    assert urdf.robot.links


def test_search_order_is_the_documented_one(tmp_path):
    """docs/usage.md: --package-path, ROS_PACKAGE_PATH, AMENT_PREFIX_PATH, then the folders
    around the input (a sibling package beside the input loses to an installed one)."""

    def package(folder: Path) -> Path:
        folder.mkdir(parents=True)
        (folder / "package.xml").write_text(f"<package><name>{folder.name}</name></package>")
        return folder

    robot = package(tmp_path / "ws" / "mine") / "robot.xacro"
    robot.write_text("<robot/>")
    beside = package(tmp_path / "ws" / "pkgx")
    installed = package(tmp_path / "ament" / "share" / "pkgx")
    on_path = package(tmp_path / "ros" / "pkgx")
    ament = {"AMENT_PREFIX_PATH": str(tmp_path / "ament")}
    found = PackageIndex.build((), input_path=robot, environ=ament).locate("pkgx")
    assert (found.folder, found.origin) == (installed.resolve(), "AMENT_PREFIX_PATH")
    found = PackageIndex.build(
        (), input_path=robot, environ={**ament, "ROS_PACKAGE_PATH": str(tmp_path / "ros")}
    )
    assert found.locate("pkgx").folder == on_path.resolve()
    assert PackageIndex.build((), input_path=robot, environ={}).locate("pkgx").folder == beside.resolve()
    described = PackageIndex.build((), input_path=robot, environ=ament).describe()
    assert described.index("AMENT_PREFIX_PATH") < described.index("beside the input")


def test_a_package_xml_naming_the_package_beats_a_folder_so_called_and_each_folder_is_walked_once(tmp_path):
    src = tmp_path / "src"
    (src / "pkgx" / "urdf").mkdir(parents=True)  # called pkgx, no package.xml: the fallback
    real = src / "repo" / "renamed"
    real.mkdir(parents=True)
    (real / "package.xml").write_text("<package><name>pkgx</name></package>")
    other = src / "repo" / "other"
    other.mkdir()
    (other / "package.xml").write_text("<package><name>other</name></package>")
    index = PackageIndex.build([str(src)], environ={})
    assert index.locate("pkgx").folder == real.resolve() and index.locate("pkgx").declared
    assert index.locate("other").folder == other.resolve()
    assert list(index._folders) == [src]  # one walk served both lookups
    assert PackageIndex.build([str(src / "pkgx" / "..")], environ={}).locate("urdf").declared is False


@settings(max_examples=300, deadline=None)
@given(
    st.lists(
        st.sampled_from(["<robot>", "xmlns:xacro", " =", "=", "\n", "<xacro:", "<xacro", "xmlns:x", "a"]),
        max_size=8,
    ).map("".join),
    st.sampled_from(["t.urdf", "t.xacro", None]),
)
def test_looks_like_xacro_is_the_regex_it_was(text, path):
    """The quicker scan says what the whole-text regex said (``xmlns:xacro\\s*=|<xacro:``)."""
    import re

    was = str(path).endswith(".xacro") or load.XACRO_NS in text
    was = was or re.search(r"xmlns:xacro\s*=|<xacro:", text) is not None
    assert load.looks_like_xacro(path, text) == was

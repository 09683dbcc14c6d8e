"""What a new user meets on the input side (issue 13 items 5, 6, 12, 14, 17).

- a mimic joint whose master is off the chain is refused, the master named (never frozen);
- a defect off the chain (a finger's mimic of a joint that does not exist) is one warning line,
  and the chain converts; on the chain it stays an error;
- errors in xacro input name the line of the file the user has;
- a ``--arg`` the description does not declare gets a warning;
- qlim follows the URDF specification: absent lower/upper are 0.
"""

from __future__ import annotations

import json

import numpy as np
from typer.testing import CliRunner

from baxter_dh_cli import api
from baxter_dh_cli.cli import app
from baxter_dh_cli.model import verify

XACRO_NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'
runner = CliRunner()
LIMIT = 'effort="1" velocity="1"'


def run(*args, input=None):
    r = runner.invoke(app, list(map(str, args)), input=input)
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    assert "Traceback" not in r.stderr and "internal error" not in r.stderr, r.stderr
    return r


def gripper(finger2_mimic: str = "finger1") -> str:
    """An arm joint, then a hand with two fingers on two branches; finger2 mimics ``finger2_mimic``."""
    return f"""<robot name="g">
  <link name="base"/><link name="hand"/><link name="left"/><link name="right"/>
  <joint name="arm" type="revolute"><parent link="base"/><child link="hand"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" {LIMIT}/></joint>
  <joint name="finger1" type="prismatic"><parent link="hand"/><child link="left"/>
    <origin xyz="0 0.05 0.1"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" {LIMIT}/></joint>
  <joint name="finger2" type="prismatic"><parent link="hand"/><child link="right"/>
    <origin xyz="0 -0.05 0.1"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" {LIMIT}/>
    <mimic joint="{finger2_mimic}"/></joint>
</robot>
"""


def line_of(text: str, fragment: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), start=1) if fragment in line)


# --- item 5: a master off the chain ----------------------------------------------------------


def test_mimic_master_off_the_chain_is_refused_naming_it(tmp_path):
    out = tmp_path / "out.json"
    r = run("convert", "-", "--tip", "right", "-o", out, "-q", input=gripper())
    assert r.exit_code == 1
    (line,) = r.stderr.strip().splitlines()
    assert "joint 'finger2' mimics 'finger1', which is not on the chain 'base' -> 'right'" in line, line
    assert not out.exists()


def test_mimic_master_on_the_chain_still_converts():
    # finger2 mimics the arm joint, on its chain: one variable, the finger follows it.
    conv = api.convert("-", stdin_text=gripper("arm"), tip="right", samples=50)
    assert conv.chain.variables == ("arm",) and conv.report.passed
    np.testing.assert_array_equal(conv.chain.expand([[0.3]]), [[0.3, 0.3]])


# --- item 6: a defect off the chain ----------------------------------------------------------


def test_broken_mimic_off_the_chain_is_a_warning_and_the_chain_converts(tmp_path):
    text = gripper("no_such_joint")
    out = tmp_path / "out.json"
    r = run("convert", "-", "--tip", "left", "-o", out, "-q", input=text)
    assert r.exit_code == 0, r.stderr
    (line,) = r.stderr.strip().splitlines()
    at = line_of(text, '<joint name="finger2"')
    assert line.startswith(f'warning: -:{at}: <joint name="finger2">: <mimic joint="no_such_joint">'), line
    assert "no such joint" in line
    doc = json.loads(out.read_text())
    assert [j["name"] for j in doc["joints"]] == ["arm", "finger1"]


def test_broken_mimic_on_the_chain_stays_an_error(tmp_path):
    text = gripper("no_such_joint")
    out = tmp_path / "out.json"
    r = run("convert", "-", "--tip", "right", "-o", out, "-q", input=text)
    assert r.exit_code == 1
    (line,) = r.stderr.strip().splitlines()
    at = line_of(text, '<joint name="finger2"')
    assert line == f'error: -:{at}: <joint name="finger2">: <mimic joint="no_such_joint">: no such joint', (
        line
    )
    assert not out.exists()


def test_inverted_limits_off_the_chain_say_nothing(tmp_path):
    """lower above upper is Bullet's "no limit" (issue 18): not a defect; a joint off the chain
    is not in the output, so nothing is said about it."""
    text = gripper().replace('<limit lower="0" upper="0.04"', '<limit lower="0.04" upper="0"', 1)
    r = run(
        "convert",
        "-",
        "--tip",
        "right",
        "-f",
        "json",
        "-q",
        input=text.replace('<mimic joint="finger1"/>', ""),
    )
    assert r.exit_code == 0, r.stderr
    assert r.stderr == ""


# --- item 14: unknown xacro arguments --------------------------------------------------------

XACRO_ARM = f"""<robot name="x" {XACRO_NS}>
  <xacro:arg name="length" default="0.3"/>
  <link name="a"/><link name="b"/>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0 0 $(arg length)"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" {LIMIT}/></joint>
</robot>
"""


def test_unknown_xacro_argument_is_a_warning(tmp_path):
    source = tmp_path / "arm.urdf.xacro"
    source.write_text(XACRO_ARM)
    r = run("convert", source, "-a", "lenght:=0.5", "-a", "length:=0.4", "-f", "json", "-q")
    assert r.exit_code == 0, r.stderr
    (line,) = r.stderr.strip().splitlines()
    assert line.startswith(f"warning: {source}: --arg lenght: the description declares no xacro argument"), (
        line
    )
    assert "did you mean 'length'?" in line
    conv = api.convert(source, args={"lenght": "0.5", "length": "0.4"}, samples=10)
    assert 'xyz="0 0 0.4"' in conv.source.urdf  # the declared argument did apply
    assert conv.warnings == (line.removeprefix("warning: "),)


def test_declared_and_read_arguments_give_no_warning(tmp_path):
    source = tmp_path / "arm.urdf.xacro"
    # 'extra' is not declared, but $(arg extra) reads it: xacro needs it given, so it is known.
    source.write_text(
        XACRO_ARM.replace('<link name="a"/>', '<link name="a$(arg extra)"/>').replace(
            '<parent link="a"/>', '<parent link="a$(arg extra)"/>'
        )
    )
    r = run("convert", source, "-a", "length:=0.4", "-a", "extra:=_x", "-f", "json", "-q")
    assert r.exit_code == 0 and r.stderr == "", r.stderr


# --- item 17: qlim as the URDF specification says ---------------------------------------------


def limits_arm(limit_j1: str, limit_j2: str, type_j3: str = "continuous") -> str:
    return f"""<robot name="q">
  <link name="a"/><link name="b"/><link name="c"/><link name="d"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>{limit_j1}</joint>
  <joint name="j2" type="prismatic"><parent link="b"/><child link="c"/><origin xyz="0.2 0 0"/>
    <axis xyz="1 0 0"/>{limit_j2}</joint>
  <joint name="j3" type="{type_j3}"><parent link="c"/><child link="d"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 1 0"/><limit {LIMIT}/></joint>
</robot>
"""


def test_absent_lower_and_upper_are_zero():
    text = limits_arm(f"<limit {LIMIT}/>", f'<limit upper="0.5" {LIMIT}/>')
    r = run("convert", "-", "-f", "json", "-q", input=text)
    assert r.exit_code == 0, r.stderr
    qlim = {j["name"]: j["qlim"] for j in json.loads(r.stdout)["joints"]}
    # URDF: lower and upper default to 0; a continuous joint has no limits whatever it writes.
    assert qlim == {"j1": [0.0, 0.0], "j2": [0.0, 0.5], "j3": None}


def test_a_joint_locked_by_its_limits_is_still_verified_over_a_span():
    # [0, 0] locks j1, yet the DH identity must hold wherever it stands: it is sampled around 0.
    text = limits_arm(f"<limit {LIMIT}/>", f'<limit lower="-0.1" upper="0.5" {LIMIT}/>')
    conv = api.convert("-", stdin_text=text, samples=200)
    assert conv.chain.joints[0].qlim == (0.0, 0.0) and conv.report.passed
    q = verify.configurations(conv.chain, 200, seed=0)
    assert np.ptp(q[:, 0]) > 1.0  # the locked joint moved in the verification


# --- item 12: line numbers of the file the user has ------------------------------------------

TOP = f"""<?xml version="1.0"?>
<robot name="x" {XACRO_NS}>
  <xacro:include filename="parts.xacro"/>
  <link name="a"/>
  <link name="b"/>

  <xacro:part name="j2" parent="b" child="c"/>
  <link name="c"/>
  <joint name="j1" type="revolute">
    <parent link="a"/><child link="b"/>
    <origin xyz="0 0 {{z}}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" {LIMIT}/>
  </joint>
</robot>
"""
PARTS = f"""<robot {XACRO_NS}>
  <!-- a macro, its joint on line 4 -->
  <xacro:macro name="part" params="name parent child">
    <joint name="${{name}}" type="revolute">
      <parent link="${{parent}}"/><child link="${{child}}"/>
      <axis xyz="0 1 0"/><limit lower="{{lower}}" upper="-1" {LIMIT}/>
    </joint>
  </xacro:macro>
</robot>
"""


def xacro_files(tmp_path, z="0.2", lower="-2"):
    top = tmp_path / "arm.urdf.xacro"
    top.write_text(TOP.replace("{z}", z))
    (tmp_path / "parts.xacro").write_text(PARTS.replace("{lower}", lower))
    return top


def test_error_in_a_xacro_file_names_its_own_line(tmp_path):
    top = xacro_files(tmp_path, z="nan")
    r = run("convert", top, "-f", "json", "-q")
    assert r.exit_code == 1
    (line,) = r.stderr.strip().splitlines()
    at = line_of(TOP, '<joint name="j1"')
    assert line.startswith(f'error: {top}:{at}: <joint name="j1">: <origin xyz="0 0 nan">'), line


def test_error_in_a_macro_names_the_line_of_the_included_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the include is shown relative to the current folder
    top = xacro_files(tmp_path, lower="-1e400")
    r = run("convert", top.name, "-f", "json", "-q")
    assert r.exit_code == 1
    (line,) = r.stderr.strip().splitlines()
    at = line_of(PARTS, '<joint name="${name}"')
    assert line.startswith(
        f'error: parts.xacro:{at} (via {top.name}): <joint name="j2">: <limit lower="-1e400">'
    ), line


def test_a_notice_in_a_macro_names_the_line_of_the_included_file(tmp_path, monkeypatch):
    """lower above upper (Bullet's "no limit") is read as unlimited: said even with -q, at the
    line of the file that writes the joint."""
    monkeypatch.chdir(tmp_path)
    top = xacro_files(tmp_path, lower="1")
    r = run("convert", top.name, "-f", "json", "-q")
    assert r.exit_code == 0, r.stderr
    (line,) = r.stderr.strip().splitlines()
    at = line_of(PARTS, '<joint name="${name}"')
    assert line == (
        f'warning: parts.xacro:{at} (via {top.name}): <joint name="j2">: <limit lower="1" upper="-1">: '
        'lower is above upper, Bullet\'s "no limit": read as unlimited'
    )
    doc = json.loads(r.stdout)
    assert [j["qlim"] for j in doc["joints"]] == [[-1.0, 1.0], None]


def test_the_expanded_urdf_carries_no_line_marks(tmp_path):
    from baxter_dh_cli.source import load

    source = load.load(xacro_files(tmp_path))
    assert "baxter_dh" not in source.urdf and 'name="j2"' in source.urdf
    assert "baxter_dh" not in load.load().urdf.split("-->", 1)[1]  # (past the bundled file's comment)


def test_xacro_error_in_a_macro_names_the_line_it_is_written_on(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    top = xacro_files(tmp_path, lower="${1/0}")
    r = run("convert", top.name, "-f", "json", "-q")
    assert r.exit_code == 1
    (line,) = r.stderr.strip().splitlines()
    at = line_of(PARTS, "<limit lower=")
    assert line.startswith(
        f'error: parts.xacro:{at} (via {top.name}): <limit> of <joint name="j2">: xacro: division by zero'
    ), line

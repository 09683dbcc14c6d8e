"""Named poses from a MoveIt SRDF (issue 20, item 2): read safely, carried into every format.

The expectations are the SRDF's own numbers (read here with lxml, independently of the tool),
the tuck/untuck table of analysis/trajectory.py (Baxter's tuck_arms targets), the URDF's forward
kinematics, and the exported code run in its own interpreter (RTB-Python, Octave).
"""

from __future__ import annotations

import json
import re

import numpy as np
import octave
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lxml import etree
from paths import FIXTURES
from test_escaping import names as escaping_names  # noqa: E402
from test_export_rtb_python import load_module
from test_schema import validate
from typer.testing import CliRunner

from baxter_dh_cli import api, export
from baxter_dh_cli.analysis import trajectory
from baxter_dh_cli.cli import app
from baxter_dh_cli.errors import ConversionError, UnsafeXMLError
from baxter_dh_cli.export import matlab_common, to_rtb_python
from baxter_dh_cli.model import kinematics
from baxter_dh_cli.source import srdf

UR5 = FIXTURES / "datasheets" / "ur5.urdf"
UR5_SRDF = FIXTURES / "srdf" / "ur5.srdf"
HOSTILE = "'); system('touch PWNED'); %\"\"\" import os #"
runner = CliRunner()


def srdf_states(path) -> dict[str, dict[str, float]]:
    """name -> joint -> value of every group_state, first of a name kept, read with lxml here."""
    root = etree.parse(str(path)).getroot()
    out: dict[str, dict[str, float]] = {}
    for state in root.iter("group_state"):
        values = {j.get("name"): float(j.get("value")) for j in state.iter("joint")}
        out.setdefault(state.get("name"), values)
    return out


@pytest.fixture(scope="module")
def ur5():
    return api.convert(str(UR5), chain="manipulator", srdf=str(UR5_SRDF), samples=50)


def expected_poses(conv) -> dict[str, list[float]]:
    states = srdf_states(UR5_SRDF)
    variables = conv.model.variables
    return {name: [v[j] for j in variables] for name, v in states.items() if all(j in v for j in variables)}


def test_states_become_poses_in_variables_order(ur5):
    assert (ur5.chain.base_link, ur5.chain.tip_link) == ("base", "tool0")  # the SRDF's chain group
    expected = expected_poses(ur5)
    assert {k: list(v) for k, v in ur5.poses.items()} == expected
    assert "no_elbow" not in ur5.poses and "open" not in ur5.poses  # lacks a joint; another group
    assert ur5.poses["up"] == (0.1, -1.5707, 0.0, -1.5707, 0.0, 0.25)  # finger_joint is off the chain
    (line,) = [n for n in ur5.notices if "group_state" in n]
    assert "'no_elbow'" in line and "elbow_joint" in line and "skipped" in line and "ur5.srdf:29" in line


def test_bundled_baxter_has_tuck_and_untuck():
    for side in ("left", "right"):
        conv = api.convert(None, chain=side, samples=0)
        for name in ("tuck", "untuck"):
            expected = trajectory.baxter_pose(name, conv.model.variables, side)
            np.testing.assert_array_equal(conv.poses[name], expected)
        assert conv.pose_notices == ()  # the other arm's states are another group's: left out
    head = api.convert(None, chain="head", samples=0)
    assert head.poses == {}


def test_srdf_chain_groups_are_named_chains():
    r = runner.invoke(app, ["chains", str(UR5), "--srdf", str(UR5_SRDF), "-f", "json"])
    assert r.exit_code == 0, r.output
    named = {c["name"]: (c["base"], c["tip"]) for c in json.loads(r.stdout)["named"]}
    assert named["manipulator"] == ("base", "tool0")
    # The bundled SRDF's groups are the presets' left and right: listed once.
    r = runner.invoke(app, ["chains", "-f", "json"])
    named = [(c["name"], c["base"], c["tip"]) for c in json.loads(r.stdout)["named"]]
    assert ("left", "left_arm_mount", "left_gripper") in named and len(named) == len(set(named)) == 3


def test_json_poses_validate_and_keep_the_names(ur5):
    doc = json.loads(export.render(ur5, "json"))
    validate(doc)
    assert doc["poses"] == expected_poses(ur5)
    assert HOSTILE in doc["poses"]


def test_rtb_python_poses_are_attributes_and_configs(rtb, ur5, tmp_path):
    path = tmp_path / "ur5_poses.py"
    path.write_text(export.render(ur5, "rtb-python"))
    robot = load_module(path, "ur5_poses").robot
    names = to_rtb_python.pose_names(ur5.poses)
    for name, values in expected_poses(ur5).items():
        np.testing.assert_array_equal(getattr(robot, names[name]), values)
        np.testing.assert_array_equal(robot.configs[names[name]], values)
    # The robot's own attributes are not replaced; colliding names get a suffix.
    assert callable(robot.fkine) and robot.n == 6
    assert names["fkine"] == "fkine_2" and {names["a-b"], names["a_b"]} == {"a_b", "a_b_2"}
    assert names["__class__"] == "class_" and names["1st pose"] == "_1st_pose"
    assert names[HOSTILE].isidentifier()
    # A pose is a pose of the arm: fkine at it is the URDF's FK there.
    q = np.array(expected_poses(ur5)["up"])
    np.testing.assert_allclose(robot.fkine(robot.up).A, kinematics.chain_fk(ur5.chain, q), atol=1e-9)


def test_rtb_python_ets_poses_are_attributes_and_configs(rtb, ur5, tmp_path):
    """The ETS export carries the same named poses as the DHRobot export (issue 20, item 2)."""
    path = tmp_path / "ur5_ets_poses.py"
    path.write_text(export.render(ur5, "rtb-python-ets"))
    robot = load_module(path, "ur5_ets_poses").robot
    names = to_rtb_python.pose_names(ur5.poses)
    expected = expected_poses(ur5)
    assert expected and robot.n == 6
    for name, values in expected.items():
        np.testing.assert_array_equal(getattr(robot, names[name]), values)
        np.testing.assert_array_equal(robot.configs[names[name]], values)
    q = np.array(expected["up"])
    np.testing.assert_allclose(robot.fkine(robot.up).A, kinematics.chain_fk(ur5.chain, q), atol=1e-9)


def test_bundled_baxter_ets_has_untuck(rtb, tmp_path):
    conv = api.convert(None, chain="left", samples=10)
    path = tmp_path / "baxter_left_ets.py"
    path.write_text(export.render(conv, "rtb-python-ets"))
    robot = load_module(path, "baxter_left_ets").robot
    for name in ("tuck", "untuck"):
        expected = trajectory.baxter_pose(name, conv.model.variables, "left")
        np.testing.assert_array_equal(getattr(robot, name), expected)
        np.testing.assert_allclose(
            robot.fkine(expected).A, kinematics.chain_fk(conv.chain, np.array(expected)), atol=1e-9
        )


def test_robot_default_works_as_the_issue_asks(rtb, tmp_path):
    text = UR5_SRDF.read_text().replace('name="home"', 'name="default"')
    path = tmp_path / "ur5.srdf"
    path.write_text(text)
    conv = api.convert(str(UR5), chain="manipulator", srdf=str(path), samples=0)
    script = tmp_path / "ur5_default.py"
    script.write_text(export.render(conv, "rtb-python"))
    robot = load_module(script, "ur5_default").robot
    np.testing.assert_array_equal(robot.default, [0, -1.5707, 1.5707, -1.5707, -1.5707, 0])


def test_the_rtb_python_names_cover_the_installed_robot_attributes(rtb):
    from roboticstoolbox import ET, ETS, DHRobot, RevoluteDH, Robot

    names = set(dir(DHRobot([RevoluteDH()], name="x"))) | set(dir(Robot(ETS([ET.Rz()]))))
    assert {n for n in names if not n.startswith("_")} <= to_rtb_python.ROBOT_ATTRIBUTES


def test_matlab_function_gives_the_poses_in_octave(ur5, tmp_path):
    octave.executable()
    (tmp_path / "ur5_fkine.m").write_text(export.render(ur5, "matlab", name="ur5_fkine"))
    names = matlab_common.pose_names(ur5.poses)
    code = ["P = ur5_fkine('poses');"]
    code += [f"fprintf('%s %s\\n', '{names[n]}', num2str(P.{names[n]}, 17));" for n in ur5.poses]
    code.append("fprintf('fields %d\\n', numel(fieldnames(P)));")
    result = octave.run_script("\n".join(code), tmp_path)
    assert result.returncode == 0, result.stderr
    got = {line.split()[0]: [float(v) for v in line.split()[1:]] for line in result.stdout.splitlines()}
    assert got.pop("fields") == [len(ur5.poses)]
    assert got == {names[n]: v for n, v in expected_poses(ur5).items()}
    assert not (tmp_path / "PWNED").exists()


@pytest.mark.parametrize("fmt", ["rtb-matlab", "rst-matlab"])
def test_matlab_scripts_define_a_variable_per_pose(ur5, tmp_path, fmt):
    """The scripts' pose lines run in Octave (the toolboxes themselves need MATLAB or RTB_DIR)."""
    octave.executable()
    text = export.render(ur5, fmt)
    block = text.split("% Named poses", 1)[1].split("\n", 1)[1].strip().splitlines()
    names = matlab_common.pose_names(ur5.poses)
    assert len(block) == len(ur5.poses) and "robot" not in [line.split(" = ")[0] for line in block]
    code = [*block, "pi_is_pi = pi;"]
    code += [f"fprintf('%s %s\\n', '{names[n]}', num2str({names[n]}, 17));" for n in ur5.poses]
    code.append("fprintf('pi %s\\n', num2str(pi_is_pi, 17));")
    result = octave.run_script("\n".join(code), tmp_path)
    assert result.returncode == 0, result.stderr
    got = {line.split()[0]: [float(v) for v in line.split()[1:]] for line in result.stdout.splitlines()}
    assert got.pop("pi") == [pytest.approx(np.pi, abs=1e-15)]  # a pose named pi does not shadow it
    assert got == {names[n]: v for n, v in expected_poses(ur5).items()}
    assert names["pi"] == "pi_2" and names["end"] == "x_end" and names["robot"] == "robot_2"
    assert not (tmp_path / "PWNED").exists()


def test_hostile_names_stay_in_comments_only(ur5):
    for fmt in ("rtb-python", "rtb-matlab", "rst-matlab", "matlab"):
        text = export.render(ur5, fmt)
        for line in text.splitlines():
            if "system(" in line:  # only ever after a comment sign
                comment = "#" if fmt == "rtb-python" else "%"
                assert line.index(comment) < line.index("system("), (fmt, line)


@pytest.mark.parametrize(
    ("name", "error"),
    [
        ("srdf_entity.srdf", "DOCTYPE"),
        ("srdf_bad_value.srdf", 'value="nan">: not a finite number'),
        ("srdf_truncated.srdf", "malformed XML"),
    ],
)
def test_a_bad_srdf_is_one_line_and_writes_nothing(tmp_path, name, error):
    out = tmp_path / "out.json"
    path = FIXTURES / "broken" / name
    r = runner.invoke(app, ["convert", str(UR5), "--chain", "arm", "--srdf", str(path), "-o", str(out)])
    assert r.exit_code != 0 and not out.exists()
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and error in lines[0] and name in lines[0] and "Traceback" not in r.output


def test_an_srdf_entity_never_expands():
    with pytest.raises(UnsafeXMLError):
        srdf.read(FIXTURES / "broken" / "srdf_entity.srdf")
    with pytest.raises(ConversionError, match="billion_laughs.urdf:.*DOCTYPE"):
        srdf.read(FIXTURES / "broken" / "billion_laughs.urdf")


def test_rtb_python_pose_lines_are_a_helper_for_other_exports(ur5):
    lines = to_rtb_python.pose_lines(ur5, target="model")
    assert sum(line.startswith("model.addconfiguration_attr(") for line in lines) == len(ur5.poses)
    assert re.search(r"^model\.addconfiguration_attr\('fkine_2', .*# fkine$", "\n".join(lines), re.M)


# --- hostile and random pose names in every destination ---------------------------------------


def _with_poses(conv, pose_names):
    import dataclasses

    values = {
        name: tuple(0.1 * (k + 1) + 0.01 * i for i in range(len(conv.model.variables)))
        for k, name in enumerate(pose_names)
    }
    return dataclasses.replace(conv, poses=values)


def check_pose_names(conv) -> None:
    """Every destination: JSON keys exact; Python and MATLAB identifiers valid, unique, none of
    the robot's or the script's own; the name as written back from the comment."""
    import ast

    from test_escaping import undo_one_line

    names = list(conv.poses)
    doc = json.loads(export.render(conv, "json"))
    assert list(doc["poses"]) == names and [tuple(v) for v in doc["poses"].values()] == list(
        conv.poses.values()
    )
    py = export.render(conv, "rtb-python")
    calls = [
        node.value
        for node in ast.parse(py).body
        if isinstance(node, ast.Expr)
        and isinstance(node.value, ast.Call)
        and getattr(node.value.func, "attr", "") == "addconfiguration_attr"
    ]
    idents = [ast.literal_eval(c.args[0]) for c in calls]
    assert len(set(idents)) == len(names) and all(i.isidentifier() for i in idents)
    assert not set(idents) & to_rtb_python.ROBOT_ATTRIBUTES
    assert idents == list(to_rtb_python.pose_names(conv.poses).values())
    for name, ident in zip(names, idents, strict=True):
        line = next(x for x in py.splitlines() if x.startswith(f"robot.addconfiguration_attr({ident!r},"))
        assert (undo_one_line(line.split("  # ", 1)[1]) if "  # " in line else ident) == name
    matlab_ident = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,62}")
    for fmt in ("rtb-matlab", "rst-matlab", "matlab"):
        text = export.render(conv, fmt)
        lines = [x.lstrip() for x in text.split("% Named poses", 1)[1].splitlines()[1:]]
        if fmt == "matlab":  # fields of the struct P = NAME('poses') returns
            lines = [x.removeprefix("out.") for x in lines if x.startswith("out.")]
        lines = lines[: len(names)]
        got = [x.split(" = ", 1)[0] for x in lines]
        assert got == list(matlab_common.pose_names(conv.poses).values()), fmt
        assert len(set(got)) == len(names) and all(matlab_ident.fullmatch(g) for g in got)
        assert not set(got) & {"robot", "L", "pi", "end", "for", "function"}
        for name, line in zip(names, lines, strict=True):
            ident = line.split(" = ", 1)[0]
            assert (undo_one_line(line.split("  % ", 1)[1]) if "  % " in line else ident) == name


def test_hostile_pose_names_in_every_destination(ur5, tmp_path):
    from test_escaping import HOSTILE, SENTINEL, import_scripts

    conv = _with_poses(ur5, list(dict.fromkeys(HOSTILE)))
    check_pose_names(conv)
    import_scripts(tmp_path, {"hostile_poses": export.render(conv, "rtb-python")})
    assert not (tmp_path / SENTINEL).exists()


@settings(
    derandomize=True,
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(pose_names=st.lists(escaping_names, min_size=1, max_size=6, unique=True))
def test_any_pose_name_comes_back_from_every_destination(ur5, pose_names):
    check_pose_names(_with_poses(ur5, pose_names))

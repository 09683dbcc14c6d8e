"""convert --config FILE.toml and pyproject.toml's [tool.baxter-dh]: a chain per robot.

The outputs are checked against the URDFs' own forward kinematics (test_cli.urdf_chain); the
errors by their file, line and key; the line of every key by a property test over generated
TOML documents (batch/tomlkeys.py), whose lines are known by construction.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from paths import FIXTURES
from test_cli import dh_fk_from_json, urdf_chain

from baxter_dh_cli.batch import config as config_mod
from baxter_dh_cli.batch import tomlkeys
from baxter_dh_cli.batch.config import tomllib
from baxter_dh_cli.model import kinematics, verify

UR5, UR10 = FIXTURES / "datasheets" / "ur5.urdf", FIXTURES / "datasheets" / "ur10.urdf"
WS = FIXTURES / "ws" / "src"

CONFIG = """\
out_dir = "models"                 # paths are relative to this file
formats = ["json", "rtb-matlab"]
samples = 50

[[robot]]
input = "descriptions/ur5.urdf"
base = "base"
tip = "tool0"
convention = "modified"

[[robot]]
input = "descriptions/ur5.urdf"
tip = "flange"

[[robot]]
input = "descriptions/ur10.urdf"
chain = "arm"                      # also all_chains, args (xacro), package_paths, ...
"""


def baxter_dh(*args, cwd) -> subprocess.CompletedProcess:
    """The command as a user runs it, in its own process (the cwd matters here)."""
    env = {**os.environ, "COLUMNS": "200"}
    command = [sys.executable, "-m", "baxter_dh_cli", *args]
    return subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=600, env=env)


@pytest.fixture
def project(tmp_path):
    """A project folder with two UR descriptions, the issue's config layout."""
    (tmp_path / "descriptions").mkdir()
    shutil.copy(UR5, tmp_path / "descriptions" / "ur5.urdf")
    shutil.copy(UR10, tmp_path / "descriptions" / "ur10.urdf")
    (tmp_path / "models.toml").write_text(CONFIG)
    return tmp_path


def fk_matches(doc: dict, path, base, tip) -> None:
    chain = urdf_chain(str(path), base, tip)
    q = verify.configurations(chain, 20, seed=5)
    want = kinematics.chain_fk(chain, q)
    for k in range(len(q)):
        np.testing.assert_allclose(dh_fk_from_json(doc, q[k]), want[k], rtol=0, atol=1e-9)


def test_each_robot_gets_its_chain_and_options(project):
    run = baxter_dh("convert", "--config", "models.toml", cwd=project)
    assert run.returncode == 0, run.stderr
    models = project / "models"
    assert sorted(p.name for p in models.iterdir()) == [
        "ur10_arm.json",
        "ur10_arm.m",
        "ur5_base_tool0.json",  # two robots of one input: told apart by their chain's ends
        "ur5_base_tool0.m",
        "ur5_flange.json",
        "ur5_flange.m",
    ]
    first = json.loads((models / "ur5_base_tool0.json").read_text())
    assert first["convention"] == "modified" and (first["base_link"], first["tip_link"]) == ("base", "tool0")
    fk_matches(first, UR5, "base", "tool0")
    second = json.loads((models / "ur5_flange.json").read_text())
    assert second["convention"] == "standard" and second["tip_link"] == "flange"
    fk_matches(second, UR5, None, "flange")
    third = json.loads((models / "ur10_arm.json").read_text())
    assert (third["base_link"], third["tip_link"]) == ("base", "tool0")
    fk_matches(third, UR10, "base", "tool0")
    assert first["verification"]["samples"] == 50  # the top's samples, for every robot


def test_check_passes_then_names_a_changed_output(project):
    assert baxter_dh("convert", "--config", "models.toml", cwd=project).returncode == 0
    ok = baxter_dh("convert", "--config", "models.toml", "--check", cwd=project)
    assert ok.returncode == 0, ok.stderr
    assert "3 unchanged" in ok.stderr and "provenance changed" not in ok.stderr
    target = project / "models" / "ur5_flange.json"
    doc = json.loads(target.read_text())
    doc["joints"][1]["a"] += 1e-3
    target.write_text(json.dumps(doc, indent=2))
    bad = baxter_dh("convert", "--config", "models.toml", "--check", cwd=project)
    assert bad.returncode == 1
    assert "ur5_flange.json differs" in bad.stderr and "1 differs" in bad.stderr


def test_pyproject_table_and_check(project):
    body = CONFIG.replace("[[robot]]", "[[tool.baxter-dh.robot]]")
    head, _, robots = body.partition("[[tool")
    (project / "pyproject.toml").write_text(
        '[project]\nname = "x"\n\n[tool.baxter-dh]\n' + head + "[[tool" + robots
    )
    run = baxter_dh("convert", "--config", "pyproject.toml", cwd=project)
    assert run.returncode == 0, run.stderr
    assert len(list((project / "models").glob("*.json"))) == 3
    check = baxter_dh("convert", "--config", "pyproject.toml", "--check", cwd=project)
    assert check.returncode == 0 and "3 unchanged" in check.stderr, check.stderr


def test_paths_are_relative_to_the_config_file(project, tmp_path_factory):
    elsewhere = tmp_path_factory.mktemp("elsewhere")
    run = baxter_dh("convert", "--config", str(project / "models.toml"), cwd=elsewhere)
    assert run.returncode == 0, run.stderr
    assert (project / "models" / "ur10_arm.json").is_file() and not list(elsewhere.iterdir())


def test_no_input_stays_the_bundled_baxter_whatever_the_folder_holds(project):
    """Always opt in: a models.toml or pyproject.toml in the cwd changes nothing."""
    (project / "pyproject.toml").write_text('[tool.baxter-dh]\nout_dir = "models"\n')
    (project / "baxter-dh.toml").write_text(CONFIG)
    run = baxter_dh("convert", "-q", "-n", "5", cwd=project)
    assert run.returncode == 0, run.stderr
    doc = json.loads(run.stdout)
    assert doc["robot"] == "baxter" and doc["tip_link"] == "left_gripper"
    assert not (project / "models").exists()


def test_robot_overrides_top_and_picks_its_own_chain(project):
    (project / "c.toml").write_text(
        'out_dir = "m"\nconvention = "modified"\nbase = "base"\ntip = "tool0"\nsamples = 20\n'
        'self_check = "poses"\nformats = ["json", "rtb-python"]\n'
        '[[robot]]\ninput = "descriptions/ur5.urdf"\n'
        '[[robot]]\ninput = "descriptions/ur10.urdf"\nchain = "arm"\nconvention = "standard"\nname = "big"\n'
    )
    run = baxter_dh("convert", "--config", "c.toml", cwd=project)
    assert run.returncode == 0, run.stderr
    ur5 = json.loads((project / "m" / "ur5.json").read_text())
    assert ur5["convention"] == "modified" and ur5["base_link"] == "base"
    big = json.loads((project / "m" / "big_arm.json").read_text())  # chain replaces the top's base/tip
    assert big["convention"] == "standard"
    script = (project / "m" / "ur5.py").read_text()
    assert "SELF_CHECK_POSES" in script and "SELF_CHECK_TAU" not in script  # self_check reached it


def test_args_and_package_paths(tmp_path):
    """xacro args and package folders per robot (package_paths relative to the config)."""
    shutil.copytree(WS / "demo_description", tmp_path / "robots" / "demo_description")
    shutil.copytree(WS / "demo_parts", tmp_path / "deps" / "demo_parts")
    text = (
        'out_dir = "m"\nsamples = 20\n[[robot]]\ninput = "robots/demo_description/urdf/demo.urdf.xacro"\n'
        'package_paths = ["deps"]\nallow_paths = ["deps"]\nargs = { tool_length = 0.25 }\n'
    )
    (tmp_path / "c.toml").write_text(text)
    run = baxter_dh("convert", "--config", "c.toml", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    doc = json.loads((tmp_path / "m" / "demo.json").read_text())
    assert doc["source"]["xacro_args"] == {"tool_length": "0.25"}
    description = tmp_path / "robots" / "demo_description" / "urdf" / "demo.urdf.xacro"
    for length in ("0.25", "0.1"):  # the FK with the config's argument, not the default's
        chain = urdf_chain(str(description), None, None, {"tool_length": length}, [str(tmp_path / "deps")])
        q = verify.configurations(chain, 5, seed=1)
        same = np.allclose(dh_fk_from_json(doc, q[1]), kinematics.chain_fk(chain, q)[1], rtol=0, atol=1e-9)
        assert same == (length == "0.25")
    (tmp_path / "c.toml").write_text(text.replace('package_paths = ["deps"]\n', ""))
    missing = baxter_dh("convert", "--config", "c.toml", cwd=tmp_path)
    assert missing.returncode == 1 and "demo_parts" in missing.stderr


def _error(folder, text: str, name: str = "c.toml") -> str:
    (folder / name).write_text(text)
    run = baxter_dh("convert", "--config", name, cwd=folder)
    assert run.returncode == 2, (run.returncode, run.stderr)
    lines = [line for line in run.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, run.stderr  # one line
    return lines[0]


ROBOT = '[[robot]]\ninput = "descriptions/ur5.urdf"\n'


@pytest.mark.parametrize(
    ("extra", "key", "words"),
    [
        ('tipp = "tool0"\n', "robot[2].tipp", "unknown key 'tipp'; did you mean 'tip'?"),
        ("tip = 3\n", "robot[2].tip", "expected a link name (a string), got 3"),
        ("samples = -1\n", "robot[2].samples", "expected a whole number, 0 or more, got -1"),
        ("gravity = [0, 9.81]\n", "robot[2].gravity", "expected three numbers"),
        ('formats = ["jsn"]\n', "robot[2].formats", "expected a list of formats (json, csv"),
        ('self_check = "torques"\n', "robot[2].self_check", 'expected "all", "poses" or "none"'),
        ('chain = "arm"\ntip = "tool0"\n', "robot[2].tip", "tip and chain do not go together"),
        ('all_chains = true\ntip = "tool0"\n', "robot[2].tip", "tip and all_chains = true do not go"),
        ('name = "../x"\n', "robot[2].name", "use ASCII letters, digits"),
        ("[robot.args]\nok = 1\n[robot.nested]\nx = 1\n", "robot[2].nested", "unknown key 'nested'"),
    ],
)
def test_bad_keys_are_one_line_naming_file_line_and_key(project, extra, key, words):
    text = 'out_dir = "m"\n' + ROBOT + "\n# a comment [[robot]]\n" + ROBOT + extra
    bad_line = 8 + next(i for i, line in enumerate(extra.splitlines()) if key.split(".")[-1] in line)
    line = _error(project, text)
    assert line.startswith(f"error: c.toml:{bad_line}: {key}: "), line
    assert words in line


def test_missing_input_and_top_level_faults(project):
    line = _error(project, 'out_dir = "m"\n' + ROBOT + '[[robot]]\ninput = "descriptions/ur3.urdf"\n')
    assert line == "error: c.toml:5: robot[2].input: descriptions/ur3.urdf: no such file or folder"
    assert "c.toml:2: outdir: unknown key 'outdir'; did you mean 'out_dir'?" in _error(
        project, 'samples = 3\noutdir = "m"\n' + ROBOT
    )
    assert "out_dir is missing" in _error(project, ROBOT)
    assert "c.toml:1: robot: expected one [[robot]] table or more" in _error(
        project, 'robot = "x"\nout_dir = "m"\n'
    )
    assert "not valid TOML" in _error(project, "out_dir = [\n")
    assert "robot[1]: input is missing" in _error(project, 'out_dir = "m"\n[[robot]]\ntip = "x"\n')
    assert "c.toml:1: tip: tip and chain do not go together" in _error(
        project, 'tip = "a"\nchain = "b"\nout_dir = "m"\n' + ROBOT
    )


def test_pyproject_errors_name_the_table_path(project):
    text = '[project]\nname = "x"\n\n[tool.baxter-dh]\nout_dir = "m"\n\n[[tool.baxter-dh.robot]]\n'
    text += 'input = "descriptions/ur5.urdf"\nbase_link = "base"\n'
    line = _error(project, text, "pyproject.toml")
    assert line.startswith("error: pyproject.toml:9: tool.baxter-dh.robot[1].base_link: unknown key"), line
    assert "no [tool.baxter-dh] table" in _error(project, '[project]\nname = "x"\n', "pyproject.toml")


def test_inline_robots_and_same_outputs_twice(project):
    text = 'out_dir = "m"\nrobot = [\n  { input = "descriptions/ur5.urdf" },\n'
    text += '  { input = "descriptions/ur5.urdf", tpi = "tool0" },\n]\n'
    assert "c.toml:4: robot[2].tpi: unknown key 'tpi'" in _error(project, text)
    same = 'out_dir = "m"\n' + ROBOT + "\n" + ROBOT + 'convention = "modified"\n'
    line = _error(project, same)
    assert "c.toml:5: robot[2]: this robot writes the same outputs as the one at line 2" in line
    assert 'give one of them a name = "..."' in line


def test_command_line_conversion_options_do_not_go_with_config(project):
    for extra in (["--tip", "x"], ["-c", "modified"], ["descriptions/ur5.urdf"], ["--out-dir", "x"]):
        run = baxter_dh("convert", "--config", "models.toml", *extra, cwd=project)
        assert run.returncode == 2 and "does not go with --config" in run.stderr, (extra, run.stderr)


def test_config_load_from_python(project):
    found = config_mod.load(project / "models.toml")
    assert found.out_dir == project / "models"
    tips = [(j.options.request.base, j.options.request.tip, j.options.request.chain) for j in found.jobs]
    assert tips == [("base", "tool0", None), (None, "flange", None), (None, None, "arm")]
    assert [j.options.formats for j in found.jobs] == [("json", "rtb-matlab")] * 3
    assert [j.line for j in found.jobs] == [5, 11, 15]


# --- where each key is written: a property test --------------------------------------------

_NAMES = st.sampled_from(["input", "tip", "base", "a-b", "x_1", "quoted key", "dot.ted", "é"])
_SCALARS = st.one_of(
    st.integers(-5, 5),
    st.booleans(),
    st.text(alphabet=st.sampled_from(list("ab #[]{}='\"\\,\n")), max_size=6),
)


def _key(name: str) -> str:
    return name if all(c.isalnum() and c.isascii() or c in "_-" for c in name) else json.dumps(name)


def _value(v, multiline: bool) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if "\n" in v and multiline and not v.endswith('"') and "\\" not in v:
        return '"""\n' + v.replace('"""', '""\\"') + '"""'
    return json.dumps(v)


@st.composite
def documents(draw):
    """(TOML text, {key path: line}) with top keys, [[robot]] tables or inline robots, sub-tables."""
    lines: list[str] = []
    where: dict[tuple, int] = {}

    def pairs(path: tuple, names: list[str]) -> None:
        for name in names:
            v = draw(_SCALARS)
            if draw(st.booleans()):  # a multi-line array with comments
                lines.append(f"{_key(name)} = [  # [x] = {{")
                where[path + (name,)] = len(lines)
                lines.append(f"  {_value(v, False)}, # ]")
                lines.append("]")
            else:
                where[path + (name,)] = len(lines) + 1
                lines.extend(f"{_key(name)} = {_value(v, draw(st.booleans()))}".split("\n"))
            if draw(st.booleans()):
                lines.append("# [[robot]] name = 1")

    pairs((), draw(st.lists(_NAMES, unique=True, max_size=3)))
    robots = draw(st.integers(1, 3))
    if draw(st.booleans()):
        for i in range(robots):
            lines.append("[[robot]]")
            pairs(("robot", i), draw(st.lists(_NAMES, unique=True, min_size=1, max_size=3)))
            if draw(st.booleans()):
                lines.append("[robot.args]")
                pairs(("robot", i, "args"), draw(st.lists(_NAMES, unique=True, min_size=1, max_size=2)))
    else:
        lines.append("robot = [")
        for i in range(robots):
            names = draw(st.lists(_NAMES, unique=True, min_size=1, max_size=3))
            where[("robot", i)] = where[("robot", i, names[0])] = len(lines) + 1
            lines.append("  { " + f"{_key(names[0])} = {_value(draw(_SCALARS), False)}" + " },")
        lines.append("]")
    return "\n".join(lines) + "\n", where


@settings(max_examples=300, deadline=None)
@given(documents())
def test_key_lines_are_where_the_keys_are_written(doc):
    text, where = doc
    tomllib.loads(text)  # valid TOML, as the config reader sees it first
    found = tomlkeys.key_lines(text)
    for path, line in where.items():
        assert found.get(path) == line, (path, text)


def test_no_sandbox_in_a_config_is_said(project):
    (project / "c.toml").write_text('out_dir = "m"\nno_sandbox = true\nsamples = 5\n' + ROBOT)
    run = baxter_dh("convert", "--config", "c.toml", "-q", cwd=project)
    assert run.returncode == 0, run.stderr
    assert "warning: --no-sandbox: the description may read any file" in run.stderr

"""-f matlab names its function after the file it is written to (issue 13, item 3).

MATLAB and Octave call a function file by its file name, so ``-o mymodel.m`` must define
``function out = mymodel(...)``: the test calls ``mymodel(q)`` in GNU Octave and compares it
with the URDF chain's own forward kinematics. A file name that cannot name the function is a
usage error before any work; stdout keeps NAME_fkine; batch mode picks a name that can.
"""

from __future__ import annotations

import re

import numpy as np
import octave
import pytest
from paths import FIXTURES
from typer.testing import CliRunner

from baxter_dh_cli import api, export
from baxter_dh_cli.cli import app
from baxter_dh_cli.errors import DHError
from baxter_dh_cli.export import to_matlab as matlab
from baxter_dh_cli.model import kinematics, verify

runner = CliRunner()
THREE_LINK = FIXTURES / "three_link.urdf"


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def first_line(path) -> str:
    return path.read_text(encoding="utf-8").split("\n", 1)[0]


def octave_poses(folder, function: str, q: np.ndarray) -> np.ndarray:
    """``function(q_k)`` for every row of q, called by name in Octave in ``folder``."""
    rows = "; ".join(", ".join(repr(float(v)) for v in row) for row in q)
    code = (
        f"Q = [{rows}];\n"
        "for k = 1:size(Q, 1)\n"
        f"  T = {function}(Q(k, :));\n"
        "  fprintf('%.17g ', T'); fprintf('\\n');\n"
        "end\n"
    )
    result = octave.run_script(code, folder)
    assert result.returncode == 0, result.stderr
    lines = [line for line in result.stdout.split("\n") if line.strip()]
    return np.array([[float(v) for v in line.split()] for line in lines]).reshape(-1, 4, 4)


def urdf_poses(conv, k: int = 5) -> tuple[np.ndarray, np.ndarray]:
    q = verify.configurations(conv.chain, k, seed=7)
    return q, np.array([kinematics.chain_fk(conv.chain, conv.chain.expand(qi)) for qi in q])


needs_octave = octave.needs  # a skip without Octave, a failure where CI requires it


@needs_octave
def test_mymodel_m_is_called_as_mymodel(tmp_path):
    target = tmp_path / "mymodel.m"
    result = run("convert", "--chain", "left", "-f", "matlab", "-o", target, "-q")
    assert result.exit_code == 0, result.output
    assert first_line(target) == "function out = mymodel(q, varargin)"
    text = target.read_text(encoding="utf-8")
    assert "Save this file as mymodel.m" in text
    assert "baxter_left_fkine" not in text
    conv = api.convert(chain="left", samples=5)
    q, expected = urdf_poses(conv)
    np.testing.assert_allclose(octave_poses(tmp_path, "mymodel", q), expected, rtol=0, atol=1e-9)


def test_torque_wrapper_is_named_after_the_file_too(tmp_path):
    target = tmp_path / "arm.m"
    assert run("convert", "--chain", "left", "-f", "matlab", "-o", target, "-q").exit_code == 0
    text = target.read_text(encoding="utf-8")
    assert "%     function tau = arm_rne(varargin), tau = arm('rne', varargin{:}); end" in text


@pytest.mark.parametrize(
    "name, why",
    [
        ("my-model.m", "is not a MATLAB function name"),
        ("1.m", "is not a MATLAB function name"),
        ("_x.m", "is not a MATLAB function name"),
        ("a" * 64 + ".m", "is not a MATLAB function name"),
        ("model.m.m", "is not a MATLAB function name"),
        ("end.m", "is a MATLAB keyword"),
        ("function.m", "is a MATLAB keyword"),
        ("pose.m", "is a function the file defines or calls"),
        ("self_check.m", "is a function the file defines or calls"),
        ("max.m", "is a function the file defines or calls"),
        ("nargin.m", "is a function the file defines or calls"),
    ],
)
def test_a_file_name_that_cannot_name_the_function_is_a_usage_error(tmp_path, name, why):
    target = tmp_path / name
    # the input does not exist: the name is refused before any work
    result = run("convert", tmp_path / "missing.urdf", "-f", "matlab", "-o", target)
    assert result.exit_code == 2
    lines = result.output.strip().split("\n")
    assert len(lines) == 1, result.output
    assert str(target) in lines[0] and why in lines[0]
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []


def test_stdout_keeps_the_robot_and_chain_name():
    for args in ([], ["-o", "-"]):
        result = runner.invoke(app, ["convert", "--chain", "left", "-f", "matlab", "-q", *args])
        assert result.exit_code == 0
        assert result.stdout.startswith("function out = baxter_left_fkine(q, varargin)\n")


def test_the_other_formats_ignore_the_name_and_the_toolbox_formats_are_scripts(tmp_path):
    conv = api.convert(chain="left", samples=5)
    for fmt in ("rtb-matlab", "rst-matlab"):
        target = tmp_path / f"my_{fmt.replace('-', '_')}.m"
        assert run("convert", "--chain", "left", "-f", fmt, "-o", target, "-q").exit_code == 0
        text = target.read_text(encoding="utf-8")
        assert not re.search(r"^\s*function\b", text, re.M), fmt  # a script: no name to match
        assert export.render(conv, fmt, name="other") == export.render(conv, fmt)


def test_the_library_refuses_a_bad_name():
    conv = api.convert(chain="left", samples=5)
    with pytest.raises(DHError, match="'my-model' is not a MATLAB function name"):
        export.render(conv, "matlab", name="my-model")
    assert export.render(conv, "matlab", name="ok_name").startswith("function out = ok_name(q, varargin)")


def test_reserved_names_cover_every_function_the_file_calls():
    """Every identifier the file uses that it does not assign is a local function, a keyword,
    or one of matlab.CALLED: so a file named after any of them is refused."""
    conv = api.convert(chain="left", samples=5)
    text = export.render(conv, "matlab")
    code = "\n".join(re.sub(r"%.*", "", re.sub(r"'(?:[^']|'')*'", "''", line)) for line in text.split("\n"))
    used = set(re.findall(r"\b[A-Za-z]\w*\b", code))
    assigned = set(re.findall(r"^\s*(\w+)\s*(?:\([^=]*\))?\s*=(?!=)", code, re.M))
    assigned |= set(re.findall(r"\bfor\s+(\w+)\s*=", code))
    assigned |= set(re.findall(r"^\s*out\.(\w+)\s*=", code, re.M))  # the poses' struct fields
    for group in re.findall(r"\[([\w ,]+)\]\s*=", code):
        assigned |= {x.strip() for x in group.split(",")}
    for out, _, params in re.findall(r"^function\s+(?:(\[?[\w, ]*\]?)\s*=\s*)?(\w+)\((.*)\)", code, re.M):
        assigned |= {x.strip(" []") for x in f"{out},{params}".split(",") if x.strip(" []")}
    rest = used - assigned - matlab.LOCAL_FUNCTIONS - matlab.MATLAB_KEYWORDS - {matlab.function_name(conv)}
    assert rest <= matlab.CALLED, rest - matlab.CALLED
    assert {"pose", "rne", "model", "rows"} <= matlab.LOCAL_FUNCTIONS


@needs_octave
def test_batch_names_the_function_after_the_file_it_writes(tmp_path):
    inputs = tmp_path / "in"
    inputs.mkdir()
    (inputs / "ur5.urdf").write_text(THREE_LINK.read_text())
    (inputs / "3-link.urdf").write_text(THREE_LINK.read_text())
    out = tmp_path / "out"
    out.mkdir()
    result = run("convert", inputs, "--out-dir", out, "-f", "matlab", "-q")
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in out.iterdir()) == ["ur5.m", "x_3_link.m"]
    assert first_line(out / "ur5.m") == "function out = ur5(q, varargin)"
    assert first_line(out / "x_3_link.m") == "function out = x_3_link(q, varargin)"
    conv = api.convert(THREE_LINK, samples=5)
    q, expected = urdf_poses(conv)
    for function in ("ur5", "x_3_link"):
        np.testing.assert_allclose(octave_poses(out, function, q), expected, rtol=0, atol=1e-9)


@pytest.mark.parametrize(
    "given, written",
    [("ur5.m", "ur5.m"), ("3-link.m", "x_3_link.m"), ("pose.m", "pose_fkine.m"), ("end.m", "x_end.m")],
)
def test_batch_file_names_can_name_the_function(given, written):
    assert matlab.file_name(given) == written
    assert matlab.name_problem(written[: -len(".m")]) is None

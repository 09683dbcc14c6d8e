"""Issue 13 items 4, 8, 10, 11, 13, 15, 18, the dependency ranges and the docs that stay true."""

from __future__ import annotations

import dataclasses
import importlib.metadata
import importlib.util
import io
import json
import re
import subprocess
import sys

import numpy as np
import pytest
from paths import FIXTURES, REPO
from scipy.spatial.transform import Rotation

from baxter_dh_cli.analysis import compare, plot, trajectory

THREE_LINK = str(FIXTURES / "three_link.urdf")
CLI = [sys.executable, "-m", "baxter_dh_cli"]


def cli(*args, cwd=None, timeout=300):
    r = subprocess.run([*CLI, *map(str, args)], capture_output=True, text=True, timeout=timeout, cwd=cwd)
    return r.returncode, r.stdout, r.stderr


def _load(path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# --- 4: orientation errors near pitch ±90° ------------------------------------------------------


@pytest.fixture(scope="module")
def left():
    return compare.setup(chain="left")


def test_angle_differences_do_not_jump_at_the_singularity(left):
    """Baxter's zero pose has the gripper at pitch 90° in the arm mount: the paper's table is
    2e-8 mrad from the URDF there, and formula (5) said 463.6 mrad in roll and yaw."""
    q = np.zeros((1, len(left.chain.variables)))
    result = compare.run(left, "paper", q=q, configurations_info={"kind": "file", "path": "zero"})
    pitch = np.arcsin(-result.reference_poses[0, 2, 0])  # R = Rz Ry Rx: R[2, 0] = -sin(pitch)
    assert abs(abs(pitch) - np.pi / 2) < 1e-6  # the case: at the singularity
    angle = float(result.rotation.max())  # the rotation between both poses, convention-free
    assert angle < 1e-9
    assert np.all(np.abs(result.delta[:, 3:]) <= 2 * angle + 1e-15), result.delta[:, 3:]
    assert result.near_singular == 1 and result.document()["near_singular"] == 1


def test_away_from_the_singularity_formula_5_is_unchanged(left):
    q = trajectory.random(left.chain, 200, 4)
    result = compare.run(left, "paper", q=q, configurations_info={"kind": "random", "seed": 4})
    ypr_m = Rotation.from_matrix(result.model_poses[:, :3, :3]).as_euler("ZYX")
    ypr_r = Rotation.from_matrix(result.reference_poses[:, :3, :3]).as_euler("ZYX")
    far = np.abs(np.abs(ypr_r[:, 1]) - np.pi / 2) > np.radians(1.0)
    far &= np.abs(np.abs(ypr_m[:, 1]) - np.pi / 2) > np.radians(1.0)
    assert far.sum() > 150
    expected = np.angle(np.exp(1j * (ypr_m - ypr_r)))[:, ::-1]  # wrapped, as roll pitch yaw
    np.testing.assert_allclose(result.delta[far, 3:], expected[far], atol=1e-12)


def test_compare_says_where_poses_are_near_the_singularity(tmp_path):
    csv_path = tmp_path / "zero.csv"
    names = ["left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2"]
    csv_path.write_text(",".join(names) + "\n" + ",".join("0" for _ in names) + "\n")
    code, _, err = cli("compare", "--dh", "paper", "-t", csv_path)
    assert code == 0, err
    assert "1 of 1 poses are within 1° of pitch ±90°" in err
    row = next(line for line in err.splitlines() if "max |Δ|" in line)
    roll, yaw = (float(v) for v in row.split("│")[5:8:2])
    assert roll < 1e-6 and yaw < 1e-6, row  # mrad


# --- 8: whole lines outside a terminal ----------------------------------------------------------

LONG = "a_tip_link_named_at_length_" + "x" * 120


def _long_urdf(folder):
    path = folder / ("a_description_with_a_long_name_" + "y" * 60 + ".urdf")
    path.write_text(
        f"""<robot name="long">
  <link name="base"/><link name="{LONG}"/>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="{LONG}"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"""
    )
    return path


def test_chains_prints_whole_lines_into_a_pipe(tmp_path):
    code, out, err = cli("chains", _long_urdf(tmp_path))
    assert code == 0, err
    assert any(LONG in line and "base" in line for line in out.splitlines()), out
    assert "…" not in out


def test_batch_table_and_check_diff_print_whole_lines(tmp_path):
    src = _long_urdf(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    code, _, err = cli("convert", src, "--out-dir", out, "-n", "5")
    assert code == 0, err
    row = next(line for line in err.splitlines() if " ok " in line)
    assert str(src) in row and LONG in row and "…" not in err, err
    (written,) = out.glob("*.json")
    doc = json.loads(written.read_text())
    doc["tip_link"] = LONG + "_moved"
    written.write_text(json.dumps(doc, indent=2) + "\n")
    code, _, err = cli("convert", src, "--out-dir", out, "-n", "5", "--check")
    assert code == 1, err
    assert any(line.startswith("-") and f'"tip_link": "{LONG}_moved"' in line for line in err.splitlines()), (
        err
    )


# --- 10: merged links in one line ---------------------------------------------------------------


def test_links_merged_for_dynamics_are_one_line_unless_verbose():
    code, _, err = cli("convert", "-n", "5", "-f", "json")
    assert code == 0, err
    assert "is not on the chain" not in err
    (summary,) = [line for line in err.splitlines() if "off the chain" in line]
    count = int(re.search(r"dynamics: (\d+) moving joints off the chain", summary).group(1))
    code, _, err = cli("convert", "-n", "5", "-f", "json", "--verbose")
    listed = [line for line in err.splitlines() if "is not on the chain" in line]
    assert code == 0 and len(listed) == count == 2, err  # Baxter's two finger joints


# --- 11: verification failures say why and what to do ------------------------------------------


def test_a_failed_verification_names_the_nearly_parallel_pair(tmp_path):
    src = tmp_path / "parallel.urdf"
    src.write_text(
        """<robot name="par">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="l1"/><child link="l2"/><origin xyz="0.3 0.02 0.05" rpy="0.00001 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="l2"/><child link="tip"/><origin xyz="0.2 0 0" rpy="1.2 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"""
    )
    code, _, err = cli("convert", src, "--exact", "-q", "-f", "json", "--tolerance", "1e-20")
    assert code == 3, err
    line = err.strip()
    assert "joints 'shoulder' and 'elbow' are nearly parallel (0.01 mrad apart)" in line  # rpy 1e-5 rad
    assert re.search(r"position max [0-9.e+-]+ mm \(tolerance 1e-17 mm\)", line), line
    assert re.search(r"orientation max [0-9.e+-]+ mrad \(tolerance 1e-17 mrad\)", line), line
    assert "--tolerance" in line and "--force" in line


# --- 13: -f table once; plot's pose option -------------------------------------------------------


def test_table_format_is_printed_once():
    code, out, err = cli("convert", THREE_LINK, "-n", "5", "-f", "table")
    assert code == 0, err
    assert out.count("(standard DH)") == 1 and "(standard DH)" not in err


@pytest.mark.parametrize("option", ["--pose", "--q"])
def test_plot_pose_option_and_its_old_name(tmp_path, option):
    figure = tmp_path / "pose.png"
    code, _, err = cli("plot", option, "untuck", "-o", figure, "-q")
    assert code == 0 and err == "", err
    assert figure.read_bytes().startswith(b"\x89PNG")


def test_plot_dash_q_with_a_pose_name_says_what_was_meant(tmp_path):
    code, _, err = cli("plot", "-q", "untuck", "-o", tmp_path / "pose.png", cwd=tmp_path)
    assert code == 2
    assert "--pose untuck" in err and "-q is --quiet" in err


# --- 15: suggestions and a full disk ---------------------------------------------------------


def test_compare_with_a_misspelt_trajectory_names_the_built_ins(tmp_path):
    code, _, err = cli("compare", "--dh", "paper", "-t", "tuck", cwd=tmp_path)
    assert code == 1
    assert "--trajectory tuck: no such file" in err and "random, tuck-untuck" in err


def test_output_on_a_full_disk():
    code, _, err = cli("convert", THREE_LINK, "-n", "5", "-q", "-f", "json", "-o", "/dev/full")
    assert code == 1 and err.strip() == "error: /dev/full: cannot write: no space left on device", err


# --- 18: the Octave tests skip without Octave, except where it is required ---------------------


def test_octave_tests_skip_without_octave_and_fail_where_required(monkeypatch, tmp_path):
    import octave

    monkeypatch.setenv("PATH", str(tmp_path))  # a PATH without Octave
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.delenv("BAXTER_DH_REQUIRE_OCTAVE", raising=False)
    with pytest.raises(pytest.skip.Exception, match="apt-get install -y octave"):
        octave.executable()
    for name, value in (("CI", "true"), ("BAXTER_DH_REQUIRE_OCTAVE", "1")):
        with monkeypatch.context() as m:
            m.setenv(name, value)
            with pytest.raises(pytest.fail.Exception, match="install octave-cli"):
                octave.executable()


def test_ci_run_requires_octave():
    text = (REPO / ".ci" / "run").read_text()
    assert "export BAXTER_DH_REQUIRE_OCTAVE=1" in text
    assert text.index("BAXTER_DH_REQUIRE_OCTAVE") < text.index("python -m pytest")


# --- 1: the dependency ranges are the ones the tests run -----------------------------------------


def test_dependency_ranges_hold_what_the_tests_run():
    from packaging.requirements import Requirement

    text = (REPO / "pyproject.toml").read_text()  # its two lists, read as written (no tomllib in 3.10)
    requirements = []
    for key in ("dependencies", "test"):
        body = re.search(rf"^{key} = \[(.*?)^\]", text, re.S | re.M).group(1)
        requirements += re.findall(r'"([^"]+)"', body)
    assert len(requirements) > 10
    for line in requirements:
        req = Requirement(line)
        if req.marker is not None and not req.marker.evaluate():
            continue  # not for this Python (tomli: only before 3.11, where tomllib is missing)
        assert any(s.operator in ("<", "<=", "~=", "==") for s in req.specifier), f"{line}: no upper bound"
        installed = importlib.metadata.version(req.name)
        assert req.specifier.contains(installed, prereleases=True), f"{req.name} {installed} not in {line}"


# --- docs that stay true -------------------------------------------------------------------------


def test_quoted_outputs_are_current():
    """Every block between make_docs markers is what the tool prints today."""
    import octave

    octave.executable()  # docs/matlab.md quotes Octave: a skip (or a failure in CI) without it
    make_docs = _load(REPO / "docs" / "make_docs.py")
    stale = [path.name for path in make_docs.stale(make_docs.render_all())]  # float noise aside
    assert not stale, f"{stale}: quoted output is stale; run python docs/make_docs.py"


def test_pages_with_worked_examples_quote_through_make_docs():
    for page in ("rtb-python.md", "matlab.md"):
        text = (REPO / "docs" / page).read_text()
        assert "(python docs/make_docs.py) -->" in text, page
        assert "1241464c" not in text and "4.97e-13" not in text


def test_install_instructions_are_true():
    ci = (REPO / "docs" / "ci.md").read_text()
    assert "pip install baxter-dh-cli" not in ci  # not published
    dynamics = (REPO / "docs" / "dynamics.md").read_text()
    sentence = dynamics[dynamics.index("python docs/dynamics_table.py") :][:200]
    assert "pinocchio" in sentence and "pip install pin" in sentence


def test_trajectory_figures_do_not_move_with_rounding(left, tmp_path):
    """A figure of deviations at the rounding level is the same image whatever the rounding:
    make_figures.py regenerates docs/figures byte for byte after any refactor."""
    q = trajectory.tuck_untuck(left.chain.variables, left.side, 10)
    result = compare.run(left, "paper", q=q, configurations_info={"kind": "tuck-untuck", "steps": 10})
    noise = Rotation.from_rotvec(np.tile([3e-13, -2e-13, 1e-13], (len(q), 1))).as_matrix()
    nudged = result.model_poses.copy()
    nudged[:, :3, :3] = nudged[:, :3, :3] @ noise
    other = dataclasses.replace(result, model_poses=nudged)
    images = []
    for i, r in enumerate((result, other)):
        path = tmp_path / f"t{i}.png"
        plot.trajectory(r, path)
        images.append(path.read_bytes())
    assert images[0] == images[1]
    assert io.BytesIO(images[0]).read(4) == b"\x89PNG"

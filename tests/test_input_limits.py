"""Input limits that hold for any description (issue 12 items 4, 9, 11).

- the xacro time limit stops an expression stuck in one C call;
- a number that overflows anywhere in the pipeline is an input error naming the element, and
  no numpy warning reaches stderr;
- inverted joint limits are refused with the joint named.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

XACRO_NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'

# One C call: python.sum over ranges runs ~10^10 additions inside the interpreter's C code,
# where no signal handler runs until it returns (minutes to hours).
ONE_C_CALL = "${python.sum(python.map(python.sum,[python.range(10**7)]*1000))}"

# The CLI with the xacro time limit set to 2 s (load.XACRO_TIME_LIMIT, as tests set limits).
_WITH_SHORT_LIMIT = (
    "from baxter_dh_cli import cli; from baxter_dh_cli.source import load; "
    "load.XACRO_TIME_LIMIT = 2.0; cli.main()"
)


def one_line_error(stderr: str) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith("error: "), stderr
    assert "Traceback" not in stderr and "internal error" not in stderr, stderr
    return lines[0]


def test_time_limit_holds_inside_one_c_call(tmp_path):
    source = tmp_path / "slow.urdf.xacro"
    source.write_text(f'<robot name="r" {XACRO_NS}><link name="a"/><gazebo>{ONE_C_CALL}</gazebo></robot>\n')
    out = tmp_path / "out.json"
    # The timeout is a hang guard (far above the limit), not a speed assertion: before the fix
    # the expression ran on past it.
    r = subprocess.run(
        [sys.executable, "-c", _WITH_SHORT_LIMIT, "convert", str(source), "-o", str(out), "-q"],
        capture_output=True,
        text=True,
        timeout=90,
        check=False,
    )
    assert r.returncode == 1, r.stderr
    line = one_line_error(r.stderr)
    assert str(source) in line and "took longer than 2 s" in line, line
    assert not out.exists()


def test_expansion_still_converts_and_keeps_warnings(tmp_path):
    # The child process hands back the URDF and xacro's notes: the sandbox's optenv default.
    source = tmp_path / "arm.urdf.xacro"
    source.write_text(
        textwrap.dedent(
            f"""\
            <robot name="r" {XACRO_NS}>
              <xacro:property name="len" value="$(optenv ARM_LENGTH 0.5)"/>
              <link name="a"/><link name="b"/>
              <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
                <origin xyz="0 0 ${{len}}"/><axis xyz="0 0 1"/>
                <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
            </robot>
            """
        )
    )
    from baxter_dh_cli.source import load

    src = load.load(source)
    assert 'xyz="0 0 0.5"' in src.urdf
    assert any("ARM_LENGTH" in w for w in src.warnings)


# --- numbers that overflow -------------------------------------------------------------------


def arm(
    inertia="0.01",
    mass="1",
    com="0.1 0 0",
    mult2="1",
    off2="0",
    mult3="1",
    off3="0",
    limit3='lower="-1" upper="1"',
    extra="",
):
    """Three revolute joints a -> d; j2 mimics j1 and j3 mimics j2 where the multipliers say so."""
    inertial = (
        f'<inertial><mass value="{mass}"/><origin xyz="{com}"/>'
        f'<inertia ixx="{inertia}" ixy="0" ixz="0" iyy="{inertia}" iyz="0" izz="{inertia}"/></inertial>'
    )
    lim = 'effort="1" velocity="1"'
    return f"""<robot name="r">
  <link name="a"/>
  <link name="b">{inertial}</link>
  <link name="c">{inertial}</link>
  <link name="d"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" {lim}/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.3 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" {lim}/>
    {"" if mult2 is None else f'<mimic joint="j1" multiplier="{mult2}" offset="{off2}"/>'}</joint>
  <joint name="j3" type="revolute"><parent link="c"/><child link="d"/><origin xyz="0.3 0 0"/>
    <axis xyz="0 0 1"/><limit {limit3} {lim}/>
    {"" if mult3 is None else f'<mimic joint="j2" multiplier="{mult3}" offset="{off3}"/>'}</joint>
  {extra}
</robot>
"""


def convert_process(tmp_path, text: str, *options: str):
    """The CLI in its own process: Python's warnings reach its real stderr (pytest would catch
    them in-process)."""
    source = tmp_path / "arm.urdf"
    source.write_text(text)
    out = tmp_path / "out.json"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "baxter_dh_cli",
            "convert",
            str(source),
            "-o",
            str(out),
            "-q",
            "-n",
            "20",
            *options,
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    return r, out


OVERFLOWS = {
    "inertia": (dict(inertia="1e308"), ['<link name="b">', '<inertia ixx="1e308">', "out of range"]),
    "mass": (dict(mass="1e308"), ['<link name="b">', '<mass value="1e308">', "out of range"]),
    "centre of mass": (
        dict(com="1e308 0 0"),
        ['<link name="b">', '<origin xyz="1e308 0 0">', "out of range"],
    ),
    "mimic multiplier": (dict(mult3="1e300"), ['<joint name="j3">', 'multiplier="1e300"', "out of range"]),
    "mimic offset": (dict(mult3="1", off3="1e300"), ['<joint name="j3">', 'offset="1e300"', "out of range"]),
    "joint limits": (
        dict(limit3='lower="-1" upper="inf"'),
        ['<joint name="j3">', '<limit upper="inf">', "finite"],
    ),
    # Each multiplier in range, their product along mimic-of-mimic not.
    "product of multipliers": (
        dict(mult2="1e5", mult3="1e5"),
        ["joint 'j3' follows 'j1'", "multiplier 1e+10", "j3 -> j2 -> j1", "overflow"],
    ),
}


@pytest.mark.parametrize("case", list(OVERFLOWS))
@pytest.mark.parametrize("options", [(), ("--verify-dynamics",)])
def test_overflowing_numbers_are_input_errors_naming_the_element(tmp_path, case, options):
    changes, fragments = OVERFLOWS[case]
    r, out = convert_process(tmp_path, arm(**{"mult2": None, "mult3": None, **changes}), *options)
    assert r.returncode == 1, (r.returncode, r.stderr)
    line = one_line_error(r.stderr)  # and no RuntimeWarning line from numpy
    assert "arm.urdf" in line
    for fragment in fragments:
        assert fragment in line, (fragment, line)
    assert not out.exists()


def test_a_coupling_off_the_chain_that_overflows_the_merge_is_an_error(tmp_path):
    # f2 follows f1 (both off the chain, hanging from b) with a value beyond any robot's: the
    # links below f2 are merged into body 1 at that value, which would overflow.
    extra = """
  <link name="f1"/>
  <link name="f2"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="s1" type="prismatic"><parent link="b"/><child link="f1"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/>
    <mimic joint="j1" multiplier="1e6" offset="1e6"/></joint>
  <joint name="s2" type="prismatic"><parent link="f1"/><child link="f2"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/>
    <mimic joint="s1" multiplier="1e6" offset="1"/></joint>
"""
    r, out = convert_process(tmp_path, arm(mult2=None, mult3=None, extra=extra), "--tip", "d")
    assert r.returncode == 1, r.stderr
    line = one_line_error(r.stderr)
    assert "joint 's2' (off the chain) follows 'j1'" in line and "overflows" in line, line
    assert not out.exists()


def test_numbers_in_range_still_convert_without_warnings(tmp_path):
    r, out = convert_process(tmp_path, arm(mult2=None, mult3="-0.5", off3="0.2"), "--verify-dynamics")
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert "NaN" not in out.read_text()


# --- joint limits ----------------------------------------------------------------------------


def _line_of_j3(text: str) -> int:
    return text.splitlines().index(next(x for x in text.splitlines() if '<joint name="j3"' in x)) + 1


UNLIMITED = {
    # Bullet's "no limit" (pybullet_data's cube_no_rotation.urdf)
    "lower above upper": ('lower="1" upper="-1"', 'lower is above upper, Bullet\'s "no limit"'),
    # Gazebo's "unlimited" (a drone's rotor joints)
    "±1e16": ('lower="-1e16" upper="1e16"', 'a bound of 1e+06 or more, as Gazebo writes "unlimited"'),
    "one side 1e308": ('lower="0" upper="1e308"', "a bound of 1e+06 or more"),
    "exactly 1e6": ('lower="-1e6" upper="0"', "a bound of 1e+06 or more"),
}


@pytest.mark.parametrize("case", list(UNLIMITED))
def test_limits_that_bound_nothing_are_read_as_unlimited_naming_the_joint(tmp_path, case):
    """A limit is a bound, not a length (issue 18): the chain converts, the joint without qlim
    as a continuous joint is, and a notice (even with -q) names the file, line and joint."""
    limit, reason = UNLIMITED[case]
    text = arm(mult2=None, mult3=None, limit3=limit)
    r, out = convert_process(tmp_path, text)
    assert r.returncode == 0, r.stderr
    (line,) = r.stderr.splitlines()  # no numpy RuntimeWarning either
    assert line.startswith(
        f'warning: {tmp_path / "arm.urdf"}:{_line_of_j3(text)}: <joint name="j3">: <limit '
    ), line
    assert reason in line and line.endswith(": read as unlimited"), line
    doc = json.loads(out.read_text())
    assert [j["qlim"] for j in doc["joints"]] == [[-1, 1], [-1, 1], None]
    assert doc["verification"]["passed"]


def test_999999_is_still_a_limit(tmp_path):
    """rtb-data's mobile bases write ±999999: below 1e6, a limit as written."""
    r, out = convert_process(tmp_path, arm(mult2=None, mult3=None, limit3='lower="-999999" upper="999999"'))
    assert r.returncode == 0 and r.stderr == "", r.stderr
    assert json.loads(out.read_text())["joints"][2]["qlim"] == [-999999, 999999]


def test_an_unlimited_joint_is_exported_as_a_continuous_one(tmp_path):
    """Every format writes the unlimited joint as it writes a continuous joint (the same text
    but for the provenance: the file's name and sha256)."""
    from baxter_dh_cli import api, export

    unlimited = arm(mult2=None, mult3=None, limit3='lower="1" upper="-1"')
    continuous = unlimited.replace('<joint name="j3" type="revolute">', '<joint name="j3" type="continuous">')
    convs = []
    for text in (unlimited, continuous):
        source = tmp_path / "arm.urdf"
        source.write_text(text)
        convs.append(api.convert(source, samples=20))
    assert convs[0].model.rows == convs[1].model.rows
    for fmt in export.FORMATS:
        texts = [export.render(c, fmt) for c in convs]
        kept = [[x for x in t.splitlines() if "sha256" not in x] for t in texts]
        assert kept[0] == kept[1], fmt


def test_equal_limits_lock_the_joint_and_convert(tmp_path):
    r, out = convert_process(tmp_path, arm(mult2=None, mult3=None, limit3='lower="0.5" upper="0.5"'))
    assert r.returncode == 0, r.stderr
    import json

    assert json.loads(out.read_text())["joints"][2]["qlim"] == [0.5, 0.5]


def test_ctrl_c_during_an_expansion_leaves_no_process_behind(tmp_path):
    """The expansion's child process is killed and reaped on Ctrl-C, not left running."""
    import os
    import signal
    import time

    source = tmp_path / "slow.urdf.xacro"
    source.write_text(f'<robot name="r" {XACRO_NS}><link name="a"/><gazebo>{ONE_C_CALL}</gazebo></robot>\n')
    p = subprocess.Popen(
        [sys.executable, "-m", "baxter_dh_cli", "convert", str(source), "-o", str(tmp_path / "o.json"), "-q"],
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a terminal's foreground job
        # Ctrl-C as a terminal gives it (a shell's background job would have it ignored).
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        children, deadline = [], time.monotonic() + 60  # (a hang guard, not a speed assertion)
        while not children and time.monotonic() < deadline and p.poll() is None:
            with open(f"/proc/{p.pid}/task/{p.pid}/children") as f:
                children = f.read().split()
            time.sleep(0.05)
        assert children, "the expansion's child process never started"
        # What Ctrl-C does: SIGINT to the whole foreground group, again until it acts, as a user
        # would press it again. During yourdfpy's import (which overlaps the expansion) it is
        # held until the import ends (interrupts.deferred: inside manifold3d's initialisation
        # it aborted the process, SIGABRT, with a nanobind error instead of exit 130).
        while p.poll() is None and time.monotonic() < deadline + 60:
            os.killpg(p.pid, signal.SIGINT)
            try:
                p.wait(timeout=0.5)
            except subprocess.TimeoutExpired:
                pass
        _, stderr = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    assert p.returncode == 130, stderr
    assert "Traceback" not in stderr
    child = int(children[0])
    assert not os.path.exists(f"/proc/{child}"), "the expansion's child is still there"

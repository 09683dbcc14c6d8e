"""Batch mode as a new user meets it (issue 13, items 2, 7, 9 and 16).

--check compares what a description means, not its bytes; --out-dir creates its folder (so
docs/ci.md's commands work as written); a skipped file or output says why in the log;
`chains` lists the arms that end where a hand branches into fingers, and --all-chains
converts them and a known robot's named chains, skipping only an output a format cannot write.
"""

from __future__ import annotations

import json
import re
import shlex
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from paths import FIXTURES, REPO
from test_cli import run
from test_real_robots import PYBULLET, RTB, RTB_PACKAGES

from baxter_dh_cli.analysis import drift
from baxter_dh_cli.source import load

THREE_LINK = FIXTURES / "three_link.urdf"
TWO_ARMS = FIXTURES / "two_arms.urdf"
PARTS = FIXTURES / "ws" / "src" / "demo_parts" / "urdf" / "parts.xacro"
FORMATS = ("json", "csv", "markdown", "latex", "rtb-matlab", "rst-matlab", "matlab", "rtb-python")


def with_formats(*args):
    return [*args, *(a for f in FORMATS for a in ("-f", f))]


@pytest.fixture
def baxter(tmp_path):
    """The bundled Baxter as a plain URDF (it has masses, inertias and limits) and its models."""
    urdf = tmp_path / "baxter.urdf"
    urdf.write_text(load.load().urdf)
    models = tmp_path / "models"
    models.mkdir()
    r = run(*with_formats("convert", str(urdf), "--out-dir", str(models), "-q"))
    assert r.exit_code == 0, r.stderr
    assert len(list(models.iterdir())) == len(FORMATS)
    return urdf, models


def replace_in(text: str, element: str, old: str, new: str) -> str:
    """``text`` with the first ``old`` after ``element`` (e.g. '<joint name="left_s0"') replaced."""
    at = text.index(old, text.index(element))
    return text[:at] + new + text[at + len(old) :]


def check(urdf, models, tmp_path):
    report = tmp_path / "check.json"
    r = run(*with_formats("convert", str(urdf), "--out-dir", str(models), "--check", "--report", str(report)))
    return r, json.loads(report.read_text())["records"][0]


# --- item 2: --check compares meaning -----------------------------------------------------------


def test_check_passes_when_only_the_sources_bytes_change(baxter, tmp_path):
    urdf, models = baxter
    urdf.write_text(urdf.read_text() + "\n<!-- reviewed -->\n")  # a new sha256, the same robot
    r, record = check(urdf, models, tmp_path)
    assert r.exit_code == 0, r.stderr
    assert record["status"] == "unchanged"
    # Reported, not failed: every output that records the source names what changed there
    # (CSV has no header, Markdown records none).
    with_header = {p.name for p in models.iterdir() if p.suffix not in (".csv", ".md")}
    assert set(record["provenance_changed"]) == with_header
    assert "source.sha256" in record["provenance_changed"]["baxter_left.json"]
    assert all("sha256" in keys for name, keys in record["provenance_changed"].items() if name.endswith(".m"))
    assert "provenance changed" in r.stderr and "not a difference" in r.stderr


def test_check_passes_when_a_number_moves_far_below_the_tolerance(baxter, tmp_path):
    urdf, models = baxter
    text = urdf.read_text()
    left_s0 = '<joint name="left_s0"'
    urdf.write_text(
        replace_in(text, left_s0, 'xyz="0.055695 0 0.011038"', 'xyz="0.0556950000001 0 0.011038"')
    )
    r, record = check(urdf, models, tmp_path)
    assert r.exit_code == 0, r.stderr
    assert record["status"] == "unchanged"


@pytest.mark.parametrize(
    ("joint", "old", "new", "what"),
    [
        ("left_s0", 'xyz="0.055695 0 0.011038"', 'xyz="0.056695 0 0.011038"', "the table (a 1 mm origin)"),
        ("left_s1", 'lower="-2.147"', 'lower="-2.1"', "a joint limit"),
    ],
)
def test_check_fails_when_the_model_changes(baxter, tmp_path, joint, old, new, what):
    urdf, models = baxter
    urdf.write_text(replace_in(urdf.read_text(), f'<joint name="{joint}"', old, new))
    r, record = check(urdf, models, tmp_path)
    assert r.exit_code == 1, what
    assert record["status"] == "differs" and "(committed)" in r.stderr
    # The diff shows the model's lines; the source's new sha256 is provenance, not in it.
    assert "sha256" not in r.stderr.split("(committed)", 1)[1].split("provenance changed")[0]


def test_check_fails_when_a_mass_changes(baxter, tmp_path):
    urdf, models = baxter
    text = urdf.read_text()
    link = text.index('<link name="left_upper_elbow"')
    mass = re.compile(r'<mass value="([^"]+)"').search(text, link)
    urdf.write_text(text[: mass.start(1)] + str(float(mass.group(1)) + 0.5) + text[mass.end(1) :])
    r, record = check(urdf, models, tmp_path)
    assert r.exit_code == 1 and record["status"] == "differs"
    assert '"m"' in r.stderr  # the JSON diff shows the mass, and not the source's new sha256
    assert "sha256" not in r.stderr.split("(committed)", 1)[1].split("provenance changed")[0]


def test_check_reports_a_new_generator_version_but_does_not_fail(baxter, tmp_path):
    urdf, models = baxter
    from baxter_dh_cli import __version__

    for p in models.iterdir():
        p.write_text(p.read_text().replace(f"baxter-dh {__version__}", "baxter-dh 0.0.1"))
    r, record = check(urdf, models, tmp_path)
    assert r.exit_code == 0, r.stderr
    assert all("generator" in keys for keys in record["provenance_changed"].values())
    assert len(record["provenance_changed"]) == len(FORMATS) - 2  # CSV, Markdown: no generator line


def test_the_command_recorded_leaves_out_run_only_options(tmp_path):
    """A --check run records the command a writing run would: no false provenance change."""
    models = tmp_path / "models"
    models.mkdir()
    base = ["convert", str(THREE_LINK), "--out-dir", str(models), "-f", "rtb-matlab"]
    assert run(*base, "--report", str(tmp_path / "r.json"), "-j", "2", "-q").exit_code == 0
    report = tmp_path / "check.json"
    r = run(*base, "--check", "--report", str(report))
    assert r.exit_code == 0, r.stderr
    assert json.loads(report.read_text())["records"][0]["provenance_changed"] == {}


def test_text_formats_compare_numbers_within_the_tolerance_and_words_exactly():
    from baxter_dh_cli import api, export

    # The header block as the exporter writes it: its sha256 and command are provenance.
    conv = api.convert(str(THREE_LINK), samples=5)
    old = export.render(conv, "rtb-matlab", command="baxter-dh convert a.urdf")
    same = old.replace(conv.source.sha256, "4567" * 16).replace("a.urdf", "b.urdf")
    found = drift.compare(old, same, 1e-9, "rtb-matlab")
    assert not found.differs and found.provenance == ["sha256", "command"]
    # A lone line that starts like a header line is no header block: compared (issue 18.2).
    lone = "% sha256: 0123\nL(1) = Link('revolute', 'd', 0.27035, 'a', 0.069, 'alpha', -pi/2);\n"
    assert drift.differs(lone, lone.replace("0123", "4567"), 1e-9, "rtb-matlab")
    line = "L(1) = Link('revolute', 'd', 0.27035, 'a', 0.069, 'alpha', -pi/2);\n"
    assert not drift.differs(line, line.replace("0.27035", "0.2703500000001"), 1e-9, "rtb-matlab")
    assert not drift.differs(line, line.replace("-pi/2", "-1.5707963267948966"), 1e-9, "rtb-matlab")
    assert drift.differs(line, line.replace("0.27035", "0.27036"), 1e-9, "rtb-matlab")
    assert drift.differs(line, line.replace("revolute", "prismatic"), 1e-9, "rtb-matlab")
    # Rounded displays: compared within the tolerance, not within their printed digits (18.2).
    md = "| 1 | joint1 | q1 | 0.059674514 | 0 | -143.130102° |\n"
    assert not drift.differs(md, md.replace("0.059674514", "0.0596745145"), 1e-9, "markdown")
    assert drift.differs(md, md.replace("0.059674514", "0.059674517"), 1e-9, "markdown")
    assert drift.differs(md, md.replace("143.130102°", "143.130103°"), 1e-9, "markdown")  # 1.7e-8 rad
    assert drift.differs(md, md.replace("joint1", "joint2"), 1e-9, "markdown")  # names are words


@settings(max_examples=300, deadline=None)
@given(
    st.floats(-1e4, 1e4, allow_nan=False),
    st.floats(-1e-6, 1e-6, allow_nan=False),
    st.sampled_from(["json", "csv", "rtb-matlab", "rtb-python"]),
)
def test_a_number_differs_exactly_when_it_moves_beyond_the_tolerance(x, delta, fmt):
    tol = 1e-9
    y = x + delta
    moved = abs(y - x)  # the move as the floats have it
    if abs(moved - tol) <= 1e-12 * max(1.0, abs(x)):
        return  # at the boundary itself float rounding decides; either answer is right
    if fmt == "json":
        old, new = (json.dumps({"joints": [{"d": v}], "generator": "baxter-dh"}) for v in (x, y))
    elif fmt == "csv":
        old, new = (f"joint,type,theta,d\nj1,revolute,0,{v!r}\n" for v in (x, y))
    else:
        old, new = (f"L(1) = Link('revolute', 'd', {v!r}, 'a', 0);" for v in (x, y))
    assert drift.differs(old, new, tol, fmt) == (moved > tol)


# --- item 7: --out-dir creates its folder; docs/ci.md works as written -------------------------


def ci_md_commands() -> list[str]:
    """The commands of docs/ci.md's first sh block, continuation lines joined."""
    text = (REPO / "docs" / "ci.md").read_text()
    block = text.split("```sh\n", 1)[1].split("```", 1)[0]
    joined = re.sub(r"\\\n\s*", " ", block)
    return [line.strip() for line in joined.splitlines() if line.strip().startswith("baxter-dh ")]


def test_ci_md_commands_work_as_written(tmp_path):
    description = tmp_path / "description"
    (description / "arms").mkdir(parents=True)
    shutil.copy(THREE_LINK, description / "three_link.urdf")
    shutil.copy(TWO_ARMS, description / "arms" / "two_arms.urdf")
    shutil.copy(PARTS, description / "parts.xacro")  # a macro file: skipped
    (tmp_path / "robot.urdf.xacro").write_text(THREE_LINK.read_text().replace("three_link", "robot"))
    commands = ci_md_commands()
    assert len(commands) == 2 and "--check" in commands[1]
    assert not (tmp_path / "models").exists()
    for command in commands:
        args = shlex.split(command)[1:]
        r = subprocess.run(
            [sys.executable, "-m", "baxter_dh_cli", *args],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=600,
            stdin=subprocess.DEVNULL,
        )
        assert r.returncode == 0, (command, r.stderr)
    names = {p.name for p in (tmp_path / "models").iterdir()}
    assert {"three_link_tool0.json", "robot_tool0.m", "two_arms_left_tool.json", "report.json"} <= names


def test_out_dir_creates_missing_parents(tmp_path):
    out = tmp_path / "a" / "b" / "models"
    r = run("convert", str(THREE_LINK), "--out-dir", str(out), "-q")
    assert r.exit_code == 0, r.stderr
    assert [p.name for p in out.iterdir()] == ["three_link.json"]
    (tmp_path / "file").write_text("")
    r = run("convert", str(THREE_LINK), "--out-dir", str(tmp_path / "file"))
    assert r.exit_code == 1 and "not a folder" in r.stderr


# --- item 9: a skipped file says why in the log ------------------------------------------------


def test_a_skipped_file_says_why_in_the_log(tmp_path):
    folder = tmp_path / "robots"
    folder.mkdir()
    shutil.copy(THREE_LINK, folder / "three_link.urdf")
    shutil.copy(PARTS, folder / "parts.xacro")
    (tmp_path / "out").mkdir()
    r = run("convert", str(folder), "--out-dir", str(tmp_path / "out"))
    assert r.exit_code == 0, r.stderr
    line = next(line for line in r.stderr.splitlines() if "parts.xacro: skipped:" in line)
    assert "macros only" in line and "no robot of its own" in line


# --- item 16: arms, named chains, outputs a format cannot write -------------------------------


def finger_parent(urdf_text: str) -> str:
    """The link the finger joints hang from, read from the URDF's XML (an independent reading)."""
    robot = ET.fromstring(urdf_text)
    parents = {j.find("parent").get("link") for j in robot.iter("joint") if "finger" in j.get("name")}
    parents &= {j.find("child").get("link") for j in robot.iter("joint")}
    moving = {
        j.find("parent").get("link")
        for j in robot.iter("joint")
        if j.get("type") in ("revolute", "prismatic")
    }
    (hand,) = parents & moving
    return hand


@pytest.mark.parametrize(
    ("path", "packages"),
    [
        (PYBULLET / "franka_panda" / "panda.urdf", ()),
        (RTB / "xacro" / "qut_frankie_description" / "robots" / "panda_arm_hand.urdf.xacro", RTB_PACKAGES),
    ],
    ids=["pybullet_data/franka_panda", "rtb-data/panda_arm_hand"],
)
def test_chains_lists_the_arm_that_ends_at_the_hand(path, packages):
    source = load.load(str(path), package_paths=packages)
    hand = finger_parent(source.urdf)
    assert hand == "panda_hand"
    args = ["chains", str(path), "-f", "json", *(a for p in packages for a in ("-p", p))]
    r = run(*args)
    assert r.exit_code == 0, r.stderr
    found = json.loads(r.stdout)
    assert all("finger" in c["tip"] for c in found["candidates"])  # the leaves are the fingers
    (arm,) = found["arms"]
    assert arm["base"] == "panda_link0" and arm["tip"] == hand
    assert arm["joints"] == [f"panda_joint{i}" for i in range(1, 8)]
    assert "panda_link8" in arm["also"]  # the flange: the same joints, another tool
    table = run(*(a for a in args if a not in ("-f", "json")))
    assert table.exit_code == 0 and "arms" in table.stdout and "panda_hand" in table.stdout


def test_all_chains_converts_the_arm(tmp_path):
    path = PYBULLET / "franka_panda" / "panda.urdf"
    out, report = tmp_path / "out", tmp_path / "report.json"
    out.mkdir()
    r = run("convert", str(path), "--out-dir", str(out), "--all-chains", "--report", str(report), "-q")
    records = {rec["tip_link"]: rec for rec in json.loads(report.read_text())["records"]}
    assert records["panda_hand"]["status"] == "ok", r.stderr
    arm = json.loads((out / records["panda_hand"]["outputs"]["json"]).read_text())
    single = tmp_path / "single.json"
    assert run("convert", str(path), "--tip", "panda_hand", "-o", str(single), "-q").exit_code == 0
    assert arm["joints"] == json.loads(single.read_text())["joints"]


def test_chains_lists_baxters_arms_and_named_chains():
    r = run("chains", "-f", "json")
    assert r.exit_code == 0, r.stderr
    found = json.loads(r.stdout)
    assert {c["tip"] for c in found["arms"]} == {"left_gripper_base", "right_gripper_base"}
    assert [c["name"] for c in found["named"]] == ["left", "right", "head"]
    left = next(c for c in found["arms"] if c["tip"] == "left_gripper_base")
    assert "left_gripper" in left["also"] and "left_hand" in left["also"]


def test_all_chains_covers_baxters_named_chains(tmp_path):
    out, report = tmp_path / "out", tmp_path / "report.json"
    out.mkdir()
    run(
        "convert",
        str(load.BUNDLED_BAXTER),
        "--out-dir",
        str(out),
        "--all-chains",
        "--report",
        str(report),
        "-q",
    )
    records = {rec["chain"]: rec for rec in json.loads(report.read_text())["records"]}
    for name in ("left", "right", "head"):
        assert records[name]["status"] == "ok", records[name]
        assert records[name]["outputs"] == {"json": f"baxter_{name}.json"}
        single = tmp_path / f"{name}.json"
        assert (
            run("convert", str(load.BUNDLED_BAXTER), "--chain", name, "-o", str(single), "-q").exit_code == 0
        )
        batch_doc, single_doc = (
            json.loads((out / f"baxter_{name}.json").read_text()),
            json.loads(single.read_text()),
        )
        assert batch_doc == single_doc


MIMIC = """<robot name="pinch">
  <link name="base"/><link name="upper"/><link name="lower"/>
  <joint name="drive" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="follow" type="revolute"><parent link="upper"/><child link="lower"/>
    <origin xyz="0.2 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/>
    <mimic joint="drive" multiplier="2" offset="0.1"/></joint>
</robot>
"""


def test_a_format_that_cannot_express_a_chain_skips_that_output_only(tmp_path):
    urdf = tmp_path / "pinch.urdf"
    urdf.write_text(MIMIC)
    out, report = tmp_path / "out", tmp_path / "report.json"
    out.mkdir()
    args = ["convert", str(urdf), "--out-dir", str(out), "--all-chains", "--report", str(report)]
    r = run(*args, "-f", "json", "-f", "rtb-python", "-f", "matlab")
    assert r.exit_code == 0, r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["pinch_lower.json", "pinch_lower.m"]
    (record,) = json.loads(report.read_text())["records"]
    assert record["status"] == "ok" and set(record["skipped_outputs"]) == {"rtb-python"}
    assert "mimic" in record["skipped_outputs"]["rtb-python"]
    assert any("no rtb-python output" in line and "mimic" in line for line in r.stderr.splitlines())
    doc = json.loads((out / "pinch_lower.json").read_text())
    assert doc["joints"][1]["mimic"] == {"joint": "drive", "multiplier": 2.0, "offset": 0.1}
    # Only a format that cannot write it: the chain is skipped, with the reason, not failed.
    r = run(*args, "-f", "rtb-python", "--check")
    assert r.exit_code == 0, r.stderr
    assert json.loads(report.read_text())["records"][0]["status"] == "skipped"
    assert any("skipped" in line and "mimic" in line for line in r.stderr.splitlines())


def test_usage_md_documents_the_chains_rule():
    text = (REPO / "docs" / "usage.md").read_text()
    assert "arms" in text and "branches" in text and "also" in text
    assert Path(REPO / "docs" / "ci.md").read_text().count("provenance") >= 1


def test_all_chains_skips_a_finger_whose_master_is_on_another_chain(tmp_path):
    """Baxter's r fingers mimic the l fingers, which lie on another leaf chain: --all-chains says
    so and goes on (exit 0), as CI's --all-chains --check recipe needs; a single convert of that
    chain still refuses it."""
    out, report = tmp_path / "out", tmp_path / "report.json"
    r = run(
        "convert",
        str(load.BUNDLED_BAXTER),
        "--out-dir",
        str(out),
        "--all-chains",
        "-n",
        "5",
        "--report",
        str(report),
    )
    assert r.exit_code == 0, r.stderr
    records = {rec["chain"]: rec for rec in json.loads(report.read_text())["records"]}
    fingers = {name for name in records if name.endswith("_r_finger_tip")}
    assert fingers == {"l_gripper_r_finger_tip", "r_gripper_r_finger_tip"}
    for name in fingers:
        assert records[name]["status"] == "skipped" and "is not on the chain" in records[name]["error"]
        assert f"[{name}]: skipped:" in r.stderr  # said in the log, not only in the report
    assert all(rec["status"] == "ok" for name, rec in records.items() if name not in fingers)
    single = run("convert", "--tip", "l_gripper_r_finger_tip", "-n", "5", "-q", "-f", "json")
    assert single.exit_code == 1 and "is not on the chain" in single.stderr


def test_all_chains_reports_a_file_that_has_no_chain(tmp_path):
    still = tmp_path / "still.urdf"
    still.write_text(
        '<robot name="still"><link name="a"/><link name="b"/>'
        '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint></robot>\n'
    )
    out, report = tmp_path / "out", tmp_path / "report.json"
    r = run(
        "convert",
        str(still),
        str(THREE_LINK),
        "--out-dir",
        str(out),
        "--all-chains",
        "-n",
        "5",
        "--report",
        str(report),
    )
    assert r.exit_code == 0, r.stderr
    records = json.loads(report.read_text())["records"]
    skipped = [rec for rec in records if rec["file"] == str(still)]
    assert len(skipped) == 1 and skipped[0]["status"] == "skipped" and "no chain" in skipped[0]["error"]
    assert f"{still}: skipped: no chain with moving joints" in r.stderr


def test_batch_says_the_warnings_a_single_convert_says(tmp_path):
    """A defect off the chain and an unknown -a are one warning line each in a batch too, even
    with -q (once per file, not once per chain)."""
    src = tmp_path / "warn.urdf.xacro"
    src.write_text(
        '<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">\n'
        '  <link name="a"/><link name="b"/><link name="c"/><link name="f"/>\n'
        '  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>\n'
        '    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>\n'
        '  <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><axis xyz="0 1 0"/>\n'
        '    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>\n'
        '  <joint name="finger" type="revolute"><parent link="a"/><child link="f"/><axis xyz="0 0 1"/>\n'
        '    <limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="nonexistent"/></joint>\n'
        "</robot>\n"
    )
    single = run("convert", str(src), "--tip", "c", "-a", "colour:=red", "-n", "5", "-q", "-f", "json")
    expected = [line for line in single.stderr.splitlines() if line.startswith("warning: ")]
    assert (
        len(expected) == 2
        and any("nonexistent" in w for w in expected)
        and any("colour" in w for w in expected)
    )
    out = tmp_path / "out"
    r = run("convert", str(src), "--tip", "c", "-a", "colour:=red", "-n", "5", "-q", "--out-dir", str(out))
    assert r.exit_code == 0, r.stderr
    assert [line for line in r.stderr.splitlines() if line.startswith("warning: ")] == expected
    r = run("convert", str(src), "-a", "colour:=red", "-n", "5", "-q", "--out-dir", str(out), "--all-chains")
    warned = [line for line in r.stderr.splitlines() if line.startswith("warning: ")]
    assert len(warned) == len(set(warned)) and any("colour" in w for w in warned), r.stderr

"""Terminals and notices (issue 18.6): an 80-column terminal, the batch summary's names, piped
lines without padding, and the idealisation notice in every output that a person reads.

The terminal runs are real pseudo-terminals of 80 columns (test_pty.in_terminal).
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys

import pytest
from paths import FIXTURES
from test_pty import in_terminal
from typer.testing import CliRunner

from baxter_dh_cli import api, export
from baxter_dh_cli.cli import app

UR5 = FIXTURES / "datasheets" / "ur5.urdf"
UR_JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint")
runner = CliRunner()


def notice_of(path) -> str:
    (notice,) = api.convert(str(path), samples=5).notices
    return notice


def test_the_ur5_table_fits_80_columns():
    code, shown = in_terminal("convert", UR5, "-n", "5", columns=80)
    assert code == 0, shown
    lines = shown.splitlines()
    assert all(len(line.rstrip()) <= 80 for line in lines), [
        line for line in lines if len(line.rstrip()) > 80
    ]
    # each table row is whole: it starts and ends with the table's border, joint and numbers on it
    table = [line for line in lines if line.startswith("│")]
    assert all(line.rstrip().endswith("│") for line in table), table
    for i, joint in enumerate(UR_JOINTS, start=1):
        (row,) = [line for line in table if joint in line]
        cells = [c.strip() for c in row.strip().strip("│").split("│")]
        assert cells[:3] == [str(i), joint, f"q{i}"], row


def test_the_notice_wraps_at_words_in_80_columns(tmp_path):
    notice = notice_of(UR5)
    assert len(notice) > 80
    code, shown = in_terminal("convert", UR5, "-n", "5", "-o", tmp_path / "ur5.json", columns=80)
    assert code == 0, shown
    lines = [line.rstrip() for line in shown.splitlines()]
    assert all(len(line) <= 80 for line in lines)
    start = next(i for i, line in enumerate(lines) if line.startswith("rounded angles idealised"))
    said = " ".join(lines[start : start + 1 + len(notice) // 60])  # every line the notice can take
    assert said.startswith(notice), said  # no word cut: the lines join back with spaces


def ur_folder(tmp_path):
    """ur3, ur5 and ur10 with long names sharing their start, in one folder."""
    folder = tmp_path / "description"
    folder.mkdir()
    for robot, source in (("ur3", "ur5"), ("ur5", "ur5"), ("ur10", "ur10")):
        shutil.copy(FIXTURES / "datasheets" / f"{source}.urdf", folder / f"universal_robots_arm_{robot}.urdf")
    return folder


def test_the_batch_summary_tells_the_files_apart_in_80_columns(tmp_path):
    folder = ur_folder(tmp_path)
    code, shown = in_terminal("convert", folder, "--out-dir", tmp_path / "out", "-n", "5", columns=80)
    assert code == 0, shown
    rows = [line for line in shown.splitlines() if line.startswith("│") and " arm " in line]
    names = [row.strip("│ ").split("│")[0].strip() for row in rows]
    assert len(names) == 3 and len(set(names)) == 3, names
    for robot in ("ur3", "ur5", "ur10"):
        assert sum(f"{robot}.urdf" in name for name in names) == 1, names  # the ends are kept
    assert all(len(line.rstrip()) <= 80 for line in shown.splitlines())


def test_short_names_are_the_shortest_unique_suffixes():
    from baxter_dh_cli.cli.batch import middle, short_names

    files = ["a/ur5/robot.urdf", "a/ur10/robot.urdf", "a/b/panda.urdf"]
    assert short_names(files) == {
        "a/ur5/robot.urdf": "ur5/robot.urdf",
        "a/ur10/robot.urdf": "ur10/robot.urdf",
        "a/b/panda.urdf": "panda.urdf",
    }
    cut = middle("universal_robots_arm_ur10.urdf", 16)
    assert cut == "unive…_ur10.urdf" and len(cut) == 16


def piped(*args):
    return subprocess.run(
        [sys.executable, "-m", "baxter_dh_cli", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )


def test_piped_lines_have_no_trailing_spaces(tmp_path):
    folder = ur_folder(tmp_path)
    r = piped("convert", folder, "--out-dir", tmp_path / "out", "-n", "5")
    assert r.returncode == 0, r.stderr
    assert "baxter-dh batch\n" in r.stderr
    assert not [line for line in r.stderr.splitlines() if line != line.rstrip()]
    r = piped("chains", UR5)
    assert not [line for line in r.stdout.splitlines() if line != line.rstrip()]


@pytest.mark.parametrize("fmt", ["markdown", "latex", "table"])
def test_the_outputs_a_person_reads_say_the_angles_were_idealised(fmt):
    conv = api.convert(str(UR5), samples=5)
    (notice,) = conv.notices
    text = export.render(conv, fmt)
    lines = [line for line in text.splitlines() if "rounded angles idealised" in line]
    assert len(lines) == 1, text
    line = lines[0]
    if fmt == "latex":
        assert line.startswith("% ")  # a comment: TeX reads none of it
        assert line.endswith(notice)
    elif fmt == "markdown":
        from baxter_dh_cli.export.escape import markdown_text

        assert markdown_text(notice) in line
    else:
        assert line == notice
    # --exact: nothing idealised, nothing said
    exact = export.render(api.convert(str(UR5), samples=5, exact=True), fmt)
    assert "idealised" not in exact


def test_the_notice_in_latex_is_escaped_for_a_comment(tmp_path):
    """A joint name with TeX's specials stays inside the comment (and in the table escaped)."""
    xml = UR5.read_text().replace('"shoulder_lift_joint"', '"lift\\input{x}%$"')
    path = tmp_path / "ur.urdf"
    path.write_text(xml)
    text = export.render(api.convert(str(path), samples=5), "latex")
    (line,) = [line for line in text.splitlines() if "idealised" in line]
    assert line.startswith("% note: ") and "input{x}" in line
    # outside comments the name is the table's escaped cell, never TeX's \input
    assert all("\\input{x}" not in row for row in text.splitlines() if not row.startswith("%"))


def test_a_batch_says_the_angles_were_idealised_once_per_file(tmp_path):
    folder = ur_folder(tmp_path)
    report = tmp_path / "report.json"
    r = runner.invoke(
        app, ["convert", str(folder), "--out-dir", str(tmp_path / "out"), "-n", "5", "--report", str(report)]
    )
    assert r.exit_code == 0, r.stderr
    said = [line for line in r.stderr.splitlines() if "rounded angles idealised" in line]
    assert len(said) == 3, r.stderr
    for robot in ("ur3", "ur5", "ur10"):
        path = folder / f"universal_robots_arm_{robot}.urdf"
        (line,) = [line for line in said if line.startswith(f"{path}: ")]
        assert line == f"{path}: {notice_of(path)}"
    records = json.loads(report.read_text())["records"]
    for record in records:
        assert record["notices"] == [notice_of(record["file"])]
        assert set(record["idealisation"]["angles"]) == {
            "shoulder_lift_joint",
            "wrist_2_joint",
            "wrist_3_joint",
        }
        assert record["idealisation"]["max_position_mm"] < 1e-6
    # -q: errors only (the report still records it)
    r = runner.invoke(app, ["convert", str(folder), "--out-dir", str(tmp_path / "q"), "-n", "5", "-q"])
    assert r.exit_code == 0 and "idealised" not in r.stderr
    assert re.search(r"\S", r.stderr) is None

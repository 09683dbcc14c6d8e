"""--check compares by structure (issue 18, item 2): provenance is only what the exporter writes
as provenance, at its place and in its form; everything else is compared, numbers within
--tolerance, text exactly; a duplicate JSON key, a row more or less is a difference; a file that
differs is named, with every other that differs, in the summary and the report."""

from __future__ import annotations

import json
import re

import pytest
from paths import FIXTURES
from test_cli import run

from baxter_dh_cli import __version__, api, export
from baxter_dh_cli.analysis import drift

THREE_LINK = FIXTURES / "three_link.urdf"
FORMATS = ("json", "csv", "markdown", "latex", "table", "rtb-matlab", "rst-matlab", "matlab", "rtb-python")
FORMATS += ("rtb-python-ets",)
SUFFIX = {"json": ".json", "csv": ".csv", "markdown": ".md", "latex": ".tex", "table": ".txt"}
SUFFIX |= {"rtb-matlab": "_rtb_matlab.m", "rst-matlab": "_rst_matlab.m", "matlab": "_matlab.m"}
SUFFIX |= {"rtb-python": ".py", "rtb-python-ets": "_ets.py"}


def formats(*args):
    return [*args, *(a for f in FORMATS for a in ("-f", f))]


@pytest.fixture
def robot(tmp_path):
    """three_link with joint2 named ``source:j2`` (a name that starts like a provenance line),
    converted into every format."""
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(THREE_LINK.read_text().replace('"joint2"', '"source:j2"'))
    models = tmp_path / "models"
    r = run(*formats("convert", str(urdf), "--out-dir", str(models), "-q"))
    assert r.exit_code == 0, r.stderr
    return urdf, models


def check(robot, tmp_path):
    urdf, models = robot
    report = tmp_path / "report.json"
    r = run(*formats("convert", str(urdf), "--out-dir", str(models), "--check", "--report", str(report)))
    return r, json.loads(report.read_text())["records"][0]


def path(models, fmt):
    return models / f"arm{SUFFIX[fmt]}"


def edit(models, fmt, old, new, count=1):
    p = path(models, fmt)
    text = p.read_text()
    assert text.count(old) >= count, (fmt, old)
    p.write_text(text.replace(old, new, count))


def test_untouched_outputs_are_unchanged(robot, tmp_path):
    r, record = check(robot, tmp_path)
    assert r.exit_code == 0, r.stderr
    assert record["status"] == "unchanged" and record["differing_outputs"] == []


# --- the tampered cases: each passed --check before ---------------------------------------


def test_a_csv_row_of_a_joint_named_like_provenance_is_compared(robot, tmp_path):
    urdf, models = robot
    row = next(line for line in path(models, "csv").read_text().splitlines() if line.startswith("source:j2,"))
    cells = row.split(",")
    cells[3], cells[4] = "0.5", "0.25"  # d and a edited
    edit(models, "csv", row, ",".join(cells))
    r, record = check(robot, tmp_path)
    assert r.exit_code == 1 and record["status"] == "differs"
    assert record["differing_outputs"] == [str(path(models, "csv"))]
    assert f"-{','.join(cells)}" in r.stderr and f"+{row}" in r.stderr


def test_an_extra_csv_row_that_starts_like_provenance_is_a_difference(robot, tmp_path):
    urdf, models = robot
    p = path(models, "csv")
    p.write_text(p.read_text() + "verification:x,revolute,0,5,5,0,0,-1,1\n")  # 4 joints, the URDF has 3
    r, record = check(robot, tmp_path)
    assert r.exit_code == 1 and record["differing_outputs"] == [str(p)]
    assert "+verification:x" not in r.stderr and "-verification:x,revolute,0,5,5,0,0,-1,1" in r.stderr


def test_a_missing_csv_row_is_a_difference(robot, tmp_path):
    urdf, models = robot
    p = path(models, "csv")
    p.write_text("".join(p.read_text().splitlines(keepends=True)[:-1]))
    r, record = check(robot, tmp_path)
    assert r.exit_code == 1 and record["differing_outputs"] == [str(p)]


def test_a_python_line_that_starts_like_provenance_is_a_difference(robot, tmp_path):
    urdf, models = robot
    p = path(models, "rtb-python")
    text = p.read_text()
    at = text.index("import numpy as np\n")
    p.write_text(text[:at] + "source: int = __import__('os').system(\"touch pwned\")\n" + text[at:])
    r, record = check(robot, tmp_path)
    assert r.exit_code == 1 and record["differing_outputs"] == [str(p)]
    assert "-source: int = __import__('os').system" in r.stderr


def test_a_header_value_that_leaves_the_docstring_is_a_difference(robot, tmp_path):
    """In the header block, a value is provenance only if it cannot change the file's meaning:
    in the Python docstring, a quote could close it."""
    urdf, models = robot
    edit(models, "rtb-python", "\nsource: ", '\nsource: x"""; __import__("os").system("id"); """ ')
    edit(models, "rtb-matlab", "\n% source: ", "\n% source: \u2028robot = 1; % ")  # a line break to some
    r, record = check(robot, tmp_path)
    assert r.exit_code == 1
    named = {str(path(models, "rtb-python")), str(path(models, "rtb-matlab"))}
    assert set(record["differing_outputs"]) == named


@pytest.mark.parametrize(
    ("fmt", "old", "new"), [("markdown", "[0, 0.4]", "[0, 0.449]"), ("latex", "0.4]", "0.449]")]
)
def test_a_rounded_display_is_compared_within_the_tolerance_not_its_digits(robot, tmp_path, fmt, old, new):
    urdf, models = robot
    edit(models, fmt, old, new)
    r, record = check(robot, tmp_path)
    assert r.exit_code == 1 and record["differing_outputs"] == [str(path(models, fmt))]


def test_a_json_with_two_joints_keys_is_a_difference(robot, tmp_path):
    urdf, models = robot
    p = path(models, "json")
    doc = json.loads(p.read_text())
    fake = [dict(j, d=j["d"] + 1.0) for j in doc["joints"]]
    text = p.read_text()
    at = text.index('  "joints": [')
    p.write_text(text[:at] + '  "joints": ' + json.dumps(fake) + ",\n" + text[at:])  # the last one wins
    assert json.loads(p.read_text())["joints"] == doc["joints"]
    r, record = check(robot, tmp_path)
    assert r.exit_code == 1 and record["differing_outputs"] == [str(p)]


def test_a_json_provenance_key_of_another_type_is_compared(robot, tmp_path):
    urdf, models = robot
    p = path(models, "json")
    doc = json.loads(p.read_text())
    doc["verification"] = "passed"  # the tool writes an object there
    p.write_text(json.dumps(doc, indent=2))
    r, record = check(robot, tmp_path)
    assert r.exit_code == 1 and record["differing_outputs"] == [str(p)]


# --- what still passes: provenance where the tool writes it ----------------------------------------


def test_provenance_in_its_place_is_reported_not_a_difference(robot, tmp_path):
    urdf, models = robot
    for fmt in FORMATS:
        p = path(models, fmt)
        text = p.read_text().replace(f"baxter-dh {__version__}", "baxter-dh 0.0.1")
        text = re.sub(r"max [0-9.e-]+ mm", "max 1e-14 mm", text)  # the verification's figures
        p.write_text(text)
    r, record = check(robot, tmp_path)
    assert r.exit_code == 0, r.stderr
    changed = record["provenance_changed"]
    for fmt in ("latex", "rtb-matlab", "rst-matlab", "matlab", "rtb-python"):
        assert changed[path(models, fmt).name] == ["generator", "verification"], fmt
    assert changed["arm.json"] == ["generator"]  # its verification holds numbers, not this text
    assert changed["arm.md"] == changed["arm.txt"] == ["verification"]
    assert "arm.csv" not in changed  # CSV has no provenance


def test_a_crlf_checkout_is_the_same_file(robot, tmp_path):
    urdf, models = robot
    for fmt in FORMATS:
        p = path(models, fmt)
        p.write_bytes(p.read_bytes().replace(b"\n", b"\r\n"))
    r, record = check(robot, tmp_path)
    assert r.exit_code == 0, r.stderr


def test_indentation_in_a_script_is_text(robot, tmp_path):
    urdf, models = robot
    # out of the loop: still valid Python, another program
    edit(models, "rtb-python", "\n        worst = max(worst, error)\n", "\n    worst = max(worst, error)\n")
    r, record = check(robot, tmp_path)
    assert r.exit_code == 1 and record["differing_outputs"] == [str(path(models, "rtb-python"))]


# --- every differing output named, the diff shows the model ----------------------------------------


def test_every_output_that_differs_is_named_and_none_is_called_no_difference(robot, tmp_path):
    urdf, models = robot
    urdf.write_text(urdf.read_text().replace('<origin xyz="0.25 0 0"', '<origin xyz="0.26 0 0"'))
    r, record = check(robot, tmp_path)
    assert r.exit_code == 1 and record["status"] == "differs"
    named = {str(path(models, fmt)) for fmt in FORMATS}
    assert set(record["differing_outputs"]) == named
    for name in named:
        assert name in record["error"]
        assert f"--- {name} (committed)" in r.stderr
    summary = r.stderr[r.stderr.rindex("baxter-dh batch --check") :]
    assert all(name in summary.replace("\n", "") or name in r.stderr for name in named)
    assert "not a difference" not in r.stderr  # every file differs: none is "not a difference"
    assert set(record["provenance_changed"]) >= {"arm.json", "arm.tex"}  # still recorded


def test_the_m_diff_shows_the_changed_dh_rows_not_the_self_check_data(robot, tmp_path):
    urdf, models = robot
    urdf.write_text(urdf.read_text().replace('<origin xyz="0.25 0 0"', '<origin xyz="0.26 0 0"'))
    r, record = check(robot, tmp_path)
    assert r.exit_code == 1
    rows = (("rtb-matlab", "Link('revolute'"), ("matlab", "% 3 joint3"), ("rtb-python", "RevoluteDH("))
    for fmt, row in rows:
        name = str(path(models, fmt))
        block = r.stderr.split(f"--- {name} (committed)", 1)[1].split("\n--- ", 1)[0]
        assert "self-check's sample data" in block, fmt
        shown = block.split("self-check's sample data")[0]
        assert "selfcheck_T" not in shown and "SELF_CHECK_POSES" not in shown and "P(:, :," not in shown, fmt
        changed = [line for line in shown.splitlines() if line.startswith(("-", "+"))]
        assert changed, fmt
        assert row in shown or any("a=" in line or "0.26" in line for line in changed), (fmt, shown)


def test_the_diff_leaves_out_lines_within_the_tolerance():
    conv = api.convert(str(THREE_LINK), samples=5)
    text = export.render(conv, "json")
    doc = json.loads(text)
    doc["joints"][0]["a"] += 1e-13  # noise
    doc["joints"][1]["d"] += 0.5  # a difference
    shown = drift.diff(json.dumps(doc, indent=2), text, "x.json", tolerance=1e-9, fmt="json")
    changed = [line for line in shown.splitlines() if line.startswith(("-", "+")) and '"' in line]
    assert len(changed) == 2 and all('"d"' in line for line in changed), shown


@pytest.mark.parametrize("fmt", [f for f in FORMATS if f != "json"])
def test_every_line_is_compared_but_the_header_provenance(fmt):
    """A word added to any line of an output is a difference, but on the header block's
    provenance lines (generator, source, sha256, xacro args, command, verification), where it is
    reported: nothing else is set aside, wherever it stands and whatever it starts with."""
    from baxter_dh_cli.export.common import HEADER_PROVENANCE

    conv = api.convert(str(THREE_LINK), samples=5, verify_dynamics=fmt == "table")
    text = export.render(conv, fmt, command="baxter-dh convert arm.urdf")
    lines = text.split("\n")
    set_aside = []
    for i in range(len(lines)):
        tampered = "\n".join(lines[:i] + [lines[i] + " X"] + lines[i + 1 :])
        found = drift.compare(tampered, text, 1e-9, fmt)
        if not found.differs:
            set_aside.append(lines[i].lstrip("% ").split(":", 1)[0])
            assert found.provenance, (fmt, lines[i])
    header = fmt in ("latex", "rtb-matlab", "rst-matlab", "matlab", "rtb-python", "rtb-python-ets")
    assert set_aside == (list(HEADER_PROVENANCE) if header else []), fmt


def test_a_crlf_inside_a_csv_cell_is_kept():
    conv = api.convert(str(THREE_LINK), samples=5)
    text = export.render(conv, "csv").replace("joint1", '"joint\r\n1"')
    assert not drift.differs(text, text, 1e-9, "csv")
    assert drift.differs(text.replace('"joint\r\n1"', '"joint\n1"'), text, 1e-9, "csv")


def test_a_move_far_below_the_tolerance_is_no_difference_in_any_format(robot, tmp_path):
    urdf, models = robot
    urdf.write_text(urdf.read_text().replace('<origin xyz="0.25 0 0"', '<origin xyz="0.2500000000001 0 0"'))
    r, record = check(robot, tmp_path)
    assert r.exit_code == 0, r.stderr
    assert record["status"] == "unchanged" and record["differing_outputs"] == []

"""Output names that every file system holds, and outputs that never disappear (issue 18, item 4).

Outputs are unique case-insensitively (Tip.json and tip.json are one file on macOS and
Windows), avoid the device names Windows reserves (CON, nul, COM1, with any extension), and
MATLAB names are unique within namelengthmax (63): cut with a hash, never plainly. ``--report``
never replaces an output, and ``-q`` (errors only) never hides an error.
"""

from __future__ import annotations

import json
import os
import re

import pytest
from paths import FIXTURES
from test_batch_safety import arms_urdf, cli

from baxter_dh_cli.batch import outdir
from baxter_dh_cli.batch import run as batch
from baxter_dh_cli.export import names
from baxter_dh_cli.export import to_matlab as matlab

THREE_LINK = FIXTURES / "three_link.urdf"
WINDOWS_RESERVED = re.compile(r"^(con|prn|aux|nul|com[0-9]|lpt[0-9])(\..*)?$", re.IGNORECASE)


def casefolded(folder) -> list[str]:
    return [p.name.casefold() for p in folder.iterdir()]


# --- case ------------------------------------------------------------------------------------


def test_two_tips_that_differ_only_in_case_never_write_one_file_twice(tmp_path):
    robot = arms_urdf(tmp_path / "arms.urdf", "Tip", "tip")
    out = tmp_path / "out"
    r = cli("convert", robot, "--all-chains", "-d", out, "-n", "10", "--report", tmp_path / "report.json")
    assert r.returncode == 1, r.stderr
    written = casefolded(out)
    assert len(written) == len(set(written)) == 1, written
    records = json.loads((tmp_path / "report.json").read_text())["records"]
    assert sorted(rec["status"] for rec in records) == ["failed", "ok"]
    (failed,) = (rec for rec in records if rec["status"] == "failed")
    assert "on macOS and Windows the same file as" in failed["error"], failed["error"]
    assert "same file as" in r.stderr


def test_two_inputs_that_differ_only_in_case_never_write_one_file_twice(tmp_path):
    inputs = tmp_path / "robots"
    inputs.mkdir()
    for name in ("Arm.urdf", "arm.urdf"):
        (inputs / name).write_bytes(THREE_LINK.read_bytes())
    out = tmp_path / "out"
    r = cli("convert", inputs, "-d", out, "-n", "10", "-f", "json", "-f", "csv")
    assert r.returncode == 1, r.stderr
    assert sorted(casefolded(out)) == ["arm.csv", "arm.json"]  # one input's, whole
    assert len({p.name[:3] for p in out.iterdir()}) == 1  # both outputs of the same input


# --- names Windows reserves -------------------------------------------------------------------


@pytest.mark.parametrize("stem", ["CON", "nul", "Com1", "LPT9", "aux", "prn"])
def test_reserved_device_names_are_never_written(stem):
    for fmt in ("json", "csv", "rtb-matlab", "matlab", "rtb-python"):
        name = batch.output_name(f"{stem}.urdf", None, fmt)
        if fmt == "matlab":
            name = outdir.portable(matlab.file_name(name))
        assert not WINDOWS_RESERVED.match(name), name
        assert name.split(".")[0].casefold() == f"{stem}_".casefold(), name


def test_a_reserved_tip_name_is_written_under_another_name(tmp_path):
    robot = arms_urdf(tmp_path / "x.urdf", "nul", "COM1")
    # as tips of chains named after them: <stem>_<tip>, and a description named like a device
    os.rename(robot, tmp_path / "con.urdf")
    out = tmp_path / "out"
    r = cli(
        "convert", tmp_path / "con.urdf", "--all-chains", "-d", out, "-n", "10", "-f", "json", "-f", "matlab"
    )
    assert r.returncode == 0, r.stderr
    written = sorted(p.name for p in out.iterdir())
    assert written and not any(WINDOWS_RESERVED.match(n) for n in written), written
    for path in out.glob("*.m"):  # each function still named after its file
        assert path.read_text().split("\n", 1)[0].split("=")[1].strip().startswith(path.stem + "(")


def test_portable_leaves_other_names_alone():
    assert outdir.portable("console.json") == "console.json"
    assert outdir.portable("nul_x.m") == "nul_x.m"
    assert outdir.portable("COM10.json") == "COM10.json"  # COM1-COM9 only (and COM0)
    assert outdir.portable("Nul.rtb.json") == "Nul_.rtb.json"


# --- MATLAB names within 63 characters ---------------------------------------------------------


def test_matlab_identifiers_longer_than_63_are_cut_with_a_hash():
    a, b = "link_" + "x" * 70 + "_a", "link_" + "x" * 70 + "_b"
    ia, ib = names.identifier(a, "matlab"), names.identifier(b, "matlab")
    assert len(ia) == len(ib) == names.MATLAB_MAX and ia != ib
    assert ia[:-9] == ib[:-9] and re.fullmatch(r"_[0-9a-f]{8}", ia[-9:])
    assert names.identifier("short", "matlab") == "short"


def test_two_long_tips_sharing_63_characters_give_two_matlab_functions(tmp_path):
    tips = ["gripper_" + "finger" * 12 + "_left", "gripper_" + "finger" * 12 + "_right"]
    robot = arms_urdf(tmp_path / "r.urdf", *tips)
    out = tmp_path / "out"
    r = cli("convert", robot, "--all-chains", "-d", out, "-n", "10", "-f", "matlab")
    assert r.returncode == 0, r.stderr
    files = sorted(out.glob("*.m"))
    assert len(files) == 2
    functions = [f.read_text().split("\n", 1)[0] for f in files]
    stems = [f.stem for f in files]
    assert functions == [f"function out = {s}(q, varargin)" for s in stems]
    assert all(len(s) <= names.MATLAB_MAX for s in stems) and stems[0] != stems[1]


def test_function_names_of_two_long_chains_stay_apart():
    class Conv:  # what function_name reads: the model's robot and tip, the chain's name
        def __init__(self, tip):
            self.model = type("M", (), {"robot": "r", "tip_link": tip})()
            self.chain_name = None

    a, b = (matlab.function_name(Conv("t" * 70 + end)) for end in "ab")
    assert a != b and len(a) <= names.MATLAB_MAX and len(b) <= names.MATLAB_MAX
    assert a.endswith("_fkine") and b.endswith("_fkine")


# --- --report and -q ---------------------------------------------------------------------------


@pytest.mark.parametrize("shown", ["three_link.json", "Three_Link.json"])
def test_report_pointed_at_an_output_is_refused_and_replaces_nothing(tmp_path, shown):
    out = tmp_path / "out"
    r = cli("convert", THREE_LINK, "-d", out, "-n", "10", "-q")
    assert r.returncode == 0, r.stderr
    model = (out / "three_link.json").read_bytes()
    for check in ((), ("--check",)):
        r = cli("convert", THREE_LINK, "-d", out, "-n", "10", "--report", out / shown, *check)
        assert r.returncode == 1, r.stderr
        (line,) = r.stderr.strip().splitlines()
        assert line.startswith(f"error: --report {out / shown}: is the output three_link.json of "), line
        assert (out / "three_link.json").read_bytes() == model
        assert sorted(p.name for p in out.iterdir()) == ["three_link.json"]


def test_report_beside_the_outputs_under_another_name_is_written(tmp_path):
    out = tmp_path / "out"
    r = cli("convert", THREE_LINK, "-d", out, "-n", "10", "--report", out / "report.json", "-q")
    assert r.returncode == 0, r.stderr
    assert json.loads((out / "report.json").read_text())["records"][0]["status"] == "ok"


def test_quiet_never_hides_an_output_that_cannot_be_written(tmp_path):
    out = tmp_path / "out"
    (out / "three_link.json").mkdir(parents=True)  # unwritable for any user, root included
    r = cli("convert", THREE_LINK, "-d", out, "-n", "10", "-q")
    assert r.returncode == 1
    (line,) = r.stderr.strip().splitlines()
    assert "three_link.json" in line and "failed" in line and "is a directory" in line, line


def test_quiet_never_hides_an_unwritable_out_dir(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    out.chmod(0o555)
    try:
        r = cli("convert", THREE_LINK, "-d", out, "-n", "10", "-q")
        writable = os.access(out, os.W_OK)  # root writes anyway: then the run succeeds
    finally:
        out.chmod(0o755)
    if writable:
        assert r.returncode == 0 and r.stderr == "", r.stderr
    else:
        assert r.returncode == 1
        (line,) = r.stderr.strip().splitlines()
        assert "three_link.json" in line and "permission denied" in line.lower(), line

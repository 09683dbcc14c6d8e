"""Magnitudes in the tables the tool reads (issue 18, item 3): a DH table (``compare --dh``, a
committed JSON that ``--check`` reads) holds its numbers to the URDF reader's limit, 1e6 m (and
rad), so that d = 1e308 is a one-line error naming the file and the element, never numpy's
RuntimeWarnings, "inf mm", or a "placement changed" that NaN > 1e-9 being false once claimed.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from paths import FIXTURES, REPO

from baxter_dh_cli import api, export
from baxter_dh_cli.analysis import drift
from baxter_dh_cli.errors import InputError
from baxter_dh_cli.tables import read

THREE_LINK = FIXTURES / "three_link.urdf"


def cli(*args):
    """The CLI in its own process: numpy's RuntimeWarnings reach its real stderr."""
    return subprocess.run(
        [sys.executable, "-m", "baxter_dh_cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=REPO,
        timeout=300,
        stdin=subprocess.DEVNULL,
    )


def one_line(stderr: str) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert "Warning" not in stderr and "inf" not in stderr.lower().replace("info", ""), stderr
    return lines[0]


def table_json(**changes) -> dict:
    doc = json.loads(export.render(api.convert(THREE_LINK, samples=0), "json"))
    for key, value in changes.items():
        doc["joints"][1][key] = value
    return doc


@pytest.mark.parametrize("key", ["d", "a", "theta", "alpha", "offset"])
def test_compare_dh_json_with_a_number_beyond_1e6_is_one_line_naming_the_element(tmp_path, key):
    path = tmp_path / "table.json"
    path.write_text(json.dumps(table_json(**{key: 1e308})))
    r = cli("compare", THREE_LINK, "--dh", path)
    assert r.returncode == 1, r.stderr
    line = one_line(r.stderr)
    assert line == f"error: {path}: joints[1].{key}: 1e+308 is out of range (more than 1e+06 in magnitude)"


def test_compare_dh_csv_with_d_1e308_is_one_line_naming_line_and_column(tmp_path):
    path = tmp_path / "table.csv"
    text = export.render(api.convert(THREE_LINK, samples=0), "csv")
    lines = text.splitlines()
    header = next(i for i, x in enumerate(lines) if x.startswith("joint,"))
    cells = lines[header + 2].split(",")
    cells[3] = "1e308"  # d
    lines[header + 2] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    r = cli("compare", THREE_LINK, "--dh", path)
    assert r.returncode == 1, r.stderr
    assert one_line(r.stderr) == (
        f"error: {path}:{header + 3}: column 'd': 1e+308 is out of range (more than 1e+06 in magnitude)"
    )


def test_a_length_of_1e6_is_still_read():
    doc = table_json(a=1e6)
    assert read.from_json(json.dumps(doc)).rows[1].a == 1e6


@pytest.mark.parametrize(
    ("where", "change", "message"),
    [
        ("base", lambda d: d["base"][0].__setitem__(3, 1e308), "base: 1e+308 is out of range"),
        ("tool", lambda d: d["tool"][2].__setitem__(3, -1e7), "tool: -1e+07 is out of range"),
        ("qlim", lambda d: d["joints"][0].__setitem__("qlim", [-1e16, 1e16]), "joints[0].qlim[0]: -1e+16"),
        ("inverted qlim", lambda d: d["joints"][0].__setitem__("qlim", [1, -1]), "lower 1 is above upper -1"),
        (
            "mimic",
            lambda d: d["joints"][1].__setitem__(
                "mimic", {"joint": "joint1", "multiplier": 1e300, "offset": 0}
            ),
            "joints[1].mimic.multiplier: 1e+300 is out of range",
        ),
    ],
)
def test_every_number_of_a_json_table_is_held_to_its_limit(where, change, message):
    doc = table_json()
    change(doc)
    with pytest.raises(InputError, match=message.replace("[", r"\[").replace("+", r"\+")):
        read.from_json(json.dumps(doc), "t.json")


def test_placement_changed_is_never_claimed_for_a_table_that_overflows():
    """NaN > 1e-9 is false: an overflowing committed table once 'only changed placement'."""
    before = json.loads(export.render(api.convert(THREE_LINK, samples=0, placement="joint"), "json"))
    after = export.render(api.convert(THREE_LINK, samples=0), "json")
    for joint in before["joints"]:  # the sums overflow to inf, inf * 0 is NaN
        joint["d"] = 1e308
    assert drift.placement_changed(json.dumps(before), after) is None
    message = drift.diff(json.dumps(before), after, "t.json")
    assert "placement changed" not in message and "@@" in message


def test_check_of_a_committed_json_with_d_1e308_is_a_difference_without_warnings(tmp_path):
    out = tmp_path / "models"
    r = cli("convert", THREE_LINK, "-d", out, "-n", "20", "--placement", "joint", "-q")
    assert r.returncode == 0, r.stderr
    (committed,) = out.iterdir()
    doc = json.loads(committed.read_text())
    for joint in doc["joints"]:
        joint["d"] = 1e308
    committed.write_text(json.dumps(doc, indent=2) + "\n")
    r = cli("convert", THREE_LINK, "-d", out, "-n", "20", "--check")
    assert r.returncode == 1, r.stderr
    assert "Warning" not in r.stderr and "inf mm" not in r.stderr, r.stderr
    assert "placement changed" not in r.stderr, r.stderr
    assert "differs" in r.stderr


def test_joint_values_given_beyond_1e6_are_refused(tmp_path):
    r = cli("plot", THREE_LINK, "--q", "0,1e308,0", "-o", tmp_path / "pose.png")
    assert r.returncode != 0
    line = one_line(r.stderr)
    assert "q2: 1e+308 is out of range" in line, line
    assert not (tmp_path / "pose.png").exists()


def test_a_trajectory_file_with_a_joint_value_beyond_1e6_is_refused_naming_line_and_column(tmp_path):
    from baxter_dh_cli.analysis import trajectory

    conv = api.convert(THREE_LINK, samples=0)
    names = list(conv.chain.variables)
    path = tmp_path / "q.csv"
    path.write_text(
        ",".join(names) + "\n" + ",".join(["0"] * len(names)) + "\n0,1e308" + ",0" * (len(names) - 2) + "\n"
    )
    with pytest.raises(InputError, match=rf"q.csv:3: {names[1]}: 1e\+308 is out of range"):
        trajectory.read_joints(path, names)

"""--report FILE --report-format junit: JUnit XML, read back with XML parsers (xml.etree, lxml)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from xml.sax.saxutils import escape as sax_escape

from hypothesis import given, settings
from hypothesis import strategies as st
from lxml import etree
from paths import FIXTURES

from baxter_dh_cli.export.escape import junit_attribute, junit_text, one_line

UR5, TWO_ARMS = FIXTURES / "datasheets" / "ur5.urdf", FIXTURES / "two_arms.urdf"


def baxter_dh(*args, cwd) -> subprocess.CompletedProcess:
    env = {**os.environ, "COLUMNS": "200"}
    command = [sys.executable, "-m", "baxter_dh_cli", *args]
    return subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=600, env=env)


def cases(path) -> list[ET.Element]:
    root = ET.parse(path).getroot()
    assert root.tag == "testsuites"
    (suite,) = root.findall("testsuite")
    found = suite.findall("testcase")
    assert int(suite.get("tests")) == len(found) == int(root.get("tests"))
    return found


def test_one_case_per_chain_and_the_difference_as_the_failure(tmp_path):
    (tmp_path / "d").mkdir()
    shutil.copy(UR5, tmp_path / "d" / "ur5.urdf")
    shutil.copy(TWO_ARMS, tmp_path / "d" / "two_arms.urdf")
    (tmp_path / "d" / "broken.urdf").write_text("<robot name='b'><link name='a'/>")
    args = ["convert", "d", "--out-dir", "m", "--all-chains", "-n", "10"]
    assert baxter_dh(*args, cwd=tmp_path).returncode == 1  # broken.urdf fails; the rest is written
    target = tmp_path / "m" / "two_arms_left_tool.json"
    doc = json.loads(target.read_text())
    doc["joints"][0]["d"] += 0.01
    target.write_text(json.dumps(doc, indent=2))
    run = baxter_dh(*args, "--check", "--report", "r.xml", "--report-format", "junit", cwd=tmp_path)
    assert run.returncode == 1
    found = cases(tmp_path / "r.xml")
    by = {(c.get("classname"), c.get("name")): c for c in found}
    assert ("d/two_arms.urdf", "left_tool") in by and ("d/two_arms.urdf", "right_tool") in by
    assert any(file == "d/ur5.urdf" for file, _ in by)
    failed = {key: c.find("failure") for key, c in by.items() if c.find("failure") is not None}
    assert set(failed) == {("d/broken.urdf", "(no chain)"), ("d/two_arms.urdf", "left_tool")}
    differs = failed[("d/two_arms.urdf", "left_tool")]
    assert differs.get("type") == "differs"
    assert differs.get("message") == "m/two_arms_left_tool.json differs from what d/two_arms.urdf gives"
    assert "m/two_arms_left_tool.json" in differs.text and "\n" in differs.text  # the diff lines follow
    broken = failed[("d/broken.urdf", "(no chain)")]
    assert broken.get("type") == "failed" and "broken.urdf" in broken.get("message")
    root = ET.parse(tmp_path / "r.xml").getroot()
    assert root.get("failures") == "2" and root.get("errors") == "0"


def test_hostile_names_come_back_as_shown(tmp_path):
    """A tip link called t<1>&"q'<U+202E>]]> x: the XML parses, the name reads back visibly."""
    name = "t<1>&\"q'\u202e]]> x"
    text = TWO_ARMS.read_text().replace('"left_tool"', '"' + sax_escape(name, {'"': "&quot;"}) + '"')
    (tmp_path / "h.urdf").write_text(text)
    args = ["convert", "h.urdf", "--out-dir", "m", "--all-chains", "-n", "5", "-q"]
    run = baxter_dh(*args, "--report", "r.xml", "--report-format", "junit", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    names = {c.get("name") for c in cases(tmp_path / "r.xml")}
    assert names == {"t<1>&\"q'\\u202e]]> x", "right_tool"}
    lxml_names = {c.get("name") for c in etree.parse(str(tmp_path / "r.xml")).iter("testcase")}
    assert lxml_names == names


def test_report_format_needs_a_batch_and_is_json_or_junit(tmp_path):
    bad = baxter_dh("convert", "--report-format", "xml", cwd=tmp_path)
    assert bad.returncode == 2 and "--report-format xml: use json or junit" in bad.stderr
    alone = baxter_dh("convert", "--report-format", "junit", cwd=tmp_path)
    assert alone.returncode == 2 and "--report-format needs --out-dir" in alone.stderr
    shutil.copy(UR5, tmp_path / "ur5.urdf")
    nowhere = baxter_dh("convert", "ur5.urdf", "--out-dir", "m", "--report-format", "junit", cwd=tmp_path)
    assert nowhere.returncode == 2 and "--report-format junit needs --report FILE" in nowhere.stderr
    assert not (tmp_path / "m").exists()


_TEXT = st.text(st.characters(codec=None), max_size=40) | st.sampled_from(
    ["a<b", "x&y;", "q\"'", "]]>", "\x00\x01\x1f", "\ud800", "\ufffe\uffff", "\u202e\u2028\r\n\t", "é∑😀"]
)


@settings(max_examples=500, deadline=None)
@given(_TEXT)
def test_xml_escaping_round_trips_through_xml_parsers(text):
    """What a parser reads back is one_line(text) (plain text as it is); the document always parses."""
    document = f"<a b=\"{junit_attribute(text)}\" c='{junit_attribute(text)}'>{junit_text(text)}</a>"
    shown = "\n".join(one_line(line) for line in text.split("\n"))
    for parse in (ET.fromstring, lambda s: etree.fromstring(s.encode("utf-8"))):
        element = parse(document)
        assert element.get("b") == element.get("c") == one_line(text)
        assert (element.text or "") == shown
    if text.isprintable() and "\\" not in text:
        assert one_line(text) == text  # plain names come back exactly

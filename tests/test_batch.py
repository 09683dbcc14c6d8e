"""Batch conversion: many files and chains into one folder, reports, --jobs, --check."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from paths import FIXTURES
from test_cli import dh_fk_from_json, run, urdf_chain

THREE_LINK = FIXTURES / "three_link.urdf"
TWO_ARMS = FIXTURES / "two_arms.urdf"
WS = FIXTURES / "ws"


@pytest.fixture
def robots(tmp_path):
    """A folder of descriptions: two good files, one broken, one macro-only xacro."""
    folder = tmp_path / "robots"
    (folder / "sub").mkdir(parents=True)
    shutil.copy(THREE_LINK, folder / "three_link.urdf")
    shutil.copy(TWO_ARMS, folder / "sub" / "two_arms.urdf")
    (folder / "broken.urdf").write_text("<robot name='b'><link name='a'/>")
    shutil.copy(WS / "src" / "demo_parts" / "urdf" / "parts.xacro", folder / "sub" / "parts.xacro")
    return folder


def test_files_and_formats_into_one_folder(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    # --exact: the table of the URDF as written (three_link.urdf writes pi/2 as 1.5708), which the
    # FK below is computed from.
    formats = ("-f", "json", "-f", "csv", "-f", "md")
    r = run("convert", str(THREE_LINK), "--out-dir", str(out), *formats, "--exact")
    assert r.exit_code == 0, r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["three_link.csv", "three_link.json", "three_link.md"]
    doc = json.loads((out / "three_link.json").read_text())
    chain = urdf_chain(str(THREE_LINK), None, "tool0")
    from baxter_dh_cli.model import kinematics

    for q in np.random.default_rng(3).uniform(-1, 1, size=(10, 3)) * [1, 0.2, 3]:
        np.testing.assert_allclose(dh_fk_from_json(doc, q), kinematics.chain_fk(chain, q), atol=1e-11)
    assert r.stdout == ""


def test_named_chain_goes_into_the_file_name(tmp_path):
    r = run("convert", "--out-dir", str(tmp_path), "--chain", "right", "-f", "json")
    assert r.exit_code == 2  # no input: a batch needs files
    baxter = tmp_path / "baxter.urdf.xacro"
    from baxter_dh_cli.source import load

    r = run("convert", str(load.BUNDLED_BAXTER), "--out-dir", str(tmp_path), "--chain", "right")
    assert r.exit_code == 0, r.stderr
    assert (tmp_path / "baxter_right.json").is_file() and not baxter.exists()


def test_one_bad_file_never_stops_the_others_and_the_report_says_so(robots, tmp_path):
    out, report = tmp_path / "out", tmp_path / "report.json"
    out.mkdir()
    r = run("convert", str(robots), "--out-dir", str(out), "--report", str(report))
    assert r.exit_code == 1
    assert (out / "three_link.json").is_file()
    doc = json.loads(report.read_text())
    by_file = {rec["file"].split("/")[-1]: rec for rec in doc["records"]}
    assert by_file["three_link.urdf"]["status"] == "ok"
    assert by_file["three_link.urdf"]["outputs"] == {"json": "three_link.json"}
    assert by_file["three_link.urdf"]["verification"]["passed"] is True
    assert set(by_file["three_link.urdf"]["timings"]) >= {
        "load",
        "parse",
        "solve",
        "verify",
        "render",
        "total",
    }
    assert by_file["broken.urdf"]["status"] == "failed" and "malformed XML" in by_file["broken.urdf"]["error"]
    assert (
        by_file["two_arms.urdf"]["status"] == "failed"
        and "candidate chains" in by_file["two_arms.urdf"]["error"]
    )
    assert by_file["parts.xacro"]["status"] == "skipped"  # macros only, met while searching a folder
    assert "1 ok" in r.stderr and "2 failed" in r.stderr


def test_all_chains(tmp_path):
    r = run("convert", str(TWO_ARMS), "--out-dir", str(tmp_path), "--all-chains", "-f", "json")
    assert r.exit_code == 0, r.stderr
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["two_arms_left_tool.json", "two_arms_right_tool.json"]
    left = json.loads((tmp_path / "two_arms_left_tool.json").read_text())
    assert left["tip_link"] == "left_tool" and [j["name"] for j in left["joints"]] == ["left_shoulder"]


def test_jobs_give_the_same_files(robots, tmp_path):
    one, two = tmp_path / "one", tmp_path / "two"
    one.mkdir()
    two.mkdir()
    r1 = run("convert", str(robots), str(THREE_LINK), "--out-dir", str(one), "--all-chains", "-f", "csv")
    r2 = run(
        "convert", str(robots), str(THREE_LINK), "--out-dir", str(two), "--all-chains", "-f", "csv", "-j", "2"
    )
    assert r1.exit_code == r2.exit_code == 1
    names = sorted(p.name for p in one.iterdir())
    assert names == sorted(p.name for p in two.iterdir()) and len(names) == 3
    for name in names:
        assert (one / name).read_text() == (two / name).read_text()


def test_jobs_default_starts_workers_only_for_a_batch_that_pays_for_them(monkeypatch):
    """--jobs not given: a worker per CPU once each gets 8 files (on Linux), else this process."""
    from baxter_dh_cli.batch import pool

    monkeypatch.setattr(pool, "cpu_count", lambda: 2)
    per = pool.AUTO_TASKS_PER_WORKER
    assert [pool.worker_count(None, n) for n in (1, 2, 2 * per - 1)] == [1, 1, 1]
    linux = pool.sys.platform.startswith("linux")
    assert pool.worker_count(None, 2 * per) == (2 if linux else 1)
    assert pool.worker_count(1, 100) == 1 and pool.worker_count(4, 100) == 2  # -j as given, capped
    monkeypatch.setattr(pool, "cpu_count", lambda: 1)
    assert pool.worker_count(None, 1000) == 1
    # --help and the docs say the same threshold (the CLI does not import pool to read it)
    help_text = " ".join(run("convert", "--help").stdout.split())
    docs = " ".join((FIXTURES.parent / "docs" / "ci.md").read_text(encoding="utf-8").split())
    assert f"for {per} files a CPU or more" in help_text and f"at least {per} files per CPU" in docs


def test_a_large_batch_without_jobs_gives_the_files_of_one_process(tmp_path):
    from baxter_dh_cli.batch import pool

    inputs = tmp_path / "in"
    inputs.mkdir()
    files = 2 * pool.AUTO_TASKS_PER_WORKER
    for i in range(files):
        shutil.copy(THREE_LINK, inputs / f"robot_{i:02d}.urdf")
    outs = {}
    for label, extra in (("auto", []), ("one", ["-j", "1"])):
        out = tmp_path / label
        report = tmp_path / f"{label}.report.json"
        r = run("convert", str(inputs), "--out-dir", str(out), "-f", "json", "--report", str(report), *extra)
        assert r.exit_code == 0, r.stderr
        outs[label] = (out, json.loads(report.read_text())["jobs"])
    (auto, jobs), (one, single) = outs["auto"], outs["one"]
    assert single == 1 and jobs == pool.worker_count(None, files)
    names = sorted(p.name for p in one.iterdir())
    assert len(names) == files and names == sorted(p.name for p in auto.iterdir())
    for name in names:
        assert (one / name).read_text() == (auto / name).read_text()


def test_duplicate_output_names_are_refused(tmp_path):
    other = tmp_path / "copy"
    other.mkdir()
    shutil.copy(THREE_LINK, other / "three_link.urdf")
    out = tmp_path / "out"
    out.mkdir()
    r = run("convert", str(THREE_LINK), str(other / "three_link.urdf"), "--out-dir", str(out))
    assert r.exit_code == 1 and "also the output of" in r.stderr


def test_check_keeps_committed_files_in_step(tmp_path):
    out = tmp_path / "models"
    out.mkdir()
    assert (
        run("convert", str(THREE_LINK), "--out-dir", str(out), "-f", "json", "-f", "rtb-matlab").exit_code
        == 0
    )
    r = run("convert", str(THREE_LINK), "--out-dir", str(out), "-f", "json", "-f", "rtb-matlab", "--check")
    assert r.exit_code == 0, r.stderr
    # A change far below the tolerance is no difference; a real one is, with a readable diff.
    path = out / "three_link.json"
    doc = json.loads(path.read_text())
    doc["joints"][0]["d"] += 1e-12
    path.write_text(json.dumps(doc, indent=2))
    original = path.read_text()
    r = run("convert", str(THREE_LINK), "--out-dir", str(out), "-f", "json", "--check")
    assert r.exit_code == 0, r.stderr
    doc["joints"][0]["d"] += 1e-3
    path.write_text(json.dumps(doc, indent=2))
    r = run("convert", str(THREE_LINK), "--out-dir", str(out), "-f", "json", "--check")
    assert r.exit_code == 1
    assert "(committed)" in r.stderr and "(regenerated)" in r.stderr and '"d"' in r.stderr
    assert path.read_text() != original  # --check never writes
    (out / "three_link.m").unlink()
    r = run("convert", str(THREE_LINK), "--out-dir", str(out), "-f", "rtb-matlab", "--check")
    assert r.exit_code == 1 and "missing" in r.stderr


def test_check_in_workers_says_what_one_process_says(tmp_path):
    """--check's tasks compare their outputs where they run (in the workers): the statuses,
    exit code and lines about each committed file are those of a check in this process."""
    inputs, out = tmp_path / "in", tmp_path / "models"
    inputs.mkdir()
    for i in range(6):
        shutil.copy(THREE_LINK, inputs / f"robot_{i}.urdf")
    assert run("convert", str(inputs), "--out-dir", str(out), "-f", "json", "-f", "csv").exit_code == 0
    doc = json.loads((out / "robot_1.json").read_text())
    doc["joints"][0]["d"] += 1e-3  # a real difference
    (out / "robot_1.json").write_text(json.dumps(doc, indent=2))
    doc = json.loads((out / "robot_2.json").read_text())
    doc["joints"][0]["d"] += 1e-12  # below the tolerance: no difference
    (out / "robot_2.json").write_text(json.dumps(doc, indent=2))
    (out / "robot_3.csv").unlink()
    (out / "robot_4.json").write_bytes(b"\xff\xfe not text")
    found = {}
    for jobs in ("1", "2"):
        report = tmp_path / f"check-{jobs}.json"
        r = run(
            "convert",
            str(inputs),
            "--out-dir",
            str(out),
            "-f",
            "json",
            "-f",
            "csv",
            "--check",
            "-j",
            jobs,
            "--report",
            str(report),
        )
        doc = json.loads(report.read_text())
        assert doc["jobs"] == int(jobs)
        statuses = {Path(x["file"]).name: x["status"] for x in doc["records"]}
        said = sorted(line for line in r.stderr.splitlines() if "│" not in line)  # the table has timings
        found[jobs] = (r.exit_code, statuses, said)
    assert found["1"] == found["2"]
    code, statuses, said = found["2"]
    assert code == 1
    text = "\n".join(said)
    assert "robot_1.json (committed)" in text and "robot_3.csv: missing" in text and "not UTF-8" in text
    assert statuses == {
        "robot_0.urdf": "unchanged",
        "robot_1.urdf": "differs",
        "robot_2.urdf": "unchanged",
        "robot_3.urdf": "differs",
        "robot_4.urdf": "differs",
        "robot_5.urdf": "unchanged",
    }


def test_a_task_compares_its_outputs_with_the_committed_ones(tmp_path):
    """batch.run: with Options.committed, a task's record holds each output's comparison with
    its committed file; a file it cannot read as text is left to the parent."""
    from dataclasses import replace

    from baxter_dh_cli.batch import run as batch

    out = tmp_path / "models"
    assert run("convert", str(THREE_LINK), "--out-dir", str(out), "-f", "json", "-f", "csv").exit_code == 0
    options = batch.with_command(replace(batch.Options(formats=("json", "csv")), committed=str(out)))
    (record,) = batch.convert_file(str(THREE_LINK), options)
    assert set(record.compared) == {"json", "csv"}
    assert not any(c.differs for c in record.compared.values())
    doc = json.loads((out / "three_link.json").read_text())
    doc["joints"][0]["a"] += 1e-3
    (out / "three_link.json").write_text(json.dumps(doc, indent=2))
    (out / "three_link.csv").write_bytes(b"\xff")
    (record,) = batch.convert_file(str(THREE_LINK), options)
    assert set(record.compared) == {"json"} and record.compared["json"].differs
    (record,) = batch.convert_file(str(THREE_LINK), replace(options, committed=None))
    assert record.compared == {}


def test_batch_usage_errors(tmp_path):
    assert run("convert", str(THREE_LINK), "--out-dir", str(tmp_path), "-o", "x.json").exit_code == 2
    assert run("convert", str(THREE_LINK), "--all-chains").exit_code == 2
    assert run("convert", str(THREE_LINK), "-f", "json", "-f", "csv").exit_code == 2
    assert run("convert", str(THREE_LINK), str(TWO_ARMS)).exit_code == 2
    # --out-dir creates a missing folder (test_batch_usability.py); --check writes nothing.
    r = run("convert", str(THREE_LINK), "--out-dir", str(tmp_path / "missing"), "--check")
    assert r.exit_code == 1 and "does not exist" in r.stderr and not (tmp_path / "missing").exists()


def test_no_progress_bar_when_not_a_terminal(tmp_path):
    r = run("convert", str(THREE_LINK), "--out-dir", str(tmp_path))
    assert "converting" not in r.stderr


def test_check_compares_scripts_number_by_number(tmp_path):
    from baxter_dh_cli.analysis import drift

    old = "L(1) = Link('revolute', 'd', 0.27035, 'a', 0.069);\n% command: baxter-dh convert x\n"
    assert not drift.differs(old, old.replace("0.27035", "0.2703500000001"), 1e-9, "rtb-matlab")
    assert drift.differs(old, old.replace("0.27035", "0.27036"), 1e-9, "rtb-matlab")
    assert drift.differs(old, old.replace("revolute", "prismatic"), 1e-9, "rtb-matlab")
    # A line that only starts like provenance, outside the header block the exporter writes, is
    # compared as any other (issue 18.2); in the header block, the command is provenance.
    assert drift.differs(old, old.replace("convert x", "convert y --check"), 1e-9, "rtb-matlab")
    from baxter_dh_cli import api, export

    text = export.render(api.convert(str(THREE_LINK), samples=5), "rtb-matlab", command="baxter-dh convert x")
    found = drift.compare(text, text.replace("convert x", "convert y --check"), 1e-9, "rtb-matlab")
    assert not found.differs and found.provenance == ["command"]


def test_batch_outputs_are_what_a_single_convert_writes(tmp_path):
    """Mass properties included: the expectation is a plain `convert FILE -o OUT` of each format."""
    from baxter_dh_cli.source import load

    urdf = tmp_path / "baxter.urdf"
    urdf.write_text(load.load().urdf)
    out = tmp_path / "out"
    out.mkdir()
    formats = ["json", "csv", "rtb-python", "latex"]
    r = run("convert", str(urdf), "--out-dir", str(out), "-q", *[a for f in formats for a in ("-f", f)])
    assert r.exit_code == 0, r.stderr
    for fmt, suffix in zip(formats, [".json", ".csv", ".py", ".tex"], strict=True):
        single = tmp_path / f"single{suffix}"
        assert run("convert", str(urdf), "-f", fmt, "-o", str(single), "-q").exit_code == 0
        batch = (out / f"baxter_left{suffix}").read_text()
        if fmt == "json":
            assert json.loads(batch) == json.loads(single.read_text())
            assert all(set(j) >= {"m", "r", "I"} for j in json.loads(batch)["joints"])
        else:  # the provenance header names the command line, which differs
            differ = [
                a for a, b in zip(batch.splitlines(), single.read_text().splitlines(), strict=True) if a != b
            ]
            assert all("command" in line for line in differ), differ


def test_batch_verify_dynamics_and_gravity(tmp_path):
    from baxter_dh_cli import api

    out, report = tmp_path / "out", tmp_path / "report.json"
    out.mkdir()
    r = run(
        "convert",
        str(TWO_ARMS),
        "--out-dir",
        str(out),
        "--all-chains",
        "--verify-dynamics",
        "--gravity",
        "0,-9.81,0",
        "--report",
        str(report),
        "-q",
    )
    assert r.exit_code == 0, r.stderr
    records = json.loads(report.read_text())["records"]
    assert records and all(rec["dynamics_verification"]["passed"] for rec in records)
    assert all(rec["dynamics_verification"]["gravity"] == [0.0, -9.81, 0.0] for rec in records)
    for rec in records:  # the same figures as a single conversion of that chain
        conv = api.convert(
            str(TWO_ARMS),
            base=rec["base_link"],
            tip=rec["tip_link"],
            verify_dynamics=True,
            gravity=(0.0, -9.81, 0.0),
        )
        assert rec["dynamics_verification"]["max_torque"] == conv.dynamics.report.max_torque
        doc = json.loads((out / rec["outputs"]["json"]).read_text())
        assert doc["dynamics_verification"]["max_torque"] == conv.dynamics.report.max_torque


def test_formats_sharing_a_suffix_get_their_own_files(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    args = ["convert", str(THREE_LINK), "--out-dir", str(out), "-q"]
    formats = [a for f in ("rtb-matlab", "rst-matlab", "matlab", "json") for a in ("-f", f)]
    r = run(*args, *formats)
    assert r.exit_code == 0, r.stderr
    assert sorted(p.name for p in out.iterdir()) == [
        "three_link.json",
        "three_link_matlab.m",
        "three_link_rst_matlab.m",
        "three_link_rtb_matlab.m",
    ]
    assert "SerialLink" in (out / "three_link_rtb_matlab.m").read_text()
    assert "rigidBodyTree" in (out / "three_link_rst_matlab.m").read_text()
    assert "function out = " in (out / "three_link_matlab.m").read_text()
    assert run(*args, *formats, "--check").exit_code == 0  # --check finds the same names again
    alone = tmp_path / "alone"
    alone.mkdir()
    assert run("convert", str(THREE_LINK), "--out-dir", str(alone), "-f", "matlab", "-q").exit_code == 0
    assert [p.name for p in alone.iterdir()] == ["three_link.m"]  # alone, a format keeps the plain name


def test_all_chains_names_no_preset_even_where_a_tip_is_called_like_one(tmp_path):
    """A tip link called "left" is a file-name part with --all-chains, not Baxter's preset."""
    urdf = tmp_path / "arms.urdf"
    urdf.write_text(TWO_ARMS.read_text().replace('"left_tool"', '"left"'))
    out = tmp_path / "out"
    out.mkdir()
    assert run("convert", str(urdf), "--out-dir", str(out), "--all-chains", "-q").exit_code == 0
    batch = json.loads((out / "arms_left.json").read_text())
    single = tmp_path / "single.json"
    assert run("convert", str(urdf), "--tip", "left", "-o", str(single), "-q").exit_code == 0
    assert batch == json.loads(single.read_text()) and batch["chain"] is None


def test_check_ignores_the_dynamics_verification_figures_as_it_does_the_kinematic_ones():
    from baxter_dh_cli import api, export
    from baxter_dh_cli.analysis import drift

    a, b = (
        export.render(api.convert(str(THREE_LINK), tip="tool0", samples=n, verify_dynamics=True), "json")
        for n in (100, 200)
    )
    assert a != b and not drift.differs(a, b, 1e-9)
    moved = json.loads(b)
    moved["joints"][0]["d"] += 1e-6  # a change of the model is still found
    assert drift.differs(a, json.dumps(moved), 1e-9)

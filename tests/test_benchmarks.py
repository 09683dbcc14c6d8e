"""The benchmark scripts run and report every figure (how fast is measured there, not asserted here).

They run with ``--report-only``: a missed target is still printed (``MISS``) but exits 0, so any
other exit status is a crash, and a crash fails the test.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

from paths import REPO


def _run(*argv):
    r = subprocess.run([sys.executable, *argv, "--report-only"], cwd=REPO, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr  # --report-only: only a crash exits non-zero
    assert "Traceback" not in r.stderr, r.stderr
    return r


def test_run_reports_each_ratio_beside_its_target(tmp_path):
    out = tmp_path / "bench.json"
    r = _run("benchmarks/run.py", "--only", "help", "--rounds", "5", "--json", str(out))
    doc = json.loads(out.read_text())
    assert [x["benchmark"] for x in doc["results"]] == [
        "baxter-dh --help / import typer",
        "baxter-dh --version / import typer",
    ]
    for x in doc["results"]:
        assert x["target"] == 1.5 and x["ratio"] > 0 and x["ok"] == (x["ratio"] <= x["target"])
        line = next(s for s in r.stdout.splitlines() if x["benchmark"] in s)
        assert line.startswith("ok" if x["ok"] else "MISS") and "(target <= 1.5)" in line


def test_profile_times_every_stage():
    r = _run("benchmarks/profile.py", "--rounds", "1")
    for stage in ("import yourdfpy", "options (typer)", "read + xacro expansion", "verification", "write"):
        assert stage in r.stdout
    last = r.stdout.splitlines()[-1]
    assert "of the dependencies; target < 1/6" in last and last.startswith(("ok", "MISS"))


def test_scaling_reports_both_stages():
    r = _run("benchmarks/scaling.py")
    lines = r.stdout.splitlines()
    assert [s.split()[0] for s in lines] == ["urdfcheck.check", "load.parse"]
    assert all("(target <= 2)" in s for s in lines)


def test_a_missed_target_still_exits_1_without_report_only():
    # The flag changes the exit status only: scaling's target is met or missed, and says so.
    r = subprocess.run([sys.executable, "benchmarks/scaling.py"], cwd=REPO, capture_output=True, text=True)
    assert "Traceback" not in r.stderr, r.stderr
    growths = [float(s.split("time grows ")[1].split("x")[0]) for s in r.stdout.splitlines()]
    assert r.returncode in (0, 1), r.stderr
    if abs(max(growths) - 2.0) > 0.01:  # the figures are printed to 2 decimals
        assert r.returncode == (0 if max(growths) <= 2.0 else 1)


def _run_module():
    """benchmarks/run.py as a module (its helpers, not its jobs)."""
    import importlib.util

    sys.path.insert(0, str(REPO / "benchmarks"))
    try:
        spec = importlib.util.spec_from_file_location("bench_run", REPO / "benchmarks" / "run.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules["bench_run"] = module  # (its dataclasses look their module up)
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(REPO / "benchmarks"))
    return module


def test_figures_are_medians_of_each_rounds_pair():
    """A figure is the median of the rounds' ratios (differences), not a ratio of medians: a
    round run while the machine is slow moves both of its commands."""
    bench = _run_module()
    times = {"a": [2.0, 10.0, 3.0], "b": [1.0, 4.0, 2.0]}
    assert bench.paired_ratio(times, "a", "b") == 2.0  # ratios 2, 2.5, 1.5 (medians: 3 / 2)
    assert bench.paired_difference(times, "a", "b") == 1.0  # differences 1, 6, 1
    assert bench.medians(times) == {"a": 3.0, "b": 2.0}


def test_the_verification_is_timed_by_the_tools_own_clock(tmp_path):
    """The verify figure's seconds: a one-file batch's --report timings, from solving to export
    (reading and parsing, with yourdfpy's first import, left out)."""
    bench = _run_module()
    folder = tmp_path / "in"
    folder.mkdir()
    shutil.copy(REPO / "fixtures" / "three_link.urdf", folder / "robot.urdf")
    report = tmp_path / "r.json"
    cmd = bench.batch_command(folder, tmp_path / "out", "--samples", "10", "--report", str(report))
    subprocess.run(cmd, check=True, cwd=REPO, capture_output=True)
    (record,) = json.loads(report.read_text())["records"]
    t = record["timings"]
    stages = sum(t[k] for k in ("solve", "verify", "dynamics", "render"))  # each stage after parsing
    seconds = bench.chain_seconds(report)
    assert stages - 1e-5 <= seconds < t["total"] - t["load"] - t["parse"] + 1e-5  # (µs in the report)


def test_run_reports_the_verification_and_memory():
    r = _run("benchmarks/run.py", "--only", "verify", "--rounds", "5")
    lines = [s for s in r.stdout.splitlines() if s.startswith(("ok", "MISS"))]
    assert len(lines) == 2 and "pinocchio forwardKinematics loop" in lines[0] and "peak memory" in lines[1]
    assert "chain, 100000 samples (tool's clock)" in lines[0]

"""The benchmark scripts run and report every figure (how fast is measured there, not asserted here)."""

from __future__ import annotations

import json
import subprocess
import sys

from paths import REPO


def test_run_reports_each_ratio_beside_its_target(tmp_path):
    out = tmp_path / "bench.json"
    r = subprocess.run(
        [sys.executable, "benchmarks/run.py", "--only", "help", "--rounds", "5", "--json", str(out)],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert r.returncode in (0, 1), r.stderr  # 1: a target missed on this machine, still a report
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
    r = subprocess.run(
        [sys.executable, "benchmarks/profile.py", "--rounds", "1"], cwd=REPO, capture_output=True, text=True
    )
    assert r.returncode in (0, 1), r.stderr  # 1: the share missed on this machine, still a report
    for stage in ("import yourdfpy", "options (typer)", "read + xacro expansion", "verification", "write"):
        assert stage in r.stdout
    last = r.stdout.splitlines()[-1]
    assert "of the dependencies; target < 1/6" in last and last.startswith(
        "ok" if r.returncode == 0 else "MISS"
    )


def test_scaling_reports_both_stages():
    r = subprocess.run([sys.executable, "benchmarks/scaling.py"], cwd=REPO, capture_output=True, text=True)
    assert r.returncode in (0, 1), r.stderr
    lines = r.stdout.splitlines()
    assert [s.split()[0] for s in lines] == ["urdfcheck.check", "load.parse"]
    assert all("(target <= 2)" in s for s in lines)

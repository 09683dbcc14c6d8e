"""--srdf with --out-dir and a config's `srdf` key: the same SRDF's named poses in every output
of a batch whose chain they fit (left out where they do not), and --check comparing them.

The expected poses are the SRDF's own numbers, read here with lxml (test_srdf_poses.srdf_states).
"""

from __future__ import annotations

import json
import shutil

from paths import FIXTURES
from test_config import baxter_dh
from test_srdf_poses import srdf_states
from typer.testing import CliRunner

from baxter_dh_cli.batch import config as config_mod
from baxter_dh_cli.cli import app

UR5, UR10 = FIXTURES / "datasheets" / "ur5.urdf", FIXTURES / "datasheets" / "ur10.urdf"
UR5_SRDF = FIXTURES / "srdf" / "ur5.srdf"
runner = CliRunner()


def expected(variables) -> dict[str, list[float]]:
    states = srdf_states(UR5_SRDF)
    return {name: [v[j] for j in variables] for name, v in states.items() if all(j in v for j in variables)}


def test_batch_with_srdf_writes_the_poses_into_every_output(tmp_path):
    out = tmp_path / "models"
    args = ["convert", str(UR5), str(UR10), "--chain", "manipulator", "--srdf", str(UR5_SRDF)]
    args += ["--out-dir", str(out), "-f", "json", "-f", "rtb-python", "-n", "20"]
    r = runner.invoke(app, args)
    assert r.exit_code == 0, r.output
    for stem in ("ur5_manipulator", "ur10_manipulator"):  # the SRDF's chain group, by name
        doc = json.loads((out / f"{stem}.json").read_text())
        assert (doc["base_link"], doc["tip_link"]) == ("base", "tool0")
        assert doc["poses"] == expected(doc["variables"]) and "home" in doc["poses"]
        assert "no_elbow" not in doc["poses"]  # lacks a chain joint: skipped, as for one convert
        script = (out / f"{stem}.py").read_text()
        assert "addconfiguration_attr('home'" in script or 'addconfiguration_attr("home"' in script
    check = runner.invoke(app, [*args, "--check"])
    assert check.exit_code == 0, check.output


def test_states_off_the_chain_are_left_out_in_a_batch(tmp_path):
    out = tmp_path / "models"
    r = runner.invoke(app, ["convert", str(UR5), "--tip", "upper_arm_link", "--srdf", str(UR5_SRDF),
                            "--out-dir", str(out), "-n", "10"])  # fmt: skip
    assert r.exit_code == 0, r.output
    doc = json.loads((out / "ur5.json").read_text())
    assert doc["variables"] == ["shoulder_pan_joint", "shoulder_lift_joint"]
    assert doc["poses"] == expected(doc["variables"])  # the joints beyond the tip are ignored
    assert doc["poses"]["home"] == [0.0, -1.5707] and "open" not in doc["poses"]  # another group's


def test_a_bad_srdf_in_a_batch_is_one_line_and_nothing_written(tmp_path):
    out = tmp_path / "models"
    bad = FIXTURES / "broken" / "srdf_truncated.srdf"
    r = runner.invoke(app, ["convert", str(UR5), "--srdf", str(bad), "--out-dir", str(out)])
    assert r.exit_code == 1 and not out.exists()
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "srdf_truncated.srdf" in lines[0] and "Traceback" not in r.output


CONFIG = """\
out_dir = "models"
samples = 20
srdf = "moveit/ur5.srdf"          # relative to this file

[[robot]]
input = "descriptions/ur5.urdf"
chain = "manipulator"

[[robot]]
input = "descriptions/ur10.urdf"
base = "base"
tip = "tool0"
"""


def project(tmp_path, text=CONFIG):
    for folder in ("descriptions", "moveit"):
        (tmp_path / folder).mkdir()
    shutil.copy(UR5, tmp_path / "descriptions" / "ur5.urdf")
    shutil.copy(UR10, tmp_path / "descriptions" / "ur10.urdf")
    shutil.copy(UR5_SRDF, tmp_path / "moveit" / "ur5.srdf")
    (tmp_path / "models.toml").write_text(text)
    return tmp_path


def test_config_srdf_key_gives_the_poses_and_check_sees_a_changed_one(tmp_path):
    root = project(tmp_path)
    loaded = config_mod.load(root / "models.toml")
    assert all(job.options.request.srdf == str(root / "moveit" / "ur5.srdf") for job in loaded.jobs)
    run = baxter_dh("convert", "--config", "models.toml", cwd=root)
    assert run.returncode == 0, run.stderr
    for name in ("ur5_manipulator.json", "ur10.json"):
        doc = json.loads((root / "models" / name).read_text())
        assert doc["poses"] == expected(doc["variables"])
    ok = baxter_dh("convert", "--config", "models.toml", "--check", cwd=root)
    assert ok.returncode == 0, ok.stderr
    target = root / "models" / "ur10.json"
    doc = json.loads(target.read_text())
    doc["poses"]["home"][1] += 1e-3
    target.write_text(json.dumps(doc, indent=2))
    bad = baxter_dh("convert", "--config", "models.toml", "--check", cwd=root)
    assert bad.returncode == 1
    assert "models/ur10.json differs" in bad.stderr and "1 differs, 1 unchanged" in bad.stderr
    assert '-    "home": [0.0, -1.5697' in bad.stderr  # the changed pose value, shown


def test_config_srdf_faults_name_the_line_and_key(tmp_path):
    root = project(tmp_path, CONFIG.replace("moveit/ur5.srdf", "moveit/missing.srdf"))
    run = baxter_dh("convert", "--config", "models.toml", cwd=root)
    assert run.returncode == 2 and "models.toml:3: srdf: moveit/missing.srdf: no such file" in run.stderr
    root2 = tmp_path / "two"
    root2.mkdir()
    project(root2, CONFIG.replace("samples = 20", 'srdff = "x"'))
    typo = baxter_dh("convert", "--config", "models.toml", cwd=root2)
    assert typo.returncode == 2 and "unknown key 'srdff'; did you mean 'srdf'?" in typo.stderr

"""The CI integrations as CI systems read them: .pre-commit-hooks.yaml, and docs/ci.md's
pre-commit config, GitHub Actions workflow and GitLab CI job, parsed with PyYAML; the commands
they name are run, as written, against a fixture project, and the JUnit report they upload is
read back. docs/usage.md's and ci.md's TOML examples are loaded by the config reader.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest
import yaml
from paths import FIXTURES, REPO

from baxter_dh_cli.batch import config as config_mod
from baxter_dh_cli.batch.config import tomllib

UR5, UR10 = FIXTURES / "datasheets" / "ur5.urdf", FIXTURES / "datasheets" / "ur10.urdf"
CI_MD, USAGE_MD = REPO / "docs" / "ci.md", REPO / "docs" / "usage.md"
PROJECT_CONFIG = """\
out_dir = "models"
formats = ["json", "rtb-matlab"]
samples = 20

[[robot]]
input = "descriptions/ur5.urdf"
base = "base"
tip = "tool0"

[[robot]]
input = "descriptions/ur10.urdf"
chain = "arm"
convention = "modified"
"""


def blocks(page, language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", page.read_text(), flags=re.S)


def yaml_blocks(page=CI_MD) -> list:
    return [yaml.safe_load(b) for b in blocks(page, "yaml")]


def run_command(command: str | list[str], cwd) -> subprocess.CompletedProcess:
    """A command line as CI runs it, with ``baxter-dh`` this checkout's (python -m baxter_dh_cli)."""
    argv = shlex.split(command) if isinstance(command, str) else list(command)
    assert argv[0] == "baxter-dh", argv
    env = {**os.environ, "COLUMNS": "200"}
    full = [sys.executable, "-m", "baxter_dh_cli", *argv[1:]]
    return subprocess.run(full, cwd=cwd, capture_output=True, text=True, timeout=600, env=env)


def option(argv: list[str], name: str) -> str:
    return argv[argv.index(name) + 1]


def make_project(folder, config_name: str):
    """descriptions/, a config at ``config_name`` (a pyproject.toml gets [tool.baxter-dh]) and its
    models, written by the tool."""
    (folder / "descriptions").mkdir(parents=True, exist_ok=True)
    shutil.copy(UR5, folder / "descriptions" / "ur5.urdf")
    shutil.copy(UR10, folder / "descriptions" / "ur10.urdf")
    text = PROJECT_CONFIG
    if config_name.endswith("pyproject.toml"):
        text = '[project]\nname = "robots"\n\n[tool.baxter-dh]\n' + text.replace(
            "[[robot]]", "[[tool.baxter-dh.robot]]"
        )
    (folder / config_name).write_text(text)
    made = run_command(["baxter-dh", "convert", "--config", config_name], folder)
    assert made.returncode == 0, made.stderr
    return folder


def break_a_model(folder) -> None:
    target = folder / "models" / "ur10_arm.json"
    doc = json.loads(target.read_text())
    doc["joints"][2]["a"] += 0.002
    target.write_text(json.dumps(doc, indent=2))


def junit_cases(path) -> dict:
    root = ET.parse(path).getroot()
    assert root.tag == "testsuites"
    return {(c.get("classname"), c.get("name")): c for c in root.iter("testcase")}


# --- .pre-commit-hooks.yaml ---------------------------------------------------------------------


def hooks() -> list[dict]:
    found = yaml.safe_load((REPO / ".pre-commit-hooks.yaml").read_text())
    assert isinstance(found, list) and found
    return found


def test_the_hook_is_what_pre_commit_expects():
    (hook,) = hooks()
    assert set(hook) >= {"id", "name", "entry", "language"}
    assert hook["id"] == "baxter-dh-check"
    assert hook["language"] == "python" and hook["pass_filenames"] is False
    entry = shlex.split(hook["entry"])
    assert entry[:2] == ["baxter-dh", "convert"] and "--check" in entry
    assert hook["args"][0] == "--config" and hook["args"][1].endswith(".toml")
    scripts = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts["baxter-dh"] == "baxter_dh_cli.cli:main"  # what pip installs in the hook's venv


def test_the_hook_runs_its_entry_with_its_default_args(tmp_path):
    (hook,) = hooks()
    project = make_project(tmp_path, hook["args"][1])
    command = shlex.split(hook["entry"]) + hook["args"]
    ok = run_command(command, project)
    assert ok.returncode == 0, ok.stderr
    break_a_model(project)
    bad = run_command(command, project)
    assert bad.returncode == 1 and "ur10_arm.json differs" in bad.stderr


def test_ci_md_pre_commit_config_names_the_hook_and_runs(tmp_path):
    config = next(b for b in yaml_blocks() if isinstance(b, dict) and "repos" in b)
    (repo,) = config["repos"]
    (used,) = repo["hooks"]
    (hook,) = [h for h in hooks() if h["id"] == used["id"]]
    project = make_project(tmp_path, option(used["args"], "--config"))
    run = run_command(shlex.split(hook["entry"]) + used["args"], project)
    assert run.returncode == 0, run.stderr


# --- GitHub Actions and GitLab CI -------------------------------------------------------------


def github_workflow() -> dict:
    found = [b for b in yaml_blocks() if isinstance(b, dict) and "jobs" in b]
    # the workflow with a config file (the page also has one with --out-dir)
    (workflow,) = [w for w in found if "--config" in json.dumps(w)]
    return workflow


def test_github_workflow_runs_the_check_and_uploads_the_junit_report(tmp_path):
    workflow = github_workflow()
    (job,) = workflow["jobs"].values()
    steps = job["steps"]
    (check,) = [s for s in steps if "baxter-dh" in s.get("run", "")]
    argv = shlex.split(check["run"])
    assert option(argv, "--report-format") == "junit" and "--check" in argv
    report = option(argv, "--report")
    uploads = [s for s in steps if "upload-artifact" in s.get("uses", "")]
    assert uploads and uploads[0]["with"]["path"] == report and uploads[0]["if"] == "always()"
    readers = [s for s in steps if "junit" in s.get("uses", "")]
    assert readers and readers[0]["with"]["report_paths"] == report

    project = make_project(tmp_path, option(argv, "--config"))
    ok = run_command(argv, project)
    assert ok.returncode == 0, ok.stderr
    cases = junit_cases(project / report)
    assert set(cases) == {("descriptions/ur5.urdf", "tool0"), ("descriptions/ur10.urdf", "arm")}
    assert all(c.find("failure") is None for c in cases.values())
    break_a_model(project)
    bad = run_command(argv, project)
    assert bad.returncode == 1
    failure = junit_cases(project / report)[("descriptions/ur10.urdf", "arm")].find("failure")
    assert failure is not None and "models/ur10_arm.json differs" in failure.get("message")


def test_gitlab_job_runs_the_check_and_reports_junit(tmp_path):
    found = [b for b in yaml_blocks() if isinstance(b, dict) and any("script" in v for v in b.values())]
    (jobs,) = found
    (job,) = jobs.values()
    (command,) = [line for line in job["script"] if line.startswith("baxter-dh")]
    argv = shlex.split(command)
    report = option(argv, "--report")
    assert option(argv, "--report-format") == "junit"
    assert job["artifacts"]["reports"]["junit"] == report and job["artifacts"]["when"] == "always"
    project = make_project(tmp_path, option(argv, "--config"))
    break_a_model(project)
    run = run_command(argv, project)
    assert run.returncode == 1
    cases = junit_cases(project / report)
    assert cases[("descriptions/ur10.urdf", "arm")].find("failure").get("type") == "differs"
    assert cases[("descriptions/ur5.urdf", "tool0")].find("failure") is None


# --- the TOML examples ------------------------------------------------------------------------


@pytest.mark.parametrize("page", [USAGE_MD, CI_MD], ids=["usage.md", "ci.md"])
def test_docs_toml_examples_are_configs_the_reader_takes(page, tmp_path):
    examples = blocks(page, "toml")
    assert examples
    for i, text in enumerate(examples):
        folder = tmp_path / str(i)
        folder.mkdir()
        doc = tomllib.loads(text)
        for robot in doc["robot"]:
            (folder / robot["input"]).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(UR5, folder / robot["input"])  # the reader checks that inputs exist
        (folder / "c.toml").write_text(text)
        found = config_mod.load(folder / "c.toml")
        assert len(found.jobs) == len(doc["robot"])


def test_usage_md_quotes_the_unknown_key_error_as_the_tool_says_it(tmp_path):
    quoted = re.search(
        r"\(`(models\.toml:12: robot\[2\]\.tipp: [^`]*)`\)", USAGE_MD.read_text().replace("\n  ", " ")
    )
    assert quoted, "usage.md quotes an unknown key's error"
    (tmp_path / "d").mkdir()
    shutil.copy(UR5, tmp_path / "d" / "ur5.urdf")
    lines = ['out_dir = "m"', "", "[[robot]]", 'input = "d/ur5.urdf"', 'tip = "tool0"', "", "[[robot]]"]
    lines += ['input = "d/ur5.urdf"', 'base = "base"', "# the tip:", "", 'tipp = "flange"']
    (tmp_path / "models.toml").write_text("\n".join(lines) + "\n")
    run = run_command(["baxter-dh", "convert", "--config", "models.toml"], tmp_path)
    assert run.returncode == 2
    assert run.stderr.strip() == f"error: {quoted.group(1)}"

"""What a run does not need, it does not import: --help and --version cost no more than typer
itself (issue 6), and a conversion into a pipe loads no rich console and no YAML parser."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

_MODULES = """
import json, sys
HEAVY = {"numpy", "yourdfpy", "trimesh", "scipy", "xacro", "lxml"}
from baxter_dh_cli import cli
try:
    cli.app(sys.argv[1:], prog_name="baxter-dh")
except SystemExit:
    pass
yaml = sys.modules.get("yaml")
print(json.dumps({
    "pydantic": sorted(m for m in sys.modules if m.split(".")[0] == "pydantic"),
    "rich.console": "rich.console" in sys.modules,
    "yaml": type(yaml).__name__ if yaml is not None else None,
    "heavy": sorted({m.split(".")[0] for m in sys.modules} & HEAVY),
}))
"""


def _imported(*args) -> tuple[dict, subprocess.CompletedProcess]:
    proc = subprocess.run([sys.executable, "-c", _MODULES, *args], capture_output=True, text=True, check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1]), proc


@pytest.mark.parametrize(
    "args", [["--help"], ["--version"], ["convert", "--help"], ["compare", "--help"], ["calibrate", "--help"]]
)
def test_help_and_version_import_nothing_heavy(args):
    """None of the libraries a conversion needs is imported for --help or --version, nor
    pydantic (typer's own coercion, replaced by cli/coercion.py for plain values)."""
    seen, _ = _imported(*args)
    assert seen["heavy"] == [] and not seen["rich.console"] and seen["yaml"] is None
    assert seen["pydantic"] == []


def test_convert_into_a_pipe_imports_no_rich_console_no_yaml(tmp_path):
    out = tmp_path / "left.json"
    seen, proc = _imported("convert", "-n", "200", "--tolerance", "1e-9", "-o", str(out))
    # xacro runs in a child process: its yaml stand-in lives there, and here no yaml at all.
    assert not seen["rich.console"] and seen["yaml"] is None and seen["pydantic"] == []
    assert json.loads(out.read_text())["verification"]["samples"] == 200
    assert "verified on the zero pose + 200 random configurations" in proc.stderr


def test_a_bad_value_gets_typers_message():
    proc = subprocess.run(
        [sys.executable, "-m", "baxter_dh_cli", "convert", "-n", "-1"], capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert "Invalid value for '--samples' / '-n'" in proc.stderr and "0" in proc.stderr

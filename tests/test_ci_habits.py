"""CI lints, checks the format and the model modules' types before it runs the tests."""

from __future__ import annotations

import re

from paths import REPO

MODEL = ("transforms", "chain", "kinematics", "dh", "verify", "inertia", "dynamics", "numbers", "idealise")


def test_ci_runs_ruff_and_mypy_before_the_tests():
    lines = [s.strip() for s in (REPO / ".ci" / "run").read_text().splitlines()]
    order = [lines.index(step) for step in ("ruff check .", "ruff format --check .", "mypy")]
    tests = next(i for i, s in enumerate(lines) if "pytest" in s and not s.startswith("#"))
    assert order == sorted(order) and order[-1] < tests


def test_mypy_checks_the_model_modules_and_is_a_test_dependency():
    # Read as text: tomllib is Python 3.11+, the project supports 3.10.
    text = (REPO / "pyproject.toml").read_text()
    mypy = text.split("[tool.mypy]", 1)[1].split("\n[", 1)[0]
    files = re.findall(r'"(baxter_dh_cli/[a-z_/]+(?:\.py)?)"', mypy)
    assert "baxter_dh_cli/model" in files  # the whole model package
    assert all((REPO / "baxter_dh_cli" / "model" / f"{m}.py").is_file() for m in MODEL)
    assert all((REPO / f).exists() for f in files)
    test_extra = text.split("test = [", 1)[1].split("]", 1)[0]
    assert '"mypy' in test_extra


def test_ci_runs_the_readmes_two_commands_in_a_fresh_venv_it_makes():
    """.ci/run makes a plain venv (no --system-site-packages: what the machine's Python has is
    not seen), outside the repository, activates it, and only then installs and runs anything:
    the README's two commands, line for line, in their order."""
    lines = [s.strip() for s in (REPO / ".ci" / "run").read_text().splitlines()]
    code = [s for s in lines if s and not s.startswith("#")]
    venv = next(i for i, s in enumerate(code) if " -m venv " in s)
    assert "--system-site-packages" not in code[venv] and "mktemp -d" in " ".join(code[:venv])
    assert '"$ci_dir/venv"' in code[venv] and "trap 'rm -rf \"$ci_dir\"' EXIT" in code
    activate = code.index('source "$ci_dir/venv/bin/activate"')
    assert activate == venv + 1
    first_pip = next(i for i, s in enumerate(code) if "pip " in s)
    assert first_pip > activate
    readme = (REPO / "README.md").read_text()
    blocks = [b.strip() for b in re.findall(r"```sh\n(.*?)\n```", readme, re.S)[:2]]
    assert blocks == ["pip install . && baxter-dh convert", "pip install '.[test]' && python -m pytest -q"]
    at = [code.index(b) for b in blocks]
    assert activate < at[0] < at[1]
    # the linters run from the venv too, with BAXTER_DH_REQUIRE_OCTAVE=1 set for the tests
    assert all(activate < code.index(step) for step in ("ruff check .", "ruff format --check .", "mypy"))
    assert code.index("export BAXTER_DH_REQUIRE_OCTAVE=1") < at[1]

"""Ready to publish: the wheel ``python -m build`` makes holds what the tool needs at run time
(the bundled robot, the JSON schema, py.typed, the ``baxter-dh`` entry point pipx and uv
install), it works from the wheel alone, and the project metadata is filled in.

The sdist and, from it, the wheel are built as ``python -m build`` builds them, without network
(``--no-isolation``: the test extra installs ``build`` and hatchling); pipx and uv install the
same wheel (docs/usage.md, "Installing").
"""

from __future__ import annotations

import email
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from paths import REPO


@pytest.fixture(scope="module")
def dist(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("dist")
    done = subprocess.run(
        [sys.executable, "-m", "build", "--no-isolation", "--outdir", str(out), str(REPO)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    return out


@pytest.fixture(scope="module")
def wheel(dist) -> Path:
    (found,) = dist.glob("baxter_dh_cli-*.whl")  # built from the sdist, as build does
    return found


def test_the_sdist_holds_what_the_tests_need(dist):
    import tarfile

    (sdist,) = dist.glob("baxter_dh_cli-*.tar.gz")
    names = {n.split("/", 1)[1] for n in tarfile.open(sdist).getnames() if "/" in n}
    assert {"pyproject.toml", "README.md", "tests/conftest.py", "fixtures/three_link.urdf"} <= names
    assert "baxter_dh_cli/schema/baxter-dh-1.schema.json" in names and "docs/usage.md" in names


def test_the_wheel_holds_the_bundled_robot_the_schema_and_py_typed(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    package = {n for n in names if n.startswith("baxter_dh_cli/")}
    in_tree = {p.relative_to(REPO).as_posix() for p in (REPO / "baxter_dh_cli").rglob("*") if p.is_file()}
    in_tree = {n for n in in_tree if "__pycache__" not in n}
    assert package == in_tree  # every file of the package, and nothing else of the repository
    for name in (
        "baxter_dh_cli/py.typed",
        "baxter_dh_cli/schema/baxter-dh-1.schema.json",
        "baxter_dh_cli/robots/baxter/baxter.urdf.xacro",
        "baxter_dh_cli/robots/baxter/README.md",
    ):
        assert name in names, name
    assert not any(n.startswith(("tests/", "fixtures/", "docs/", "benchmarks/")) for n in names)
    # the schema shipped is the one docs/ documents
    shipped = zipfile.ZipFile(wheel).read("baxter_dh_cli/schema/baxter-dh-1.schema.json")
    assert shipped == (REPO / "docs" / "baxter-dh-1.schema.json").read_bytes()


def _metadata(wheel) -> email.message.Message:
    z = zipfile.ZipFile(wheel)
    (meta,) = [n for n in z.namelist() if n.endswith(".dist-info/METADATA")]
    return email.message_from_bytes(z.read(meta))


def test_the_wheel_installs_the_baxter_dh_command(wheel):
    z = zipfile.ZipFile(wheel)
    (entry,) = [n for n in z.namelist() if n.endswith(".dist-info/entry_points.txt")]
    text = z.read(entry).decode()
    assert "[console_scripts]" in text and "baxter-dh = baxter_dh_cli.cli:main" in text


def test_the_project_metadata_is_filled_in(wheel):
    meta = _metadata(wheel)
    assert meta["Name"] == "baxter-dh-cli" and meta["Summary"]
    assert meta["Requires-Python"] == ">=3.10"
    # No Project-URL until the project has a public address (pyproject.toml says why); any
    # there is must be one a browser opens.
    assert all(u.split(", ", 1)[1].startswith("https://") for u in meta.get_all("Project-URL") or [])
    classifiers = meta.get_all("Classifier")
    assert "License :: OSI Approved :: MIT License" in classifiers
    assert "Programming Language :: Python :: 3.10" in classifiers
    assert any(c.startswith("Topic :: Scientific/Engineering") for c in classifiers)
    assert {"denavit-hartenberg", "urdf", "xacro", "robotics"} <= set(meta["Keywords"].split(","))
    assert meta["Author"] or meta["Author-email"]
    assert meta.get("Description-Content-Type") == "text/markdown"  # the README, shown on PyPI
    # every Python version the classifiers name is one requires-python allows
    python = "Programming Language :: Python :: 3."
    versions = [c.rsplit(" ", 1)[1] for c in classifiers if c.startswith(python)]
    assert versions and all(tuple(map(int, v.split("."))) >= (3, 10) for v in versions)


def test_the_wheel_alone_converts_the_bundled_robot(wheel, tmp_path):
    """The wheel's files, unpacked and first on the path, outside the repository: the bundled
    robot and the schema are found inside the installed package, not in a source tree."""
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    run = tmp_path / "run"
    run.mkdir()
    env = dict(os.environ, PYTHONPATH=str(site), NO_COLOR="1")
    code = (
        "import sys, baxter_dh_cli; print(baxter_dh_cli.__file__, file=sys.stderr); "
        "from baxter_dh_cli.cli import main; sys.argv = ['baxter-dh'] + sys.argv[1:]; main()"
    )
    done = subprocess.run(
        [sys.executable, "-c", code, "convert", "--samples", "20", "-o", "left.json"],
        cwd=run,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert done.stderr.splitlines()[0].startswith(str(site))
    import json

    import jsonschema

    from baxter_dh_cli.schema import load as load_schema

    doc = json.loads((run / "left.json").read_text())
    jsonschema.validate(doc, load_schema())
    assert doc["base_link"] == "left_arm_mount" and doc["tip_link"] == "left_gripper"
    assert doc["source"]["path"] == "bundled:baxter" and doc["verification"]["passed"] is True

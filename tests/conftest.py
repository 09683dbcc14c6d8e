"""Shared fixtures."""

from __future__ import annotations

import json

import jsonschema
import pytest
from paths import UPSTREAM, UPSTREAM_XACRO

from baxter_dh_cli import schema
from baxter_dh_cli.export import to_json

_VALIDATOR = jsonschema.Draft202012Validator(schema.load())
_render = to_json.render


def _validated_render(conv, command=None):
    """to_json.render, checked against the shipped schema: every JSON the tests make validates."""
    text = _render(conv, command=command)
    _VALIDATOR.validate(json.loads(text))
    return text


@pytest.fixture(autouse=True)
def json_outputs_validate(monkeypatch):
    """Every JSON document the tool writes during a test (in this process) meets the schema."""
    monkeypatch.setattr(to_json, "render", _validated_render)


@pytest.fixture
def upstream():
    """The upstream kinetic-devel Baxter description (read-only reference data)."""
    if not UPSTREAM_XACRO.is_file():
        pytest.skip(f"upstream Baxter description not found at {UPSTREAM}: shared/ is not beside the repo")
    return UPSTREAM


@pytest.fixture(scope="session")
def rtb():
    """roboticstoolbox-python (and spatialmath), a test dependency: a clear failure if missing."""
    try:
        import roboticstoolbox
        import spatialmath  # noqa: F401
    except ImportError as e:
        pytest.fail(f"roboticstoolbox-python is not importable ({e}): pip install roboticstoolbox-python")
    return roboticstoolbox

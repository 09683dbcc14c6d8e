"""The Python API as a library caller meets it: typed (py.typed, every public signature and
field annotated), and the xacro sandbox's audit hook inert in the caller's own code."""

from __future__ import annotations

import dataclasses
import inspect
import subprocess
import sys
import threading
import typing

import pytest
from paths import FIXTURES

from baxter_dh_cli import api, defaults
from baxter_dh_cli.model import dynamics, verify

DEMO = FIXTURES / "ws" / "src" / "demo_description" / "urdf" / "demo.urdf.xacro"


def _names() -> dict:
    """What api.py imports for annotations only (``if TYPE_CHECKING``)."""
    import yourdfpy

    from baxter_dh_cli.model.inertia import Bodies, Inertial
    from baxter_dh_cli.source.sandbox import Sandbox

    return {
        "yourdfpy": yourdfpy,
        "DynamicsReport": dynamics.DynamicsReport,
        "Bodies": Bodies,
        "Inertial": Inertial,
        "Sandbox": Sandbox,
    }


def _public_functions():
    for name, value in vars(api).items():
        if inspect.isfunction(value) and value.__module__ == api.__name__ and not name.startswith("_"):
            yield name, value


def test_every_public_function_is_annotated():
    names = []
    for name, function in _public_functions():
        hints = typing.get_type_hints(function, localns=_names())  # every annotation resolves
        params = inspect.signature(function).parameters
        assert set(params) <= set(hints), (name, sorted(set(params) - set(hints)))
        assert "return" in hints, name
        names.append(name)
    assert {"convert", "convert_chain", "select_chain", "dynamics_of"} <= set(names)


def test_every_public_field_has_a_type_of_its_own():
    for cls in (api.Conversion, api.Dynamics):
        hints = typing.get_type_hints(cls, localns=_names())
        for field in dataclasses.fields(cls):
            assert hints[field.name] not in (object, tuple, typing.Any), (cls.__name__, field.name)


def test_the_defaults_are_the_librarys():
    assert (verify.DEFAULT_SAMPLES, verify.DEFAULT_TOLERANCE) == (1000, 1e-9)
    assert dynamics.GRAVITY == (0.0, 0.0, -9.81) and dynamics.DEFAULT_TOLERANCE == 1e-9
    assert defaults.gravity_text() == "0,0,-9.81"
    request = api.Request()
    assert (request.samples, request.tolerance) == (defaults.SAMPLES, defaults.TOLERANCE)


def test_one_request_value_or_its_fields_as_keywords():
    by_fields = api.convert(samples=7, seed=3, convention="modified")
    by_request = api.convert(None, api.Request(samples=7, seed=3, convention="modified"))
    assert by_fields.report.samples == by_request.report.samples == 7
    assert by_fields.model.rows == by_request.model.rows and by_fields.model.convention == "modified"
    # keywords replace the request's fields; a misspelt one is refused, not ignored
    assert api.convert(None, api.Request(samples=7), samples=4).report.samples == 4
    with pytest.raises(TypeError, match="unknown conversion option"):
        api.convert(samples=5, sampels=6)


def test_the_audit_hook_refuses_nothing_in_the_callers_code(tmp_path):
    # A xacro with expressions: the sandbox's hook is installed in the expansion's child process
    # (in this one, for good, where no child can be forked).
    conv = api.convert(str(DEMO), samples=5)
    assert conv.report.passed and conv.source.is_xacro
    # The caller's own audited operations, in this thread and in another, still work.
    seen = []

    def audited():
        path = tmp_path / "after.txt"
        path.write_text("written")
        seen.append(path.read_text())
        seen.append(eval(compile("1 + 1", "<caller>", "eval")))
        import json  # noqa: F401  (an import is an audited event)

        seen.append(subprocess.run([sys.executable, "-c", "print(7)"], capture_output=True, text=True).stdout)

    audited()
    worker = threading.Thread(target=audited)
    worker.start()
    worker.join()
    assert seen == ["written", 2, "7\n"] * 2

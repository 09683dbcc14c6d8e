"""Option values coerced without pydantic (baxter_dh_cli.cli.coercion) give what typer's own gives.

The expectation is typer itself: for every option of every command, the same value goes through
our coercion and through typer's (pydantic) runtime parameter, and both must return the same
value of the same type or raise the same message.
"""

from __future__ import annotations

import math

import pytest
import typer
import typer.main
from hypothesis import given, settings
from hypothesis import strategies as st
from typer._coercion import build_runtime_param

from baxter_dh_cli.cli import app, coercion

GROUP = typer.main.get_command(app)
PARAMS = [(name, p) for name, cmd in GROUP.commands.items() for p in cmd.params]
KINDS = {str: "str", int: "int", float: "float", bool: "bool", list[str]: "list"}


def by_kind(kind):
    return [(n, p) for n, p in PARAMS if KINDS.get(p.type_descriptor.annotation) == kind]


def outcome(runtime, value, param, ctx):
    try:
        result = runtime.coerce(value, param=param, ctx=ctx)
    except typer.BadParameter as e:
        return ("error", e.format_message())
    if isinstance(result, float) and math.isnan(result):
        return ("ok", float, "nan")
    return ("ok", type(result), result)


def same_as_typer(command: str, param, value):
    ctx = typer.Context(GROUP.commands[command])
    ours = param._runtime_param
    assert isinstance(ours, coercion.Plain), f"{command} {param.name}: not given our coercion"
    theirs = build_runtime_param(param.type_descriptor)
    assert outcome(ours, value, param, ctx) == outcome(theirs, value, param, ctx), (
        command,
        param.name,
        value,
    )


def test_every_option_of_every_command_is_coerced_here():
    kinds = {KINDS.get(p.type_descriptor.annotation) for _, p in PARAMS}
    assert None not in kinds, "an option of a type coercion.py does not know"
    assert all(isinstance(p._runtime_param, coercion.Plain) for _, p in PARAMS)


INT_TEXT = st.one_of(
    st.from_regex(r"[+-]?[0-9]{1,25}", fullmatch=True),
    st.integers(min_value=-(10**30), max_value=10**30).map(str),
    st.sampled_from([" 12", "12 ", "1_000", "0x10", "1e3", "1.0", "1.5", "-0", "+7", "٣", "0012", "", "--1"]),
    st.text(max_size=6),
)
FLOAT_TEXT = st.one_of(
    st.from_regex(
        r"[+-]?(?:[0-9]{1,8}(?:\.[0-9]{0,8})?|\.[0-9]{1,8})(?:[eE][+-]?[0-9]{1,3})?", fullmatch=True
    ),
    st.floats(allow_nan=True).map(repr),
    st.sampled_from(["inf", "-inf", "nan", "1e400", " 1.5", "1_0.5", "1,5", "0x1p3", ".", "1e", "", "-0.0"]),
    st.text(max_size=6),
)
RAW = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(allow_nan=False))


@pytest.mark.parametrize(("command", "param"), by_kind("int"), ids=lambda v: getattr(v, "name", v))
@settings(max_examples=150, deadline=None)
@given(value=st.one_of(INT_TEXT, RAW))
def test_integers_as_typer(command, param, value):
    same_as_typer(command, param, value)


@pytest.mark.parametrize(("command", "param"), by_kind("float"), ids=lambda v: getattr(v, "name", v))
@settings(max_examples=300, deadline=None)
@given(value=st.one_of(FLOAT_TEXT, RAW))
def test_numbers_as_typer(command, param, value):
    same_as_typer(command, param, value)


@pytest.mark.parametrize(("command", "param"), by_kind("str")[:4], ids=lambda v: getattr(v, "name", v))
@settings(max_examples=100, deadline=None)
@given(value=st.one_of(st.text(), RAW))
def test_strings_as_typer(command, param, value):
    same_as_typer(command, param, value)


@pytest.mark.parametrize(("command", "param"), by_kind("list")[:3], ids=lambda v: getattr(v, "name", v))
@settings(max_examples=100, deadline=None)
@given(
    value=st.one_of(st.lists(st.text(), max_size=4).map(tuple), st.lists(st.text(), max_size=3), st.none())
)
def test_string_lists_as_typer(command, param, value):
    same_as_typer(command, param, value)


@pytest.mark.parametrize(("command", "param"), by_kind("bool")[:4], ids=lambda v: getattr(v, "name", v))
@pytest.mark.parametrize("value", [None, True, False, "true", "0", "maybe", ""])
def test_flags_as_typer(command, param, value):
    same_as_typer(command, param, value)


@pytest.mark.parametrize(
    ("command", "name", "value", "expected"),
    [
        ("convert", "samples", "1000", 1000),
        ("convert", "jobs", "2", 2),
        ("convert", "seed", "3", 3),
        ("convert", "tolerance", "1e-9", 1e-9),
        ("convert", "convention", "modified", "modified"),
        ("convert", "fmt", ("json", "csv"), ["json", "csv"]),
        ("compare", "steps", "50", 50),
    ],
)
def test_ordinary_values_never_reach_pydantic(command, name, value, expected):
    param = next(p for p in GROUP.commands[command].params if p.name == name)
    fresh = coercion.Plain(param._runtime_param.kind, param._runtime_param.bounds, build_runtime_param)
    assert fresh.coerce(value, param=param, ctx=typer.Context(GROUP.commands[command])) == expected
    assert fresh._typer is None  # typer's coercion was never built

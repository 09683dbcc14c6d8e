"""Option values as a command line gives them, coerced without pydantic.

typer 0.29 coerces every non-boolean option value through a pydantic ``TypeAdapter``, and the
first one imports pydantic: ~0.13 s of every run with typer 0.29.5 (pydantic and typer's
``_adapters``), more than converting Baxter, and what kept ``convert`` above its start-up target
(issue 21, docs/performance.md; issue 15 had removed this module when it saved under 10%). The values
our commands take are plain: strings, lists of strings, decimal integers and numbers, flags.
Those are coerced here, with typer's bounds; anything else (whitespace, ``1_000``, an
out-of-range value, an environment value for a flag) goes to typer's own coercion, so its
results and its error messages stay typer's. tests/test_coercion.py compares both on generated values.

Older typer versions coerce through click types and have no such path: ``install`` leaves
their parameters alone.
"""

from __future__ import annotations

import re

import typer.core

_INT = re.compile(r"[+-]?[0-9]+")
_FLOAT = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_OTHER = object()  # "not a plain value": typer's coercion decides


def _str(value, _bounds):
    return value if type(value) is str else _OTHER


def _bool(value, _bounds):  # typer coerces a flag's value only when it is not a bool yet
    return value if type(value) is bool else _OTHER


def _strings(value, _bounds):
    if type(value) in (tuple, list) and all(type(v) is str for v in value):
        return list(value)
    return _OTHER


def _in(value, bounds):
    low, high = bounds
    if (low is not None and value < low) or (high is not None and value > high):
        return _OTHER  # typer says what the bound is
    return value


def _number(kind, pattern):
    """Coercion to ``kind`` (int or float) of a value already one, or of plain decimal text."""

    def coerce(value, bounds):
        if type(value) is kind:
            return _in(value, bounds)
        if type(value) is str and pattern.fullmatch(value):
            return _in(kind(value), bounds)
        return _OTHER

    return coerce


_int, _float = _number(int, _INT), _number(float, _FLOAT)


_KINDS = {str: _str, int: _int, float: _float, bool: _bool, list[str]: _strings}


class Plain:
    """One parameter's coercion: plain values here, the rest through typer's ``RuntimeParam``."""

    __slots__ = ("kind", "bounds", "_typer", "_build")

    def __init__(self, kind, bounds, build):
        self.kind, self.bounds, self._build, self._typer = kind, bounds, build, None

    def coerce(self, value, param, ctx):
        if value is None:  # as typer: an absent multi-value option is an empty tuple
            return () if (param.multiple or param.nargs == -1) else None
        out = self.kind(value, self.bounds)
        if out is _OTHER:
            if self._typer is None:
                self._typer = self._build(param.type_descriptor)
            return self._typer.coerce(value, param=param, ctx=ctx)
        return out


def install(params) -> int:
    """Give each typer parameter of a plain type our coercion; the number of parameters given it."""
    try:
        from typer._coercion import build_runtime_param
    except ImportError:  # a typer that coerces through click types
        return 0
    given = 0
    for param in params:
        descriptor = getattr(param, "type_descriptor", None)
        if descriptor is None or getattr(param, "_runtime_param", 0) is not None:
            continue
        info = descriptor.parameter_info
        try:
            kind = _KINDS.get(descriptor.annotation)
        except TypeError:  # an unhashable annotation: not one of ours
            kind = None
        if kind is None or getattr(info, "parser", None) is not None or getattr(info, "clamp", False):
            continue
        bounds = (getattr(info, "min", None), getattr(info, "max", None))
        param._runtime_param = Plain(kind, bounds, build_runtime_param)
        given += 1
    return given


class _Plain:
    """Mixin: ``install`` on the command's parameters and on its help option (made on demand)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        install(self.params)

    def get_help_option(self, ctx):
        option = super().get_help_option(ctx)
        if option is not None:
            install([option])
        return option


class Command(_Plain, typer.core.TyperCommand):
    """A typer command whose plain values are coerced here."""


class Group(_Plain, typer.core.TyperGroup):
    """A typer group (the ``baxter-dh`` app) whose plain values are coerced here."""

"""The ``baxter-dh/1`` JSON format (docs/json-format.md)."""

from __future__ import annotations

import json
import re

from baxter_dh_cli import __version__

FORMAT = "baxter-dh/1"


def _matrix(t) -> list[list[float]]:
    return [[float(v) for v in row] for row in t]


def document(conv) -> dict:
    """The JSON document as Python data."""
    model, src = conv.model, conv.source
    joints = []
    inertials = conv.dynamics.inertials if getattr(conv, "dynamics", None) is not None else None
    for i, row in enumerate(model.rows):
        item = {
            "name": row.joint,
            "type": row.type,
            "theta": float(row.theta),
            "d": float(row.d),
            "a": float(row.a),
            "alpha": float(row.alpha),
            "offset": float(row.offset),
            "qlim": None if row.qlim is None else [float(row.qlim[0]), float(row.qlim[1])],
        }
        if row.mimic is not None:
            item["mimic"] = {
                "joint": row.mimic.joint,
                "multiplier": float(row.mimic.multiplier),
                "offset": float(row.mimic.offset),
            }
        if inertials is not None:
            body = inertials[i]
            item["m"] = float(body.m)
            item["r"] = [float(v) for v in body.r]
            item["I"] = [[float(v) for v in line] for line in body.I]
        joints.append(item)
    doc = {
        "format": FORMAT,
        "generator": f"baxter-dh {__version__}",
        "robot": model.robot,
        "chain": conv.chain_name,
        "source": {"path": src.label, "sha256": src.sha256, "xacro_args": dict(sorted(src.args.items()))},
        "convention": model.convention,
        "placement": getattr(conv, "placement", "conventional"),
        "idealisation": idealisation(getattr(conv, "idealisation", None)),
        "base_link": model.base_link,
        "tip_link": model.tip_link,
        "units": {"length": "m", "angle": "rad"},
        "base": _matrix(model.base),
        "tool": _matrix(model.tool),
        "joints": joints,
        "variables": list(model.variables),
        "verification": verification(conv.report),
        "conditioning": conditioning(getattr(conv, "conditioning", ())),
    }
    if getattr(conv, "calibration", None) is not None:
        doc["calibration"] = conv.calibration
    poses = getattr(conv, "poses", None)
    if poses:
        doc["poses"] = {name: [float(v) for v in values] for name, values in poses.items()}
    dyn = getattr(conv, "dynamics", None)
    if dyn is not None and dyn.report is not None:
        doc["dynamics_verification"] = dynamics_verification(dyn.report)
    return doc


def idealisation(ideal) -> dict | None:
    """Rounded angles made exact, and the table's distance from the URDF as written."""
    if ideal is None:
        return None
    return {
        "angles": dict(ideal.rounding.angles),
        "axes": dict(ideal.rounding.axes),
        "written": {joint: list(values) for joint, values in ideal.rounding.values.items()},
        "max_position_mm": ideal.distance.max_position_mm,
        "max_orientation_mrad": ideal.distance.max_orientation_mrad,
    }


def conditioning(found) -> list[dict]:
    """The pairs of rows whose axes are nearly parallel and whose exact d are long."""
    return [
        {
            "rows": list(c.rows),
            "joints": list(c.joints),
            "angle_rad": c.angle,
            "normal_distance_m": c.distance,
            "d_per_urad_m": c.d_per_urad,
        }
        for c in found
    ]


def dynamics_verification(rep) -> dict:
    return {
        "samples": rep.samples,
        "seed": rep.seed,
        "max_torque": rep.max_torque,
        "mean_torque": rep.mean_torque,
        "gravity": list(rep.gravity),
        "tolerance": rep.tolerance,
        "passed": rep.passed,
    }


def verification(rep) -> dict | None:
    if rep is None:
        return None
    return {
        "samples": rep.samples,
        "seed": rep.seed,
        "max_position_mm": rep.max_position_mm,
        "mean_position_mm": rep.mean_position_mm,
        "max_orientation_mrad": rep.max_orientation_mrad,
        "mean_orientation_mrad": rep.mean_orientation_mrad,
        "tolerance_m": rep.tolerance_position,
        "tolerance_rad": rep.tolerance_orientation,
        "passed": rep.passed,
    }


def dumps(doc) -> str:
    """Indented JSON with every list of numbers (matrix rows, qlim) kept on one line.

    The text of ``dumps_reference`` (json.dumps with indent=2, then each list of numbers joined
    onto its line), written in one pass: json's indenting encoder is its pure-Python one, about
    half the cost of a batch file's JSON (tests/test_json_dumps.py compares the two). Anything
    but dicts with string keys, lists, strings, numbers, booleans and None goes the reference way.
    """
    parts: list[str] = []
    try:
        _emit(doc, "\n", parts)
    except _Unusual:
        return dumps_reference(doc)
    return "".join(parts)


def dumps_reference(doc) -> str:
    """What ``dumps`` writes, by json.dumps and a rewrite of its number lists."""
    text = json.dumps(doc, indent=2, ensure_ascii=False)
    return _NUMBER_LIST.sub(lambda m: "[" + ", ".join(m.group(1).split()).replace(",,", ",") + "]", text)


# A list that json.dumps spread over lines: a string never holds a raw line break (json escapes
# it), so a name that looks like a list of numbers is never touched. Each number is followed
# by its comma or the list's end, so a long run of digits is never split in many ways (the
# pattern with an optional comma took exponential time on 30 digits before a non-number).
_NUMBER_LIST = re.compile(r"\[\n\s*(-?[0-9][0-9.eE+-]*(?:,\s*-?[0-9][0-9.eE+-]*)*)\s*\]")


class _Unusual(Exception):
    """A value ``_emit`` leaves to json itself."""


_string = json.encoder.encode_basestring  # ensure_ascii=False's encoder (the C one where built)
_INF = float("inf")


def _number(value) -> str | None:
    """A number as json writes it, or None for anything else (bool is not a number here)."""
    kind = type(value)
    if kind is float or (kind is not bool and isinstance(value, float)):
        if value != value or value in (_INF, -_INF):
            return "NaN" if value != value else ("Infinity" if value > 0 else "-Infinity")
        return float.__repr__(value)
    if kind is int:
        return int.__repr__(value)
    return None


def _emit(value, newline: str, parts: list[str]) -> None:
    """``value`` as ``json.dumps(indent=2)`` writes it at the indent ``newline`` carries."""
    if isinstance(value, str):
        parts.append(_string(value))
    elif value is None:
        parts.append("null")
    elif value is True:
        parts.append("true")
    elif value is False:
        parts.append("false")
    elif isinstance(value, dict):
        if not value:
            parts.append("{}")
            return
        inner = newline + "  "
        parts.append("{")
        first = True
        for key, item in value.items():
            if type(key) is not str:
                raise _Unusual
            parts.append(inner if first else "," + inner)
            first = False
            parts.append(_string(key))
            parts.append(": ")
            _emit(item, inner, parts)
        parts.append(newline + "}")
    elif isinstance(value, (list, tuple)):
        if not value:
            parts.append("[]")
            return
        numbers = [_number(v) for v in value]
        # A finite number's text is what the rewrite joins; NaN and the infinities it leaves.
        if all(n is not None and n[-1].isdigit() for n in numbers):
            parts.append("[" + ", ".join(numbers) + "]")  # type: ignore[arg-type]
            return
        inner = newline + "  "
        parts.append("[")
        for i, item in enumerate(value):
            parts.append(inner if i == 0 else "," + inner)
            _emit(item, inner, parts)
        parts.append(newline + "]")
    else:
        text = _number(value)
        if text is None:
            raise _Unusual
        parts.append(text)


def render(conv, command: str | None = None) -> str:
    return dumps(document(conv)) + "\n"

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
    """Indented JSON with every list of numbers (matrix rows, qlim) kept on one line."""
    text = json.dumps(doc, indent=2, ensure_ascii=False)
    return _NUMBER_LIST.sub(lambda m: "[" + ", ".join(m.group(1).split()).replace(",,", ",") + "]", text)


# A list that json.dumps spread over lines: a string never holds a raw line break (json escapes
# it), so a name that looks like a list of numbers is never touched.
_NUMBER_LIST = re.compile(r"\[\n\s*((?:-?[0-9][0-9.eE+-]*,?\s*)+)\]")


def render(conv, command: str | None = None) -> str:
    return dumps(document(conv)) + "\n"

"""A calibration as the JSON ``calibration`` block and as summary lines for the terminal."""

from __future__ import annotations

import numpy as np


def _matrix(t) -> list[list[float]]:
    return [[float(v) for v in row] for row in np.asarray(t)]


def _errors(e) -> dict:
    return {"rms_mm": e.rms_mm, "max_mm": e.max_mm, "rms_mrad": e.rms_mrad, "max_mrad": e.max_mrad}


def block(result) -> dict:
    """The ``calibration`` block of the JSON (docs/json-format.md, docs/calibration.md)."""
    model = result.model
    parameters = []
    for k, std in zip(result.identified, result.std, strict=True):
        p = model.parameters[k]
        parameters.append({"name": p.name, "value": float(result.x[k]), "std": float(std), "unit": p.unit})
    return {
        "measurement_frame": _matrix(model.frame(result.x)),
        "marker": _matrix(model.reported_marker(result.x)),
        "poses": result.poses,
        "before": _errors(result.before),
        "after": {**_errors(result.after), "outliers": list(result.outliers)},
        "validation": result.validation,
        "parameters": parameters,
        "unidentifiable": [
            {"name": model.parameters[k].name, "reason": reason} for k, reason in result.unidentifiable
        ],
        "condition": result.condition,
    }


def _pair(mm: float, mrad: float | None) -> str:
    return f"{mm:.4g} mm" + ("" if mrad is None else f", {mrad:.4g} mrad")


def lines(result, log) -> list[str]:
    """The summary a calibration prints on stderr."""
    kind = "points" if log.points else "poses"
    b, a = result.before, result.after
    out = [
        f"calibrated from {result.poses} {kind} ({log.path}): "
        f"{len(result.identified)} parameters identified, "
        f"{len(result.unidentifiable)} held at nominal; condition number {result.condition:.3g}",
        f"  before: RMS {_pair(b.rms_mm, b.rms_mrad)}; max {_pair(b.max_mm, b.max_mrad)}",
        f"  after:  RMS {_pair(a.rms_mm, a.rms_mrad)}; max {_pair(a.max_mm, a.max_mrad)}",
    ]
    v = result.validation
    if v is not None:
        out.append(
            f"  held out ({v['method']}): RMS {_pair(v['rms_mm'], v['rms_mrad'])}; "
            f"max {_pair(v['max_mm'], v['max_mrad'])}"
        )
    for o in result.outliers:
        rot = "" if "orientation_mrad" not in o else f", {o['orientation_mrad']:.4g} mrad"
        out.append(f"  outlier: {log.path}:{o['line']}: {o['position_mm']:.4g} mm{rot} after the fit")
    if log.points:
        out.append(
            "  points carry no orientation: the marker's orientation is unidentifiable (held at nominal)"
        )
    out.extend(f"notice: {n}" for n in result.notices)
    return out

"""A known measurement frame or marker, as given on the command line.

``x,y,z`` (m; a point, or a frame without rotation), ``x,y,z,roll,pitch,yaw`` (m and rad, the
URDF's rpy), or a JSON file holding a 4x4 matrix (or an object with that matrix under
``measurement_frame`` / ``marker``, as the calibration block writes them).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from baxter_dh_cli.errors import InputError
from baxter_dh_cli.model import transforms as tf


def parse(text: str, option: str) -> np.ndarray:
    """A 4x4 rigid transform from ``text``; InputError naming ``option`` otherwise."""
    if text.lower().endswith(".json") or (Path(text).is_file() and not _numbers(text)):
        return _from_json(text, option)
    values = _numbers(text)
    if values is None or len(values) not in (3, 6) or not all(math.isfinite(v) for v in values):
        raise InputError(
            f"{option} {text}: expected x,y,z or x,y,z,roll,pitch,yaw (m, rad), "
            f"or a JSON file with a 4x4 matrix"
        )
    rpy = values[3:] if len(values) == 6 else [0.0, 0.0, 0.0]
    return tf.origin(values[:3], rpy)


def _numbers(text: str) -> list[float] | None:
    try:
        return [float(v) for v in text.replace(" ", "").split(",") if v]
    except ValueError:
        return None


def _from_json(path: str, option: str) -> np.ndarray:
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as e:
        raise InputError(f"{option} {path}: cannot read it ({e.strerror})") from None
    except ValueError as e:
        raise InputError(f"{option} {path}: not JSON ({e})") from None
    key = option.lstrip("-").replace("-", "_")
    if isinstance(data, dict):
        data = (
            data.get("calibration", data).get(key)
            if isinstance(data.get("calibration", data), dict)
            else None
        )
    return rigid(data, f"{option} {path}")


def rigid(value, where: str) -> np.ndarray:
    """A 4x4 list of numbers checked to be a rigid transform."""
    try:
        m = np.array(value, dtype=float)
    except (TypeError, ValueError):
        m = np.zeros(0)
    if m.shape != (4, 4) or not np.isfinite(m).all():
        raise InputError(f"{where}: expected a 4x4 matrix of numbers")
    r = m[:3, :3]
    if (
        not np.allclose(m[3], (0, 0, 0, 1))
        or not np.allclose(r @ r.T, np.eye(3), atol=1e-6)
        or np.linalg.det(r) < 0
    ):
        raise InputError(
            f"{where}: not a rigid transform (the rotation is not a rotation, or the last row is not 0 0 0 1)"
        )
    return m

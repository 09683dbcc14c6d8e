"""Configurations to compare on, and the CSV files that carry joint angles and measured poses.

Joint-angle CSV (``--trajectory FILE.csv``, and the joint columns of ``--measured``):

- one row per configuration; a header names the columns; blank lines and lines starting with
  ``#`` are skipped; comma-separated;
- joint columns are named by the chain's joint names (``left_s0``, any order) or by their index
  in the chain's variables (``q1`` .. ``qn``); every variable needs a column;
- units: radians, unless the column says otherwise: ``left_s0_deg``, ``q1_deg``, ``q1 [deg]``,
  ``q1 (deg)`` are degrees (``_rad``/``[rad]`` radians, ``_mrad`` milliradians);
- ``t``, ``time``, ``stamp``, ``index``, ``sample`` (with any unit) are ignored.

Measured poses (``--measured``) add the pose of the chain's tip link: ``x y z`` (metres; ``x_mm``,
``x [mm]`` millimetres) and either ``roll pitch yaw`` (radians; ``_deg``, ``_mrad``), read as the
URDF's rpy, R = Rz(yaw)·Ry(pitch)·Rx(roll), or a unit quaternion ``qx qy qz qw`` (as ROS
publishes Baxter's endpoint state).
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass

import numpy as np

from baxter_dh_cli.errors import InputError
from baxter_dh_cli.model import transforms as tf
from baxter_dh_cli.model import verify
from baxter_dh_cli.tables.read import csv_lines, number_cell, text_file

JOINT_ORDER = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
# Baxter's own tuck / untuck targets (tuck_arms.py), rad, in JOINT_ORDER.
POSES = {
    "tuck": {
        "left": (-1.0, -2.07, 3.0, 2.55, 0.0, 0.01, 0.0),
        "right": (1.0, -2.07, -3.0, 2.55, -0.0, 0.01, 0.0),
    },
    "untuck": {
        "left": (-0.08, -1.0, -1.19, 1.94, 0.67, 1.03, -0.50),
        "right": (0.08, -1.0, 1.19, 1.94, -0.67, 1.03, 0.50),
    },
}
ANGLE_UNITS = {"rad": 1.0, "deg": math.pi / 180.0, "mrad": 1e-3}
LENGTH_UNITS = {"m": 1.0, "mm": 1e-3}
IGNORED = ("t", "time", "stamp", "index", "sample")
POSE_COLUMNS = {"x", "y", "z", "roll", "pitch", "yaw", "qx", "qy", "qz", "qw"}
_UNIT = re.compile(r"^(?P<name>.*?)(?:_(?P<u1>[a-z]+)|\s*[\[(]\s*(?P<u2>[a-z]+)\s*[\])])$", re.IGNORECASE)


@dataclass(frozen=True, slots=True)
class Measured:
    """Joint angles (rad, chain variables) and measured tip poses (4x4) of the same rows."""

    q: np.ndarray
    poses: np.ndarray
    lines: tuple[int, ...]  # the CSV line of each row
    orientation: bool = True  # False: points alone (``points=True``, no orientation columns)


def random(chain, samples: int, seed: int = 0) -> np.ndarray:
    """``samples`` uniform random configurations within the chain's limits (independent variables)."""
    return verify.configurations(chain, samples, seed)[1:]  # as convert's, without the zero pose


def baxter_pose(name: str, variables, side: str | None) -> np.ndarray:
    """Baxter's ``tuck`` or ``untuck`` target mapped onto the chain's variables."""
    if name not in POSES:
        raise InputError(f"unknown pose '{name}'; known: {', '.join(POSES)}")
    if side is None:
        raise InputError(f"'{name}' is a pose of Baxter's arms: use --chain left or --chain right")
    targets = dict(zip((f"{side}_{j}" for j in JOINT_ORDER), POSES[name][side], strict=True))
    missing = [v for v in variables if v not in targets]
    if missing or len(variables) != len(targets):
        raise InputError(
            f"'{name}' is a pose of Baxter's {side} arm ({', '.join(targets)}); "
            f"this chain's joints are {', '.join(variables)}"
        )
    return np.array([targets[v] for v in variables])


def tuck_untuck(variables, side: str | None, steps: int = 50) -> np.ndarray:
    """tuck -> untuck -> tuck, linear in joint space, ``steps`` intervals per segment (2·steps + 1 rows)."""
    if steps < 1:
        raise InputError("--steps must be at least 1")
    tuck, untuck = baxter_pose("tuck", variables, side), baxter_pose("untuck", variables, side)
    s = np.linspace(0.0, 1.0, steps + 1)[:, None]
    out = (1 - s) * tuck + s * untuck
    back = (1 - s[1:]) * untuck + s[1:] * tuck
    return np.vstack([out, back])


def parse_q(text: str, variables, side: str | None, degrees: bool = False, named=None) -> np.ndarray:
    """``zero``, a named pose (``named``: an SRDF's, name -> values in ``variables`` order; then
    Baxter's ``tuck``, ``untuck``) or comma-separated values for every chain variable."""
    text = text.strip()
    named = dict(named or {})
    if text == "zero":
        return np.zeros(len(variables))
    if text in named:
        return np.array(named[text], dtype=float)
    if text in POSES:
        return baxter_pose(text, variables, side)
    try:
        values = [float(v) for v in text.replace(" ", ",").split(",") if v]
    except ValueError:
        known = ", ".join(known_poses(named, side))
        raise InputError(f"--pose {text}: expected {known} or {len(variables)} numbers q1,...,qn") from None
    for i, v in enumerate(values, 1):  # as a table's numbers: finite, within 1e6
        number_cell(repr(v), f"--pose {text}: q{i}")
    if len(values) != len(variables):
        raise InputError(f"--pose {text}: {len(values)} values, the chain has {len(variables)} joints")
    q = np.array(values)
    return np.deg2rad(q) if degrees else q


def known_poses(named, side: str | None) -> list[str]:
    """The pose names --pose takes for a chain: zero, its SRDF's, and Baxter's built-in ones
    (listed for a Baxter arm, or where no SRDF names any)."""
    names = ["zero", *named]
    if side is not None or not named:
        names += [p for p in POSES if p not in named]
    return names


def through(names, variables, side: str | None, steps: int = 50, named=None) -> np.ndarray:
    """Linear in joint space through the named poses, ``steps`` intervals per segment."""
    if steps < 1:
        raise InputError("--steps must be at least 1")
    points = [parse_q(name, variables, side, named=named) for name in names]
    s = np.linspace(0.0, 1.0, steps + 1)[:, None]
    rows = [points[0][None, :]]
    for a, b in zip(points, points[1:], strict=False):
        rows.append(((1 - s) * a + s * b)[1:])
    return np.vstack(rows)


# --- CSV ------------------------------------------------------------------------------


def _records(path) -> tuple[list[tuple[int, str]], list[tuple[int, list[str]]]]:
    """(header cells with column index, [(line, cells)]) of a CSV file, comments skipped."""
    lines = csv_lines(text_file(path))
    if not lines:
        raise InputError(f"{path}: the file is empty")
    parsed = [(n, next(csv.reader(io.StringIO(line)))) for n, line in lines]
    header_line, header = parsed[0]
    if not parsed[1:]:
        raise InputError(f"{path}:{header_line}: a header and no rows")
    for n, cells in parsed[1:]:
        if len(cells) != len(header):
            raise InputError(f"{path}:{n}: {len(cells)} cells, the header has {len(header)}")
    return [(header_line, h.strip()) for h in header], parsed[1:]


def _split_unit(column: str) -> tuple[str, str | None]:
    m = _UNIT.match(column)
    if m is None or not m.group("name"):
        return column, None
    unit = (m.group("u1") or m.group("u2")).lower()
    return m.group("name").strip(), unit


class _Header:
    """Columns of a joint-angle / measured-pose CSV: what each one is and its unit factor."""

    def __init__(self, path, header, variables, pose: bool, points: bool = False):
        self.path = path
        self.joints: dict[str, tuple[int, float]] = {}
        self.pose: dict[str, tuple[int, float]] = {}
        index_names = {f"q{i + 1}": v for i, v in enumerate(variables)}
        styles = set()
        # Joints named like pose columns (a gantry's x, y, z): with q1..qn naming the joints,
        # those names are the pose's.
        by_index = pose and any(
            raw.strip().lower() in index_names or _split_unit(raw)[0].lower() in index_names
            for _, raw in header
        )
        for col, (line, raw) in enumerate(header):
            where = f"{path}:{line}: column {raw!r}"
            name, unit = raw, None
            if raw not in variables and raw.lower() not in index_names:
                name, unit = _split_unit(raw)
            as_pose = by_index and (
                raw.lower() in POSE_COLUMNS or _split_unit(raw)[0].lower() in POSE_COLUMNS
            )
            if as_pose:
                name, unit = (raw, None) if raw.lower() in POSE_COLUMNS else _split_unit(raw)
            key = name.lower()
            if not as_pose and (name in variables or key in index_names):
                var = name if name in variables else index_names[key]
                styles.add("names" if name in variables else "q-index")
                self._put(self.joints, var, col, _factor(unit, ANGLE_UNITS, "rad", where), where)
            elif key in IGNORED:
                continue
            elif pose and key in ("x", "y", "z"):
                self._put(self.pose, key, col, _factor(unit, LENGTH_UNITS, "m", where), where)
            elif pose and key in ("roll", "pitch", "yaw"):
                self._put(self.pose, key, col, _factor(unit, ANGLE_UNITS, "rad", where), where)
            elif pose and key in ("qx", "qy", "qz", "qw") and unit is None:
                self._put(self.pose, key, col, 1.0, where)
            else:
                expected = f"{', '.join(variables)} or q1..q{len(variables)}"
                if pose:
                    expected += "; x y z with m|mm; roll pitch yaw with rad|deg|mrad or qx qy qz qw"
                raise InputError(
                    f"{where}: unknown column (expected {expected}; ignored: {', '.join(IGNORED)})"
                )
        first = header[0][0]
        if len(styles) > 1:
            raise InputError(
                f"{path}:{first}: name the joint columns either by joint name or as q1..qn, not both"
            )
        missing = [v for v in variables if v not in self.joints]
        if missing:
            raise InputError(
                f"{path}:{first}: no column for joint {missing[0]} (or q{variables.index(missing[0]) + 1})"
            )
        if pose:
            need = [k for k in ("x", "y", "z") if k not in self.pose]
            rpy = [k for k in ("roll", "pitch", "yaw") if k in self.pose]
            quat = [k for k in ("qx", "qy", "qz", "qw") if k in self.pose]
            if need:
                raise InputError(f"{path}:{first}: no column '{need[0]}' for the measured position")
            if rpy and quat:
                raise InputError(
                    f"{path}:{first}: give the orientation as roll pitch yaw or as qx qy qz qw, not both"
                )
            self.orientation = bool(rpy or quat)
            if len(rpy) != 3 and len(quat) != 4 and not (points and not self.orientation):
                raise InputError(
                    f"{path}:{first}: the measured orientation needs roll pitch yaw or qx qy qz qw"
                )
            self.quaternion = bool(quat)

    @staticmethod
    def _put(table, key, col, factor, where):
        if key in table:
            raise InputError(f"{where}: a second column for {key}")
        table[key] = (col, factor)


def _factor(unit: str | None, units: dict[str, float], default: str, where: str) -> float:
    if unit is None:
        return units[default]
    if unit not in units:
        raise InputError(f"{where}: unknown unit '{unit}' (use {', '.join(units)})")
    return units[unit]


def _values(path, rows, columns: dict[str, tuple[int, float]], order) -> np.ndarray:
    out = np.empty((len(rows), len(order)))
    for r, (line, cells) in enumerate(rows):
        for c, key in enumerate(order):
            col, factor = columns[key]
            out[r, c] = number_cell(cells[col].strip(), f"{path}:{line}: {key}") * factor
    return out


def read_joints(path, variables) -> np.ndarray:
    """Joint angles (rad) of the chain's variables, one row per CSV row."""
    variables = list(variables)
    header, rows = _records(path)
    h = _Header(path, header, variables, pose=False)
    return _values(path, rows, h.joints, variables)


def read_measured(path, variables, points: bool = False) -> Measured:
    """Joint angles (rad) and measured tip poses (4x4, m) of every CSV row.

    ``points``: the orientation columns may be left out (points alone: the rotations are then
    the identity, and ``orientation`` False).
    """
    variables = list(variables)
    header, rows = _records(path)
    h = _Header(path, header, variables, pose=True, points=points)
    q = _values(path, rows, h.joints, variables)
    xyz = _values(path, rows, h.pose, ("x", "y", "z"))
    if not h.orientation:
        poses = np.broadcast_to(np.eye(4), (len(rows), 4, 4)).copy()
        poses[:, :3, 3] = xyz
        return Measured(q, poses, tuple(line for line, _ in rows), orientation=False)
    if h.quaternion:
        quat = _values(path, rows, h.pose, ("qx", "qy", "qz", "qw"))
        norm = np.linalg.norm(quat, axis=1)
        bad = np.flatnonzero(np.abs(norm - 1.0) > 1e-3)
        if bad.size:
            raise InputError(
                f"{path}:{rows[bad[0]][0]}: quaternion norm {norm[bad[0]]:.6g}, expected 1: not a rotation"
            )
        rot = quaternion_matrix(quat / norm[:, None])
    else:
        rpy = _values(path, rows, h.pose, ("roll", "pitch", "yaw"))
        rot = tf.rotz(rpy[:, 2]) @ tf.roty(rpy[:, 1]) @ tf.rotx(rpy[:, 0])
    poses = np.array(rot)
    poses[:, :3, 3] = xyz
    return Measured(q, poses, tuple(line for line, _ in rows))


def quaternion_matrix(quat: np.ndarray) -> np.ndarray:
    """4x4 rotations of unit quaternions (..., 4) in ROS order x, y, z, w."""
    x, y, z, w = np.moveaxis(np.asarray(quat, dtype=float), -1, 0)
    t = np.zeros(x.shape + (4, 4))
    t[..., 0, 0], t[..., 0, 1], t[..., 0, 2] = (
        1 - 2 * (y * y + z * z),
        2 * (x * y - z * w),
        2 * (x * z + y * w),
    )
    t[..., 1, 0], t[..., 1, 1], t[..., 1, 2] = (
        2 * (x * y + z * w),
        1 - 2 * (x * x + z * z),
        2 * (y * z - x * w),
    )
    t[..., 2, 0], t[..., 2, 1], t[..., 2, 2] = (
        2 * (x * z - y * w),
        2 * (y * z + x * w),
        1 - 2 * (x * x + y * y),
    )
    t[..., 3, 3] = 1.0
    return t

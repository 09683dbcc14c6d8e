"""Read a DH table in the tool's own JSON (``baxter-dh/1``) or CSV format into a ``dh.DHModel``.

JSON carries everything: convention, base, tool, base and tip link, mimic joints. CSV holds only
the rows, so a CSV table takes its convention from the caller and its ``base``, ``tool``,
``base_link`` and ``tip_link`` from ``like`` (``compare`` passes the DH model the tool derives
from the URDF for the same chain and convention), so that the tool's own CSV compared with its
URDF gives zero; without ``like`` they are the identity and empty names.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import numpy as np

from baxter_dh_cli.errors import InputError
from baxter_dh_cli.model import dh
from baxter_dh_cli.model import transforms as tf
from baxter_dh_cli.model.chain import MAX_COUPLING, Mimic
from baxter_dh_cli.source.urdfcheck import MAX_GEOMETRY

FORMAT = "baxter-dh/1"
CSV_REQUIRED = ("joint", "type", "theta", "d", "a", "alpha", "offset")
CSV_OPTIONAL = ("qlim_lower", "qlim_upper", "mimic_joint", "mimic_multiplier", "mimic_offset")
TYPES = ("revolute", "prismatic")
# A table's numbers are held to the URDF reader's limits: lengths (d, a, a prismatic offset,
# base and tool) and angles beyond MAX_GEOMETRY (1e6 m, rad) describe no robot and overflow
# the forward kinematics (1e308 gives inf and NaN); so do mimic couplings beyond MAX_COUPLING.
# A qlim bound beyond MAX_GEOMETRY is refused too: a table writes no limit as null or empty.
MAX_VALUE = MAX_GEOMETRY


def read(path: str | Path, convention: str = "standard", like: dh.DHModel | None = None) -> dh.DHModel:
    """The table in ``path``: JSON if it ends in .json (or starts with '{'), CSV otherwise."""
    text = text_file(path)
    if str(path).lower().endswith(".json") or text.lstrip().startswith("{"):
        return from_json(text, str(path))
    return from_csv(text, str(path), convention, like)


def text_file(path) -> str:
    """A table or joint-angle file as text: a regular file, read as every input is, UTF-8."""
    from baxter_dh_cli.source.reading import read_bytes

    data = read_bytes(path)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise InputError(f"{path}: not UTF-8 text (byte {e.start})") from None


def csv_lines(text: str) -> list[tuple[int, str]]:
    """(line number, line) of a CSV text's rows: blank lines and ``#`` comments left out."""
    return [
        (n, line)
        for n, line in enumerate(text.splitlines(), 1)
        if line.strip() and not line.lstrip().startswith("#")
    ]


def csv_records(text: str) -> list[tuple[int, list[str]]]:
    """(line number, cells) of a CSV text's records, as the csv module reads them: a quoted
    cell may hold line breaks (a name from a description may), blank lines and lines starting
    with ``#`` between records are left out."""
    lines = io.StringIO(text, newline="")
    state = {"line": 0, "start": True, "first": 0}

    def feed():
        for line in lines:
            state["line"] += 1
            if state["start"] and (not line.strip() or line.lstrip().startswith("#")):
                continue
            if state["start"]:
                state["first"], state["start"] = state["line"], False
            yield line

    records = []
    try:
        for cells in csv.reader(feed()):
            records.append((state["first"], cells))
            state["start"] = True
    except csv.Error as e:
        raise InputError(f"{state['line']}: {e}") from None
    return records


def csv_name(cell: str) -> str:
    """A name cell as the CSV export writes it (escape.csv_name): after a leading ' the name,
    verbatim; otherwise the cell without surrounding whitespace."""
    text = cell.lstrip()
    return text[1:] if text.startswith("'") else cell.strip()


def from_json(text: str, label: str = "<json>") -> dh.DHModel:
    """A ``baxter-dh/1`` document as a DHModel."""
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as e:
        raise InputError(f"{label}:{e.lineno}: not JSON: {e.msg}") from None
    except RecursionError:  # the decoder recurses per nested array or object
        raise InputError(f"{label}: JSON nested too deeply for a baxter-dh/1 document") from None
    if not isinstance(doc, dict):
        raise InputError(f"{label}: expected a JSON object (a baxter-dh/1 document)")
    if doc.get("format") != FORMAT:
        raise InputError(f"{label}: 'format' is {doc.get('format')!r}, expected '{FORMAT}'")
    convention = doc.get("convention")
    if convention not in dh.CONVENTIONS:
        raise InputError(f"{label}: 'convention' must be standard or modified, not {convention!r}")
    joints = doc.get("joints")
    if not isinstance(joints, list) or not joints:
        raise InputError(f"{label}: 'joints' must be a non-empty list")
    rows = []
    for i, item in enumerate(joints):
        where = f"{label}: joints[{i}]"
        if not isinstance(item, dict):
            raise InputError(f"{where}: expected an object")
        kind = item.get("type")
        if kind not in TYPES:
            raise InputError(f"{where}: 'type' must be revolute or prismatic, not {kind!r}")
        values = {
            key: _number(item.get(key), f"{where}.{key}") for key in ("theta", "d", "a", "alpha", "offset")
        }
        qlim = item.get("qlim")
        if qlim is not None:
            if not isinstance(qlim, list) or len(qlim) != 2:
                raise InputError(f"{where}.qlim: expected [lower, upper] or null")
            qlim = _qlim(
                _number(qlim[0], f"{where}.qlim[0]"), _number(qlim[1], f"{where}.qlim[1]"), f"{where}.qlim"
            )
        mimic = item.get("mimic")
        if mimic is not None:
            if not isinstance(mimic, dict) or not isinstance(mimic.get("joint"), str):
                raise InputError(f"{where}.mimic: expected {{'joint', 'multiplier', 'offset'}}")
            mimic = Mimic(
                mimic["joint"],
                _number(mimic.get("multiplier", 1.0), f"{where}.mimic.multiplier", MAX_COUPLING),
                _number(mimic.get("offset", 0.0), f"{where}.mimic.offset", MAX_COUPLING),
            )
        name = item.get("name")
        if not isinstance(name, str) or not name:
            raise InputError(f"{where}: 'name' must be a non-empty string")
        rows.append(dh.DHRow(name, kind, qlim=qlim, mimic=mimic, **values))
    base = _matrix(doc.get("base"), f"{label}: base")
    tool = _matrix(doc.get("tool"), f"{label}: tool")
    variables = doc.get("variables")
    if variables is None:
        variables = [r.joint for r in rows if r.mimic is None]  # as Chain.variables
    return dh.DHModel(
        robot=str(doc.get("robot") or ""),
        convention=convention,
        base_link=str(doc.get("base_link") or ""),
        tip_link=str(doc.get("tip_link") or ""),
        rows=tuple(rows),
        base=base,
        tool=tool,
        variables=tuple(variables),
    )


def from_csv(
    text: str, label: str = "<csv>", convention: str = "standard", like: dh.DHModel | None = None
) -> dh.DHModel:
    """A CSV table (``joint,type,theta,d,a,alpha,offset[,qlim_lower,qlim_upper]``) as a DHModel."""
    if convention not in dh.CONVENTIONS:
        raise InputError(f"{label}: convention must be standard or modified, not {convention!r}")
    try:
        lines = csv_records(text)
    except InputError as e:
        raise InputError(f"{label}:{e}") from None
    if not lines:
        raise InputError(f"{label}: the file is empty")
    header = [h.strip() for h in lines[0][1]]
    missing = [c for c in CSV_REQUIRED if c not in header]
    if missing:
        raise InputError(
            f"{label}:{lines[0][0]}: header lacks {', '.join(missing)} "
            f"(expected {','.join(CSV_REQUIRED + CSV_OPTIONAL)})"
        )
    unknown = [c for c in header if c not in CSV_REQUIRED + CSV_OPTIONAL]
    if unknown:
        raise InputError(f"{label}:{lines[0][0]}: unknown column {unknown[0]!r}")
    rows = []
    for lineno, cells in lines[1:]:
        if len(cells) != len(header):
            raise InputError(f"{label}:{lineno}: {len(cells)} cells, the header has {len(header)}")
        cell = dict(zip(header, (c.strip() for c in cells), strict=True))
        raw = dict(zip(header, cells, strict=True))
        for key in ("joint", "mimic_joint"):
            if key in raw:
                cell[key] = csv_name(raw[key])
        if cell["type"] not in TYPES:
            raise InputError(f"{label}:{lineno}: type must be revolute or prismatic, not {cell['type']!r}")
        values = {
            k: number_cell(cell[k], f"{label}:{lineno}: column '{k}'")
            for k in ("theta", "d", "a", "alpha", "offset")
        }
        lo, hi = cell.get("qlim_lower", ""), cell.get("qlim_upper", "")
        qlim = None
        if lo or hi:
            qlim = _qlim(
                number_cell(lo, f"{label}:{lineno}: column 'qlim_lower'"),
                number_cell(hi, f"{label}:{lineno}: column 'qlim_upper'"),
                f"{label}:{lineno}: columns 'qlim_lower', 'qlim_upper'",
            )
        if not cell["joint"]:
            raise InputError(f"{label}:{lineno}: empty joint name")
        mimic = None
        if cell.get("mimic_joint"):
            mimic = Mimic(
                cell["mimic_joint"],
                number_cell(
                    cell.get("mimic_multiplier") or "1",
                    f"{label}:{lineno}: column 'mimic_multiplier'",
                    MAX_COUPLING,
                ),
                number_cell(
                    cell.get("mimic_offset") or "0", f"{label}:{lineno}: column 'mimic_offset'", MAX_COUPLING
                ),
            )
        elif like is not None and "mimic_joint" not in header:
            # an older CSV without mimic columns: the URDF model's row of the same name has it
            mimic = {r.joint: r.mimic for r in like.rows}.get(cell["joint"])
        rows.append(dh.DHRow(cell["joint"], cell["type"], qlim=qlim, mimic=mimic, **values))
    if not rows:
        raise InputError(f"{label}: no rows after the header")
    names = [r.joint for r in rows]
    if like is not None and names == list(like.joint_names):
        variables = like.variables
    else:
        variables = tuple(r.joint for r in rows if r.mimic is None)  # as Chain.variables
    return dh.DHModel(
        robot=like.robot if like is not None else "",
        convention=convention,
        base_link=like.base_link if like is not None else "",
        tip_link=like.tip_link if like is not None else "",
        rows=tuple(rows),
        base=tf.frozen(like.base if like is not None else np.eye(4)),
        tool=tf.frozen(like.tool if like is not None else np.eye(4)),
        variables=tuple(variables),
    )


def _number(value, where: str, limit: float | None = MAX_VALUE) -> float:
    """A JSON number, finite and at most ``limit`` in magnitude; InputError naming ``where``."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(f"{where}: expected a finite number, not {value!r}")
    return _in_range(float(value), where, limit)


def number_cell(text: str, where: str, limit: float | None = MAX_VALUE) -> float:
    """A CSV cell as a finite number, at most ``limit`` in magnitude (None: any finite number);
    InputError naming ``where`` if it is not one."""
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{where}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise InputError(f"{where}: {text!r} is not a finite number")
    return _in_range(value, where, limit)


def _in_range(value: float, where: str, limit: float | None) -> float:
    if limit is not None and abs(value) > limit:
        raise InputError(f"{where}: {value:g} is out of range (more than {limit:g} in magnitude)")
    return value


def _qlim(lower: float, upper: float, where: str) -> tuple[float, float]:
    if lower > upper:
        raise InputError(
            f"{where}: lower {lower:g} is above upper {upper:g} (no limit is written null or empty)"
        )
    return (lower, upper)


def _matrix(value, where: str) -> np.ndarray:
    if (
        not isinstance(value, list)
        or len(value) != 4
        or any(not isinstance(r, list) or len(r) != 4 for r in value)
    ):
        raise InputError(f"{where}: expected a 4x4 matrix (4 lists of 4 numbers)")
    m = np.array([[_number(v, where) for v in r] for r in value])
    if not np.allclose(m[3], (0, 0, 0, 1)) or not np.allclose(m[:3, :3] @ m[:3, :3].T, np.eye(3), atol=1e-6):
        raise InputError(f"{where}: not a rigid transform (rotation not orthonormal or last row not 0 0 0 1)")
    return tf.frozen(m)


def inertials_from_json(text: str, label: str = "<json>") -> tuple | None:
    """The rows' mass properties of a ``baxter-dh/1`` document: per joint an inertia.Inertial
    (``m``, ``r``, ``I`` in DH frame i) or None where the row has none; None for a table
    without any. ``from_json`` has checked the rest of the document."""
    from baxter_dh_cli.model.inertia import Inertial

    joints = json.loads(text).get("joints") or []
    if not any(isinstance(item, dict) and "m" in item for item in joints):
        return None
    out = []
    for i, item in enumerate(joints):
        where = f"{label}: joints[{i}]"
        if "m" not in item:
            out.append(None)
            continue
        m = _number(item.get("m"), f"{where}.m")
        if m < 0:
            raise InputError(f"{where}.m: a mass is not negative, not {m!r}")
        r, inertia = item.get("r"), item.get("I")
        if not isinstance(r, list) or len(r) != 3:
            raise InputError(f"{where}.r: expected [x, y, z], the centre of mass in DH frame {i + 1}")
        if (
            not isinstance(inertia, list)
            or len(inertia) != 3
            or any(not isinstance(row, list) or len(row) != 3 for row in inertia)
        ):
            raise InputError(f"{where}.I: expected a 3x3 matrix (3 lists of 3 numbers)")
        tensor = np.array([[_number(v, f"{where}.I") for v in row] for row in inertia])
        if not np.allclose(tensor, tensor.T, rtol=0, atol=1e-12):
            raise InputError(f"{where}.I: not symmetric")
        out.append(Inertial(m, np.array([_number(v, f"{where}.r") for v in r]), tensor))
    return tuple(out)

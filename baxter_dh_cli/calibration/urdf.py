"""The corrected description: the input URDF (xacro expanded) with the chain's joint origins
replaced by the calibrated ones, every other byte as it was.

Each moving joint's ``<origin>`` becomes origin · C · Z(Δq): its correction and its encoder
zero folded into the rotation (a prismatic joint's into the translation); the fixed joint that
ends the chain at the tip takes the tail's correction (where the tip is the last joint's child,
the calibration's marker carries it). The measurement frame
and the marker are not part of a robot description: they stay in the calibration block.

An ``<axis>`` not of unit length is written as the unit vector the tool reads (URDF readers
differ on those: yourdfpy moves a prismatic joint by q times the written length), so every
reader predicts what the table does.
"""

from __future__ import annotations

import re
from xml.sax.saxutils import escape, quoteattr

import numpy as np

from baxter_dh_cli.errors import CalibrationError
from baxter_dh_cli.model import chain as chain_mod
from baxter_dh_cli.model import transforms as tf


def origins(urdf, model, x) -> dict[str, np.ndarray]:
    """joint name -> its calibrated URDF origin (4x4), for every moving joint of the chain."""
    joints = {j.name: j for j in urdf.robot.joints}
    out = {}
    for joint, corrected in zip(model.chain.joints, model.origins(x), strict=True):
        # the chain's origin folds the fixed joints before it in: origin_chain = pending · own
        pending = np.asarray(joint.origin) @ tf.inverse(chain_mod.urdf_origin(joints[joint.name]))
        out[joint.name] = tf.inverse(pending) @ corrected
    if model.tool_in_tail:  # the tail's correction, in the fixed joint that ends at the tip
        last = next(j for j in urdf.robot.joints if j.child == model.chain.tip_link)
        out[last.name] = chain_mod.urdf_origin(last) @ model.tool(x)
    return out


def number(v: float) -> str:
    """The shortest text that reads back as the same float (a calibration is kept to the bit)."""
    text = repr(float(v))
    return "0" if text in ("0.0", "-0.0") else text


def origin_element(t: np.ndarray) -> str:
    xyz = " ".join(number(v) for v in t[:3, 3])
    rpy = " ".join(number(v) for v in tf.rpy_from_matrix(t))
    return f'<origin xyz="{xyz}" rpy="{rpy}"/>'


def axes(urdf, model) -> dict[str, np.ndarray]:
    """joint name -> unit axis, for the chain's joints whose <axis> is written longer or shorter."""
    joints = {j.name: j for j in urdf.robot.joints}
    out = {}
    for joint in model.chain.joints:
        written = joints[joint.name].axis
        if written is not None and abs(float(np.linalg.norm(written)) - 1.0) > 1e-15:
            out[joint.name] = np.asarray(joint.axis)
    return out


def corrected(
    text: str, new_origins: dict[str, np.ndarray], label: str, unit_axes: dict[str, np.ndarray] | None = None
) -> str:
    """``text`` with each named joint's <origin> replaced (inserted where it has none), and its
    <axis> where ``unit_axes`` names it."""
    for name, t in new_origins.items():
        opening = _joint_start(text, name)
        if opening is None:
            raise CalibrationError(f"{label}: joint '{name}' not found in the expanded URDF text")
        start, head_end = opening
        end = text.find("</joint>", head_end)
        if text[head_end - 2 : head_end] == "/>" or end < 0:
            raise CalibrationError(f"{label}: joint '{name}': an empty <joint/> element")
        body = text[head_end:end]
        element = origin_element(t)
        found = re.search(r"<origin\b[^>]*?(/>|>\s*</origin\s*>)", body)
        if found is None:
            body = "\n    " + element + body
        else:
            body = body[: found.start()] + element + body[found.end() :]
        if unit_axes and name in unit_axes:
            axis = " ".join(number(v) for v in unit_axes[name])
            body = re.sub(r"(<axis\b[^>]*?\bxyz\s*=\s*)([\"'])[^\"']*\2", rf'\g<1>"{axis}"', body, count=1)
        text = text[:head_end] + body + text[end:]
    return text


def _joint_start(text: str, name: str) -> tuple[int, int] | None:
    """(start, end) of the opening tag of <joint name="name">."""
    names = {
        quoteattr(name),
        "'" + escape(name, {"'": "&apos;"}) + "'",
        '"' + escape(name, {'"': "&quot;"}) + '"',
    }
    for m in re.finditer(r"<joint\b[^>]*>", text):
        attrs = m.group(0)
        if any(re.search(r"\bname\s*=\s*" + re.escape(n), attrs) for n in names):
            return m.start(), m.end()
    return None

"""A URDF from a DH table (``baxter-dh urdf``): for robots that exist only as a table.

Layout: ``base_link`` -> fixed joint ``dh_base`` (the table's base) -> link ``dh_frame_0`` ->
one joint per row, named as the row, about (or along) z -> ... -> fixed joint ``dh_tool`` ->
``tip_link``. A row's DH transform is before · motion(q) · after, the motion Rz(q) (revolute)
or Tz(q) (prismatic) about z, and Rz(theta) Tz(d), which commute with it, after it; joint i's
origin is the previous row's "after", then its own "before", so each joint's frame is the DH
frame on its axis:

- standard, A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i): before nothing, after all of it;
  joint i's frame is DH frame i-1, link i is DH frame i-1 turned (or moved) by the joint.
- modified, A_i = Rx(alpha_i) Tx(a_i) Rz(theta_i) Tz(d_i): before Rx(alpha_i) Tx(a_i), after
  Rz(theta_i) Tz(d_i); link i is DH frame i before its Rz(theta_i) Tz(d_i).

Row n's "after" and the tool make ``dh_tool``. The offset joins theta (a revolute row) or d
(a prismatic one), so q = 0 in the URDF is q = 0 in the table. Limits become <limit> (a
revolute row without one: ``continuous``), mimic rows <mimic>, mass properties (m, r, I in DH
frame i) <inertial>.
``verify`` parses the text back with yourdfpy and compares its forward kinematics (and mass
properties) with the table's, as ``convert`` verifies a table against its URDF.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from baxter_dh_cli import __version__
from baxter_dh_cli.errors import InputError
from baxter_dh_cli.export.common import exact, short_number
from baxter_dh_cli.export.escape import xml_attribute, xml_comment, xml_unrepresentable
from baxter_dh_cli.model import transforms as tf

BASE_JOINT, FRAME_0, TOOL_JOINT = "dh_base", "dh_frame_0", "dh_tool"
FRAME_N_JOINT = "dh_frame_n"  # the last row's part after its motion: to DH frame n, a link of its own
DEFAULT_BASE_LINK, DEFAULT_TIP_LINK, DEFAULT_ROBOT = "base_link", "tip_link", "dh_robot"
MASS_TOLERANCE = 1e-9  # kg, m, kg m^2: the inertials read back against the table's


@dataclass(frozen=True, slots=True)
class Check:
    """What ``verify`` found: the FK report, and the mass properties' largest difference."""

    report: object  # verify.Report
    mass_difference: float = 0.0  # kg, m, kg m^2 (0 where the table has none)
    mass_joint: str = ""  # the row where it is largest

    @property
    def passed(self) -> bool:
        return bool(self.report.passed) and self.mass_difference <= MASS_TOLERANCE  # type: ignore[attr-defined]

    @property
    def mass_failure(self) -> str | None:
        if self.mass_difference <= MASS_TOLERANCE:
            return None
        return (
            f"joint '{self.mass_joint}': the URDF's mass properties differ from the table's by "
            f"{short_number(self.mass_difference)} (tolerance {short_number(MASS_TOLERANCE)})"
        )


@dataclass(frozen=True, slots=True)
class Names:
    """The URDF's names: robot, links (base, frame 0, one per row, tip) and the two fixed joints."""

    robot: str
    base_link: str
    frame_0: str
    links: tuple[str, ...]
    frame_n: str
    tip_link: str
    base_joint: str
    frame_n_joint: str
    tool_joint: str


def names(model, robot: str | None = None, prefix: str = "") -> Names:
    """Unique names from the table: its joints as they are, its base and tip link (or
    base_link, tip_link), each row's link ``<joint>_link``; ``prefix`` in front of every link
    name (``paper_``: beside the real robot's links in one TF tree)."""
    joints = [r.joint for r in model.rows]
    seen: set[str] = set()
    for j in joints:
        if j in seen:
            raise InputError(f"joint '{j}' appears twice in the table: a URDF's joint names are unique")
        seen.add(j)
    taken_joints = set(joints)
    taken_links: set[str] = set()

    def unique(name: str, taken: set[str]) -> str:
        out, k = name, 2
        while out in taken:
            out, k = f"{name}_{k}", k + 1
        taken.add(out)
        return out

    base = unique(prefix + (model.base_link or DEFAULT_BASE_LINK), taken_links)
    tip = unique(prefix + (model.tip_link or DEFAULT_TIP_LINK), taken_links)
    frame_0 = unique(prefix + FRAME_0, taken_links)
    links = tuple(unique(f"{prefix}{j}_link", taken_links) for j in joints)
    frame_n = unique(f"{prefix}dh_frame_{len(joints)}", taken_links)
    return Names(
        robot=robot or model.robot or DEFAULT_ROBOT,
        base_link=base,
        frame_0=frame_0,
        links=links,
        frame_n=frame_n,
        tip_link=tip,
        base_joint=unique(BASE_JOINT, taken_joints),
        frame_n_joint=unique(FRAME_N_JOINT, taken_joints),
        tool_joint=unique(TOOL_JOINT, taken_joints),
    )


def _snapped(angle: float) -> tuple[float, float]:
    """(cos, sin) of an angle, exactly 0 or ±1 at a multiple of pi/2 (cos(pi/2) is 6e-17 in
    floating point: the URDF should say 0 where the table means it)."""
    for k in range(-4, 5):
        if angle == k * math.pi / 2:
            return [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][k % 4]
    return math.cos(angle), math.sin(angle)


def _rot(axis: str, angle: float) -> np.ndarray:
    c, s = _snapped(angle)
    t = np.eye(4)
    i, j = {"x": (1, 2), "z": (0, 1)}[axis]
    t[i, i], t[i, j], t[j, i], t[j, j] = c, -s, s, c
    return t


def _shift(x: float = 0.0, z: float = 0.0) -> np.ndarray:
    return tf.translation(x, 0.0, z)


def _split(row, convention: str) -> tuple[np.ndarray, np.ndarray]:
    """(before, after): a row's DH transform is before · motion(q) · after, the motion Rz(q)
    (revolute) or Tz(q) (prismatic); the offset joins theta (revolute) or d (prismatic)."""
    # Rz(theta) and Tz(d) both commute with the motion, so they go after it: each joint's
    # frame is then the DH frame on its axis as the solver places it (the frame the table's
    # x axes are measured from), and converting the URDF again gives the table back.
    theta = row.theta + row.offset if row.type == "revolute" else row.theta
    d = row.d + row.offset if row.type == "prismatic" else row.d
    rest = _rot("z", theta) @ _shift(z=d)
    if convention == "standard":  # Rz(theta) Tz(d) Tx(a) Rx(alpha)
        return np.eye(4), rest @ _shift(x=row.a) @ _rot("x", row.alpha)
    return _rot("x", row.alpha) @ _shift(x=row.a), rest  # Rx Tx Rz Tz


def row_origins(model) -> tuple[list[np.ndarray], np.ndarray]:
    """(joint i's origin for each row, the last row's part after its motion) as 4x4 matrices:
    joint i's origin is the previous row's part after its motion, then this row's part before
    it, so each joint's frame is where the DH frame on its axis is; the last part leads to DH
    frame n, a link of its own before the tool, so that converting the URDF again finds frame n
    there and gives the table back as it was."""
    origins, after = [], np.eye(4)
    for row in model.rows:
        before, next_after = _split(row, model.convention)
        origins.append(after @ before)
        after = next_after
    return origins, after


def rpy_of(t: np.ndarray) -> tuple[float, float, float]:
    """URDF rpy of a rotation: the atan2 forms, or at (and near) pitch = ±90°, where roll and
    yaw turn about one axis, yaw 0 and the roll from the other column; whichever rebuilds the
    rotation more closely."""
    r = t[:3, :3]
    pitch = math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0]))
    general = (math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0]))
    sign = 1.0 if -r[2, 0] >= 0 else -1.0
    locked = (math.atan2(sign * r[0, 1], r[1, 1]), sign * math.pi / 2, 0.0)

    def error(rpy) -> float:
        return float(np.max(np.abs(tf.rpy(*rpy)[:3, :3] - r)))

    return min((general, locked), key=error)


def _origin(t: np.ndarray) -> str:
    xyz = " ".join(exact(v) for v in t[:3, 3])
    rpy = " ".join(exact(v) for v in rpy_of(t))
    return f'<origin xyz="{xyz}" rpy="{rpy}"/>'


def _inertial(body, row, convention: str) -> list[str]:
    """<inertial> of a row's link: the table's m, r, I are in DH frame i, which sits at the
    row's part after the motion in the link's frame (row_origins)."""
    frame_i = _split(row, convention)[1]
    centre = frame_i @ tf.translation(*(float(v) for v in body.r))
    i = np.asarray(body.I, dtype=float)
    tensor = " ".join(
        f'{k}="{exact(i[a, b])}"'
        for k, (a, b) in zip(
            ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"),
            ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)),
            strict=True,
        )
    )
    return [
        "    <inertial>",
        f"      {_origin(centre)}",
        f'      <mass value="{exact(body.m)}"/>',
        f"      <inertia {tensor}/>",
        "    </inertial>",
    ]


def _link(name: str, body=None, row=None, convention: str = "standard") -> list[str]:
    if body is None or (body.m == 0 and not np.any(np.asarray(body.I))):
        return [f'  <link name="{xml_attribute(name)}"/>']
    return [f'  <link name="{xml_attribute(name)}">', *_inertial(body, row, convention), "  </link>"]


def _fixed(name: str, parent: str, child: str, t: np.ndarray) -> list[str]:
    return [
        f'  <joint name="{xml_attribute(name)}" type="fixed">',
        f'    <parent link="{xml_attribute(parent)}"/>',
        f'    <child link="{xml_attribute(child)}"/>',
        f"    {_origin(t)}",
        "  </joint>",
    ]


def _control(c: str) -> bool:
    """A C0 or C1 control character (or DEL): what urdfcheck refuses in a name."""
    return ord(c) < 0x20 or 0x7F <= ord(c) <= 0x9F


def _check_names(model, n: Names) -> None:
    every = [n.robot, n.base_link, n.tip_link, *(r.joint for r in model.rows)]
    every += [r.mimic.joint for r in model.rows if r.mimic is not None]
    for name in every:
        bad = xml_unrepresentable(name) or next((c for c in name if _control(c)), None)
        if bad is not None:
            raise InputError(
                f"name {name!r}: character U+{ord(bad):04X} cannot be written in a URDF "
                f"(XML cannot hold it, or a URDF reader refuses a name with a control character)"
            )
    joints = {r.joint for r in model.rows}
    for row in model.rows:
        if row.mimic is not None and row.mimic.joint not in joints:
            raise InputError(
                f"joint '{row.joint}' mimics '{row.mimic.joint}', which is not a row of the table: "
                f"a URDF <mimic> names a joint of the robot"
            )
    for row in model.rows:
        if row.type == "prismatic" and row.qlim is None:
            raise InputError(
                f"joint '{row.joint}': a prismatic row without qlim; a URDF prismatic joint needs "
                f"<limit lower upper> (give the table qlim)"
            )


def render(
    model,
    inertials: Sequence | None = None,
    *,
    robot: str | None = None,
    prefix: str = "",
    source: str = "",
    command: str | None = None,
) -> str:
    """The URDF text of a DH table (``model``: a dh.DHModel; ``inertials``: per row an
    inertia.Inertial in DH frame i, or None)."""
    n = names(model, robot, prefix)
    _check_names(model, n)
    origins, to_frame_n = row_origins(model)
    provenance = [
        f"generator: baxter-dh {__version__}",
        f"source: {source or '(a DH table)'}",
        f"convention: {model.convention} DH; one joint per row about z, offsets in the origins "
        f"(q = 0 here is q = 0 in the table)",
    ]
    if command:
        provenance.append(f"command: {command}")
    if any(r.qlim is not None for r in model.rows):
        provenance.append("effort and velocity limits: not in a DH table, written as 0")
    lines = ['<?xml version="1.0"?>', "<!--", *(f"  {xml_comment(p)}" for p in provenance), "-->"]
    lines.append(f'<robot name="{xml_attribute(n.robot)}">')
    lines += _link(n.base_link)
    lines += _link(n.frame_0)
    lines += _fixed(n.base_joint, n.base_link, n.frame_0, np.asarray(model.base, dtype=float))
    parent = n.frame_0
    for i, row in enumerate(model.rows):
        body = None if inertials is None else inertials[i]
        lines += _link(n.links[i], body, row, model.convention)
        kind = row.type if (row.type == "prismatic" or row.qlim is not None) else "continuous"
        lines += [
            f'  <joint name="{xml_attribute(row.joint)}" type="{kind}">',
            f'    <parent link="{xml_attribute(parent)}"/>',
            f'    <child link="{xml_attribute(n.links[i])}"/>',
            f"    {_origin(origins[i])}",
            '    <axis xyz="0 0 1"/>',
        ]
        if row.qlim is not None:
            lo, hi = row.qlim
            lines.append(f'    <limit lower="{exact(lo)}" upper="{exact(hi)}" effort="0" velocity="0"/>')
        if row.mimic is not None:
            m = row.mimic
            lines.append(
                f'    <mimic joint="{xml_attribute(m.joint)}" multiplier="{exact(m.multiplier)}" '
                f'offset="{exact(m.offset)}"/>'
            )
        lines.append("  </joint>")
        parent = n.links[i]
    lines += _link(n.frame_n)
    lines += _fixed(n.frame_n_joint, parent, n.frame_n, to_frame_n)
    lines += _link(n.tip_link)
    lines += _fixed(n.tool_joint, n.frame_n, n.tip_link, np.asarray(model.tool, dtype=float))
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def verify(
    text: str,
    model,
    inertials: Sequence | None = None,
    *,
    robot: str | None = None,
    prefix: str = "",
    samples: int = 1000,
    seed: int = 0,
    tolerance: float = 1e-9,
):
    """The written URDF, parsed back (yourdfpy), against the table: a Check of its FK
    (``base_link`` -> ``tip_link``) against the table's, and of the mass properties read back
    (in the DH frames, as ``convert`` computes them) against the table's."""
    import dataclasses

    from baxter_dh_cli import api
    from baxter_dh_cli.model import chain as chain_mod
    from baxter_dh_cli.model import verify as verify_mod
    from baxter_dh_cli.source import load

    n = names(model, robot, prefix)
    urdf = load.parse(text, "the written URDF")
    chain = chain_mod.extract(urdf, n.base_link, n.tip_link)
    # The table's variables, as the URDF's chain has them (same joint names, same order).
    table = dataclasses.replace(model, variables=chain.variables)
    report = verify_mod.check(chain, table, samples=samples, seed=seed, tolerance=tolerance)
    worst, where = 0.0, ""
    if inertials is not None and any(b is not None for b in inertials):
        read_back = api.dynamics_of(urdf, chain, table).inertials
        for row, want, got in zip(model.rows, inertials, read_back, strict=True):
            if want is None:
                continue
            diff = max(
                abs(want.m - got.m),
                # (a massless body's centre is wherever its frame put it: no number at all)
                float(np.max(np.abs(np.asarray(want.r) - got.r))) if want.m else 0.0,
                float(np.max(np.abs(np.asarray(want.I) - got.I))),
            )
            if not diff <= worst:  # (NaN too)
                worst, where = diff, row.joint
    return Check(report, worst, where)

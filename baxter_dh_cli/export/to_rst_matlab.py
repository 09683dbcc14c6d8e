"""A script for MathWorks' Robotics System Toolbox: a ``rigidBodyTree`` named ``robot``.

How the bodies compose (docs/rst-matlab.md has the documentation behind it): a body's pose in
its parent is ``JointToParentTransform * M(q) * ChildToJointTransform``, M(q) the joint's
rotation about (or translation along) ``JointAxis``. Every joint here is set with
``setFixedTransform(jnt, T)`` on a fresh joint, which sets JointToParentTransform = T and
leaves ChildToJointTransform = eye(4), and every JointAxis is [0 0 1]; so body k's pose in
body k-1 is ``P_k * Rz(q_k)`` (revolute) or ``P_k * Tz(q_k)`` (prismatic). The DH form
``setFixedTransform(jnt, dh, 'dh')`` is not used: it drops theta of a revolute joint, and
with it the offsets.

Standard DH, A_k = Rz(theta_k) Tz(d_k) Tx(a_k) Rx(alpha_k), joint k at the front:
    P_1 = Rz(o_1) Tz(d_1),  P_k = Tx(a_{k-1}) Rx(alpha_{k-1}) Rz(o_k) Tz(d_k),  tip = Tx(a_n) Rx(alpha_n) tool
(revolute: o = offset; prismatic: Rz(theta) Tz(offset)). Tz commutes with Rz(q), so the
product base * P_1 Rz(q_1) * P_2 Rz(q_2) ... * tip regroups into base * A_1 ... A_n * tool.
Body k's frame is DH frame k before its Tx(a_k) Rx(alpha_k): on joint k's axis.

Modified DH, A_k = Rx(alpha_k) Tx(a_k) Rz(theta_k) Tz(d_k), joint k at the back:
    P_k = Rx(alpha_k) Tx(a_k) Rz(o_k) Tz(d_k),  tip = tool
and body k's frame is DH frame k itself.

Mass properties (where the conversion has them): the toolbox wants ``Mass``, ``CenterOfMass`` in
the body frame and ``Inertia`` = [Ixx Iyy Izz Iyz Ixz Ixy] about the body frame origin, in its
axes. The DH inertials are in DH frame k; in standard DH that frame has pose
X_k = Tx(a_k) Rx(alpha_k) in body k's frame, so they are carried over by X_k first (modified DH:
nothing to carry), then the inertia about the centre of mass is shifted to the body origin
(parallel axes). The fixed bodies (DH frame 0, the tip) get Mass 0 and Inertia 0: the toolbox's
defaults are 1 kg and [1 1 1 0 0 0]. ``Gravity`` is the gravitational acceleration in the base.
"""

from __future__ import annotations

import math

import numpy as np

from baxter_dh_cli.export import common, samples
from baxter_dh_cli.export.common import exact
from baxter_dh_cli.export.escape import matlab_comment, matlab_string
from baxter_dh_cli.export.matlab_common import (
    SELF_CHECK_VARIABLES,
    TORQUE_CHECK_VARIABLES,
    VARIABLE,
    dynamics_comment,
    header,
    matrix,
    number,
    pose_lines,
    self_check_data,
    self_check_loop,
    torque_check_data,
    torque_check_loop,
    vector,
)
from baxter_dh_cli.export.names import identifier
from baxter_dh_cli.export.samples import base_gravity
from baxter_dh_cli.model import inertia

# Finite stand-in for "no limit" (rad or m): wide enough never to bind, finite so that
# randomConfiguration and the IK solvers, which sample and clamp within PositionLimits, work.
UNLIMITED = 1000.0

BLOCKS = [
    "Rx = @(t) [1, 0, 0, 0; 0, cos(t), -sin(t), 0; 0, sin(t), cos(t), 0; 0, 0, 0, 1];",
    "Rz = @(t) [cos(t), -sin(t), 0, 0; sin(t), cos(t), 0, 0; 0, 0, 1, 0; 0, 0, 0, 1];",
    "Tx = @(x) [1, 0, 0, x; 0, 1, 0, 0; 0, 0, 1, 0; 0, 0, 0, 1];",
    "Tz = @(z) [1, 0, 0, 0; 0, 1, 0, 0; 0, 0, 1, z; 0, 0, 0, 1];",
]


def _product(factors) -> str:
    """'Rz(pi/2) * Tz(0.27035)' from [('Rz', v), ('Tz', v), ('M', 4x4)]; zero factors are left out."""
    parts = []
    for name, value in factors:
        if name == "M":
            parts.append(matrix(value))
        elif value != 0:
            parts.append(f"{name}({number(value)})")
    return " * ".join(parts) if parts else "eye(4)"


def joint_factors(row) -> list[tuple[str, float]]:
    """The constant part of a row beside its joint motion, factor by factor (no sums rounded)."""
    if row.type == "revolute":
        return [("Rz", row.theta), ("Rz", row.offset), ("Tz", row.d)]
    return [("Rz", row.theta), ("Tz", row.d), ("Tz", row.offset)]


def fixed_transforms(model) -> tuple[list[list], list]:
    """(P_1..P_n, tip) as factor lists; see the module docstring."""
    rows = model.rows
    if model.convention == "standard":
        moving = []
        for k, row in enumerate(rows):
            before = [] if k == 0 else [("Tx", rows[k - 1].a), ("Rx", rows[k - 1].alpha)]
            moving.append(before + joint_factors(row))
        tip = [("Tx", rows[-1].a), ("Rx", rows[-1].alpha), ("M", model.tool)]
    else:
        moving = [[("Rx", row.alpha), ("Tx", row.a), *joint_factors(row)] for row in rows]
        tip = [("M", model.tool)]
    return moving, tip


def dh_frame_in_body(model, k: int) -> np.ndarray:
    """The pose of DH frame k (1-based) in the frame of the rigidBody that row k moves.

    Standard DH: X_k = Tx(a_k) Rx(alpha_k), built exactly as the product of the blocks (the
    identity and zero entries are exact); modified DH: the identity, the frames coincide.
    """
    if model.convention == "modified":
        return np.eye(4)
    row = model.rows[k - 1]
    c, s = math.cos(row.alpha), math.sin(row.alpha)
    return np.array([[1.0, 0.0, 0.0, row.a], [0.0, c, -s, 0.0], [0.0, s, c, 0.0], [0.0, 0.0, 0.0, 1.0]])


def about_origin(body: inertia.Inertial) -> np.ndarray:
    """[Ixx Iyy Izz Iyz Ixz Ixy] about the frame origin from the inertia about the centre of mass.

    The parallel-axis shift I_o = I_c + m (|c|^2 E - c c^T), c the centre of mass, taken from
    the upper triangle of I_c.
    """
    m, (x, y, z), i = body.m, body.r, body.I
    return np.array(
        [
            i[0, 0] + m * (y * y + z * z),
            i[1, 1] + m * (x * x + z * z),
            i[2, 2] + m * (x * x + y * y),
            i[1, 2] - m * y * z,
            i[0, 2] - m * x * z,
            i[0, 1] - m * x * y,
        ]
    )


def body_mass_properties(model, inertials) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """(Mass, CenterOfMass, Inertia) per row, as the rigidBody of that row takes them."""
    out = []
    for k, body in enumerate(inertials, start=1):
        in_body = body.transformed(dh_frame_in_body(model, k))
        out.append((in_body.m, in_body.r, about_origin(in_body)))
    return out


def _mass_lines(lines, mass, com, inertia6) -> None:
    lines.append(f"body.Mass = {number(mass)};")
    lines.append(f"body.CenterOfMass = {vector(com)};")
    lines.append(f"body.Inertia = {vector(inertia6)};")


def _limits(row) -> tuple[float, float]:
    return (-UNLIMITED, UNLIMITED) if row.qlim is None else row.qlim


def _body(lines, body, joint, jtype, parent, transform, limits=None, mass=None) -> None:
    lines.append(f"body = rigidBody({matlab_string(body)});")
    if mass is not None:
        _mass_lines(lines, *mass)
    lines.append(f"jnt = rigidBodyJoint({matlab_string(joint)}, '{jtype}');")
    if limits is not None:
        lo, hi = limits
        lines.append("jnt.JointAxis = [0, 0, 1];")
        lines.append(f"jnt.PositionLimits = [{number(lo)}, {number(hi)}];")
        if not lo <= 0 <= hi:
            # HomePosition (default 0) must lie within PositionLimits.
            lines.append(f"jnt.HomePosition = {number(lo if lo > 0 else hi)};")
    lines.append(f"setFixedTransform(jnt, {transform});")
    lines.append("body.Joint = jnt;")
    lines.append(f"addBody({VARIABLE}, body, {matlab_string(parent)});")


def render(conv, command: str | None = None, self_check: str | bool = "all") -> str:
    self_check = samples.SelfCheck(self_check)  # all, poses or none
    model = conv.model
    common.refuse_mimic(model, "rst-matlab")
    n = len(model.rows)
    bodies: set[str] = set()
    joints: set[str] = set()
    base_name = identifier(model.base_link, "matlab", bodies)
    frame0 = identifier(f"{model.base_link}_dh0", "matlab", bodies)
    moving_bodies = [
        identifier(f"{row_child}_dh{k}", "matlab", bodies)
        for k, row_child in enumerate((j.child for j in conv.chain.joints), start=1)
    ]
    tip_name = identifier(model.tip_link, "matlab", bodies)
    joint_names = [identifier(row.joint, "matlab", joints) for row in model.rows]
    frame0_joint = identifier(f"{model.base_link}_to_dh0", "matlab", joints)
    tip_joint = identifier(f"dh{n}_to_{model.tip_link}", "matlab", joints)

    frame = "DH frame k" if model.convention == "modified" else "DH frame k before Tx(a_k) Rx(alpha_k)"
    lines = header(conv, command, "Robotics System Toolbox (MathWorks) rigidBodyTree written by baxter-dh")
    tip = matlab_string(tip_name)
    lines += [
        "%",
        f"% Defines {VARIABLE}, a rigidBodyTree ('DataFormat', 'row') of the {model.convention} DH table:",
        f"%   BaseName = the URDF base link; fixed body {frame0} = DH frame 0 (the base transform);",
        f"%   one body per DH row, moved by its URDF joint about (along) z; body frame k = {frame};",
        f"%   a fixed body named after the tip link: getTransform({VARIABLE}, q, {tip}) is the pose of",
        f"%   {matlab_comment(model.tip_link)} in {matlab_comment(model.base_link)}:"
        f" base * A1(q1) * ... * A{n}(q{n}) * tool.",
        "% Each joint: setFixedTransform(jnt, T) sets JointToParentTransform = T, ChildToJointTransform",
        "% stays eye(4): a body's pose in its parent is JointToParentTransform * Rz(q) (Tz(q): prismatic).",
        f"% q: 1x{n} row, the URDF joint values in URDF order, sign and zero (rad, m).",
        f"% Usage: run('this_file.m'); T = getTransform({VARIABLE}, q, {tip});",
    ]
    dyn = conv.dynamics
    massless = None
    if dyn is not None:
        gravity = base_gravity(conv)
        mass = body_mass_properties(model, dyn.inertials)
        massless = (0.0, np.zeros(3), np.zeros(6))
        usage = f"tau = inverseDynamics({VARIABLE}, q, qd, qdd);"
        lines.append(f"%        {usage}  % 1xn joint torques, N m (N: prismatic)")
    names = "URDF names are written as MATLAB identifiers; the comment above each body has the originals."
    lines.append(f"% {names}")
    if dyn is not None:
        lines += [
            "% Dynamics: the body of row k carries Mass (kg), CenterOfMass (m, in the body frame) and",
            "%   Inertia (kg m^2, [Ixx Iyy Izz Iyz Ixz Ixy] about the body frame origin, body frame axes:",
            "%   the inertia about the centre of mass shifted by m (|c|^2 E - c c^T)); every link rigidly",
            "%   attached to a moving body is merged into it. The fixed bodies have Mass 0, Inertia 0.",
        ]
        if model.convention == "standard":
            lines += [
                "%   Body frame k is DH frame k moved back by Tx(a_k) Rx(alpha_k): the mass properties",
                "%   of DH frame k are carried over by X_k = Tx(a_k) Rx(alpha_k), its pose in body k.",
            ]
        lines += dynamics_comment(conv)
    lines += [
        "",
        f"{VARIABLE} = rigidBodyTree('DataFormat', 'row');",
        f"% the tree's base is URDF link '{matlab_comment(model.base_link)}'",
        f"{VARIABLE}.BaseName = {matlab_string(base_name)};",
    ]
    if dyn is not None:
        lines += [
            "% gravitational acceleration in the base link frame (m/s^2): the URDF root's (0, 0, -9.81)",
            f"% carried through the joints above {matlab_comment(model.base_link)} (at zero)",
            f"{VARIABLE}.Gravity = {vector(gravity)};",
        ]
    lines += [
        "",
        "% 4x4 homogeneous building blocks",
        *BLOCKS,
        "",
        f"% base: '{matlab_comment(model.base_link)}' -> DH frame 0",
    ]
    _body(lines, frame0, frame0_joint, "fixed", base_name, matrix(model.base), mass=massless)
    moving, tip_factors = fixed_transforms(model)
    parent = frame0
    rows = zip(model.rows, conv.chain.joints, moving_bodies, joint_names, moving, strict=True)
    for k, (row, urdf_joint, body, joint, factors) in enumerate(rows, start=1):
        if row.qlim is None:
            qlim = f"none (continuous or unlimited): PositionLimits +-{number(UNLIMITED)} stand for none"
        else:
            qlim = f"[{exact(row.qlim[0])}, {exact(row.qlim[1])}]"
        lines += [
            "",
            f"% row {k}: joint '{matlab_comment(row.joint)}' ({row.type}) moves URDF link "
            f"'{matlab_comment(urdf_joint.child)}'; qlim {qlim}",
        ]
        props = None if dyn is None else mass[k - 1]
        _body(lines, body, joint, row.type, parent, _product(factors), _limits(row), mass=props)
        parent = body
    lines += ["", f"% tool: DH frame {n} -> '{matlab_comment(model.tip_link)}'"]
    _body(lines, tip_name, tip_joint, "fixed", parent, _product(tip_factors), mass=massless)
    temporaries = ["body", "jnt", "Rx", "Rz", "Tx", "Tz"]
    if self_check:
        lines += ["", *self_check_data(conv)]
        pose = f"getTransform({VARIABLE}, selfcheck_q(selfcheck_k, :), {tip})"
        lines += self_check_loop(pose, "getTransform")
        temporaries += SELF_CHECK_VARIABLES
    if samples.has_torque_check(conv, self_check):
        lines += ["", *torque_check_data(conv, gravity)]
        args = ", ".join(f"{v}(selfcheck_k, :)" for v in ("selfcheck_q", "selfcheck_qd", "selfcheck_qdd"))
        lines += torque_check_loop(f"inverseDynamics({VARIABLE}, {args})", "inverseDynamics")
        temporaries += TORQUE_CHECK_VARIABLES
    lines += ["", f"clear {' '.join(temporaries)};"]
    poses = pose_lines(conv)
    if poses:
        lines += ["", *poses]
    return "\n".join(lines) + "\n"

"""A script for Peter Corke's Robotics Toolbox for MATLAB: one ``SerialLink`` named ``robot``.

Written to run unchanged in RTB 9.10 and RTB 10.x (sources in docs/rtb-matlab.md):

- every link is a generic ``Link('revolute'|'prismatic', ...)``, never a ``Revolute`` or
  ``Prismatic`` subclass, so ``L(i) = ...`` builds one array of class ``Link`` even for mixed
  chains (an array takes its first element's class, and ``Prismatic`` does not convert to
  ``Revolute``); ``SerialLink`` in both versions accepts any ``isa(L, 'Link')`` array;
- the joint type is fixed by giving ``'d'`` (revolute) or ``'theta'`` (prismatic): that is
  what both constructors read, the type word alone is not;
- ``base`` and ``tool`` are numeric 4x4 matrices (9.10 stores them, 10.x wraps them in SE3);
- results are read with ``double(robot.fkine(q))``: 9.10 returns a 4x4 double (``double`` is
  then the identity), 10.x an SE3 object whose ``double`` method returns its 4x4 matrix.

Dynamics (where the conversion has mass properties): each link gets ``'m'``, ``'r'`` (the centre
of mass in the link frame, which is DH frame i: distal for standard, proximal for modified DH)
and ``'I'`` (3x3 about the centre of mass, link frame axes), the form ``set.I`` of both versions
accepts; the matrix is written symmetric from the upper triangle, because ``set.I`` rejects a
3x3 whose asymmetry exceeds eps. ``'Jm', 0, 'G', 1, 'B', 0, 'Tc', [0, 0]`` make ``rne``'s motor
terms (``G^2*Jm*qdd - friction(qd)``) zero. ``robot.gravity`` is set as a property (9.10's
constructor has no 'gravity' option) to minus the gravitational acceleration in the base link
frame: RTB's ``rne`` starts the recursion with the base accelerating by ``gravity`` (default
[0; 0; 9.81] for z up). Where the base rotates, ``robot.fast = false``: 9.10's ``rne`` hands
over to the MEX file ``frne`` when built, and ``frne`` ignores the base rotation.

RTB's ``rne`` M-files (``rne_dh.m``, ``rne_mdh.m``, 9.10 and 10.x) take a prismatic link's
origin vector from ``d = q`` without the ``offset`` that ``Link.A`` adds. Where a prismatic
row has an offset, the script defines ``rne_shift`` (the prismatic offsets, 0 elsewhere):
``robot.rne(q + rne_shift, qd, qdd)`` is then exact, because the shift moves only those origin
vectors (a prismatic link's rotation does not depend on q); ``robot.fast = false`` keeps
``rne`` on the M-files (``frne`` adds the offset itself).
"""

from __future__ import annotations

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

SHIFT = "rne_shift"  # what rne's q needs added where prismatic rows have offsets
# Motor parameters that make rne's G^2*Jm*qdd and friction terms zero: rigid-body torques only.
MOTOR = "'Jm', 0, 'G', 1, 'B', 0, 'Tc', [0, 0]"


def symmetric(inertia) -> np.ndarray:
    """The 3x3 with the upper triangle mirrored: exactly symmetric, upper entries unchanged."""
    i = np.asarray(inertia, dtype=float)
    return np.array(
        [[i[0, 0], i[0, 1], i[0, 2]], [i[0, 1], i[1, 1], i[1, 2]], [i[0, 2], i[1, 2], i[2, 2]]], dtype=float
    )


def rne_shift(model) -> list[float] | None:
    """The prismatic rows' offsets (0 elsewhere), or None where no prismatic row has one."""
    shift = [row.offset if row.type == "prismatic" else 0.0 for row in model.rows]
    return shift if any(shift) else None


def render(conv, command: str | None = None, self_check: str | bool = "all") -> str:
    self_check = samples.SelfCheck(self_check)  # all, poses or none
    model = conv.model
    common.refuse_mimic(model, "rtb-matlab")
    n = len(model.rows)
    robot_name = identifier(model.robot, "matlab")
    chain = f"{model.base_link} -> {model.tip_link}" + (f" ({conv.chain_name})" if conv.chain_name else "")
    dyn = conv.dynamics
    gravity = None if dyn is None else base_gravity(conv)
    check_torques = samples.has_torque_check(conv, self_check)
    shift = None if dyn is None else rne_shift(model)
    rne_q = f"q + {SHIFT}" if shift else "q"
    lines = header(conv, command, "Robotics Toolbox for MATLAB (RTB 9.10 and 10.x) model, by baxter-dh")
    lines += [
        "%",
        f"% Defines {VARIABLE}, a SerialLink of {n} generic Link objects ({model.convention} DH):",
        f"%   link i = {common.FORMULA[model.convention]}; theta = q + offset (revolute), d = q + offset"
        " (prismatic);",
        f"%   {VARIABLE}.fkine(q) = base * A1(q1) * ... * A{n}(q{n}) * tool, the pose of"
        f" {matlab_comment(model.tip_link)} in {matlab_comment(model.base_link)}.",
        f"% q: 1x{n} row, the URDF joint values in URDF order, sign and zero (rad, m).",
        "% Usage: run('this_file.m'); T = double(robot.fkine(q));  % 4x4 in RTB 9.10 and 10.x",
    ]
    if dyn is not None:
        frame = "distal DH frame i, on axis i+1" if model.convention == "standard" else "proximal DH frame i"
        lines += [
            f"%        tau = robot.rne({rne_q}, qd, qdd);  % 1xn joint torques, N m (N for prismatic joints)",
            "% Dynamics: link i carries m (kg), r (m, the centre of mass in link frame i) and I (kg m^2,",
            "%   3x3 about the centre of mass, link frame axes, written symmetric from its upper",
            f"%   triangle); link frame i is the {frame}. Every link rigidly attached to a",
            "%   moving body is merged into it. The motor parameters are zero (Jm = B = Tc = 0, G = 1):",
            "%   rne adds no motor inertia or friction, so it gives rigid-body torques.",
        ]
        lines += dynamics_comment(conv)
    robot = matlab_comment(model.robot)
    lines += [f"% Robot name '{robot}' is written as the identifier {robot_name!r}.", ""]
    flag = "'standard'" if model.convention == "standard" else "'modified'"
    for i, row in enumerate(model.rows, start=1):
        qlim = "none (continuous or unlimited)"
        if row.qlim is not None:
            qlim = f"[{exact(row.qlim[0])}, {exact(row.qlim[1])}]"
        lines.append(f"% link {i}: joint '{matlab_comment(row.joint)}' ({row.type}), qlim {qlim}")
        fixed = f"'d', {number(row.d)}" if row.type == "revolute" else f"'theta', {number(row.theta)}"
        parts = [
            f"'{row.type}'",
            fixed,
            f"'a', {number(row.a)}",
            f"'alpha', {number(row.alpha)}",
            f"'offset', {number(row.offset)}",
        ]
        if row.qlim is not None:
            parts.append(f"'qlim', [{number(row.qlim[0])}, {number(row.qlim[1])}]")
        # The first assignment replaces any L already in the workspace, so the array is fresh.
        target = "L" if i == 1 else f"L({i})"
        if dyn is None:
            lines.append(f"{target} = Link({', '.join([*parts, flag])});")
            continue
        body = dyn.inertials[i - 1]
        lines += [
            f"{target} = Link({', '.join(parts)}, ...",
            f"    'm', {number(body.m)}, 'r', {vector(body.r)}, 'I', {matrix(symmetric(body.I))}, ...",
            f"    {MOTOR}, {flag});",
        ]
    description = f"{model.robot}: {chain}, {model.convention} DH, written by baxter-dh"
    lines += [
        "",
        f"% base: {matlab_comment(model.base_link)} -> DH frame 0; "
        f"tool: DH frame {n} -> {matlab_comment(model.tip_link)}",
        f"{VARIABLE} = SerialLink(L, 'name', {matlab_string(robot_name)}, ...",
        f"    'comment', {matlab_string(description)}, ...",
        f"    'base', {matrix(model.base)}, ...",
        f"    'tool', {matrix(model.tool)});",
    ]
    if dyn is not None:
        lines += [
            "% Gravity for rne, in RTB's convention: minus the gravitational acceleration (rne starts",
            "% with the base accelerating by robot.gravity; the default [0; 0; 9.81] is for z up), in",
            "% the base link frame. Here minus the URDF root's (0, 0, -9.81) m/s^2 carried into the",
            f"% base link frame through the joints above {matlab_comment(model.base_link)} (at zero).",
            f"{VARIABLE}.gravity = {vector(-gravity, column=True)};",
        ]
        slow = []
        if not np.array_equal(model.base[:3, :3], np.eye(3)):
            slow += [
                "% The base rotates: RTB 9.10's rne hands over to the MEX file frne where it is built,",
                "% and frne ignores the base rotation (RTB 10 corrects gravity for it); the M-file rne",
                "% applies it.",
            ]
        if shift:
            shifted = [row.joint for row in model.rows if row.type == "prismatic" and row.offset]
            names = ", ".join(f"'{matlab_comment(j)}'" for j in shifted)
            slow += [
                "% RTB's rne M-files (rne_dh.m, rne_mdh.m; 9.10 and 10.x) build a prismatic link's origin",
                "% vector from d = q, without the offset Link.A adds. The torques at q are",
                f"% robot.rne(q + {SHIFT}, qd, qdd): the shift is the offset of prismatic joint(s)",
                f"% {names}, and it moves only those origin vectors (a prismatic link's rotation",
                "% does not depend on q). The MEX file frne adds the offset itself: keep rne on the M-files.",
                f"{SHIFT} = {vector(shift)};",
            ]
        if slow:
            lines += [*slow, f"{VARIABLE}.fast = false;"]
    temporaries = ["L"]
    if self_check:
        lines += ["", *self_check_data(conv)]
        pose = f"double({VARIABLE}.fkine(selfcheck_q(selfcheck_k, :)))"
        lines += self_check_loop(pose, f"{VARIABLE}.fkine")
        temporaries += SELF_CHECK_VARIABLES
    if check_torques:
        lines += ["", *torque_check_data(conv, gravity)]
        q_k = "selfcheck_q(selfcheck_k, :)" + (f" + {SHIFT}" if shift else "")
        args = ", ".join([q_k, "selfcheck_qd(selfcheck_k, :)", "selfcheck_qdd(selfcheck_k, :)"])
        lines += torque_check_loop(f"{VARIABLE}.rne({args})", f"{VARIABLE}.rne")
        temporaries += TORQUE_CHECK_VARIABLES
    lines += ["", f"clear {' '.join(temporaries)};"]
    poses = pose_lines(conv)
    if poses:
        lines += ["", *poses]
    return "\n".join(lines) + "\n"

"""What the two MATLAB toolbox scripts (rtb-matlab, rst-matlab) share: numbers and matrices as
MATLAB text, the header, and the self-checks' data and loops."""

from __future__ import annotations

import math

from baxter_dh_cli.export import common, samples
from baxter_dh_cli.export.common import exact
from baxter_dh_cli.export.escape import matlab_comment
from baxter_dh_cli.export.samples import torque_self_check

VARIABLE = "robot"


SELF_CHECK_VARIABLES = ["selfcheck_q", "selfcheck_T", "selfcheck_k", "selfcheck_d", "selfcheck_err"]


TORQUE_CHECK_VARIABLES = ["selfcheck_qd", "selfcheck_qdd", "selfcheck_tau"]


# Multiples of pi that MATLAB spells exactly: k*pi/m evaluates to the same double as Python's
# k * math.pi / m (the same IEEE operations in the same order), so the text stays exact.
_PI_FRACTIONS = [(k, m) for m in (1, 2, 3, 4, 6, 12) for k in range(-12, 13) if k and math.gcd(k, m) == 1]


def number(value: float) -> str:
    """MATLAB text that evaluates to exactly ``value``: '0', '1', '-pi/2', '0.27035'."""
    value = float(value)
    if value == 0:
        return "0"
    if value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    for k, m in _PI_FRACTIONS:
        if value == k * math.pi / m:
            head = {1: "pi", -1: "-pi"}.get(k, f"{k}*pi")
            return head if m == 1 else f"{head}/{m}"
    return exact(value)


def matrix(t) -> str:
    """A 4x4 (or any 2-D) matrix literal, comma-separated so a '-' never reads as a minus sign."""
    return "[" + "; ".join(", ".join(number(v) for v in row) for row in t) + "]"


def vector(v, column: bool = False) -> str:
    """A row (or column) vector literal: '[0, -9.81, 1]'."""
    return "[" + ("; " if column else ", ").join(number(x) for x in v) + "]"


def dynamics_comment(conv) -> list[str]:
    """Comment lines naming what was merged into the bodies and the massless links."""
    dyn = conv.dynamics
    lines = [f"% mass note: {matlab_comment(note)}" for note in dyn.bodies.notes]
    if dyn.bodies.massless:
        names = ", ".join(matlab_comment(n) for n in dyn.bodies.massless)
        lines.append(f"% massless links (no <inertial>): {names}")
    return lines


def header(conv, command: str | None, title: str) -> list[str]:
    """The comment block every MATLAB script starts with."""
    lines = [f"% {matlab_comment(title)}"]
    lines += [f"% {key}: {matlab_comment(value)}" for key, value in common.provenance(conv, command)]
    return lines


def self_check_data(conv) -> list[str]:
    """MATLAB lines defining ``selfcheck_q`` (k x n) and ``selfcheck_T`` (4 x 4 x k)."""
    q, poses = samples.self_check(conv)
    lines = [
        "% Self-check data: sample joint values (zero pose first) and the poses the URDF's own",
        "% forward kinematics gives there (computed by baxter-dh from the URDF, not from the DH table).",
        "selfcheck_q = [" + "; ".join(", ".join(exact(v) for v in row) for row in q) + "];",
        "selfcheck_T = cat(3, ...",
    ]
    for k, pose in enumerate(poses):
        text = "[" + "; ".join(", ".join(exact(v) for v in row) for row in pose) + "]"
        lines.append(f"    {text}{', ...' if k < len(poses) - 1 else ');'}")
    return lines


def self_check_loop(pose_expression: str, what: str) -> list[str]:
    """The check: every sample's pose within the tolerance, else ``error``; NaN fails too."""
    tol = exact(samples.SELF_CHECK_TOLERANCE)
    return [
        "for selfcheck_k = 1:size(selfcheck_q, 1)",
        f"    selfcheck_d = abs({pose_expression} - selfcheck_T(:, :, selfcheck_k));",
        "    selfcheck_err = max(selfcheck_d(:));",
        "    % max() skips NaN, and a NaN pose must fail",
        "    if any(isnan(selfcheck_d(:)))",
        "        selfcheck_err = NaN;",
        "    end",
        f"    if ~(selfcheck_err <= {tol})",
        f"        error('baxter_dh:selfcheck', ['baxter-dh self-check failed: {what} differs from ' ...",
        f"            'the URDF pose by %g at sample %d (tolerance {tol})'], selfcheck_err, selfcheck_k);",
        "    end",
        "end",
    ]


def torque_check_data(conv, gravity) -> list[str]:
    """MATLAB lines defining ``selfcheck_qd``, ``selfcheck_qdd`` and ``selfcheck_tau`` (k x n)."""
    _, qd, qdd, tau = torque_self_check(conv, gravity)

    def rows(a) -> str:
        return "[" + "; ".join(", ".join(exact(v) for v in row) for row in a) + "]"

    return [
        "% Torque self-check data: joint rates and accelerations at the same samples, and the torques",
        "% the URDF chain's own inverse dynamics gives there (URDF joint frames and link inertials, not",
        "% this model) with the gravity above: N m (N for prismatic joints).",
        f"selfcheck_qd = {rows(qd)};",
        f"selfcheck_qdd = {rows(qdd)};",
        f"selfcheck_tau = {rows(tau)};",
    ]


def torque_check_loop(tau_expression: str, what: str) -> list[str]:
    """Every sample's torques within the tolerance, else ``error``; NaN fails too."""
    tol = exact(samples.SELF_CHECK_TOLERANCE)
    return [
        "for selfcheck_k = 1:size(selfcheck_q, 1)",
        f"    selfcheck_d = abs({tau_expression} - selfcheck_tau(selfcheck_k, :));",
        "    selfcheck_err = max(selfcheck_d(:));",
        "    if any(isnan(selfcheck_d(:)))",
        "        selfcheck_err = NaN;",
        "    end",
        f"    if ~(selfcheck_err <= {tol})",
        f"        error('baxter_dh:selfcheck', ['baxter-dh self-check failed: {what} differs from ' ...",
        "            'the URDF inverse dynamics by %g (N m; N for prismatic) at sample %d (tolerance "
        f"{tol})'], selfcheck_err, selfcheck_k);",
        "    end",
        "end",
    ]


# Names a pose variable must not take: the script's robot, its temporaries, and MATLAB's
# constants a user's next line may read (a pose named 'pi' would shadow pi).
_POSE_RESERVED = {VARIABLE, "L", "pi", "i", "j", "eps", "ans", "Inf", "NaN", "inf", "nan"}
_POSE_RESERVED.update(SELF_CHECK_VARIABLES, TORQUE_CHECK_VARIABLES)


def pose_names(poses, reserved=()) -> dict[str, str]:
    """SRDF pose name -> a MATLAB identifier, unique, none of ``reserved`` or the script's own."""
    from baxter_dh_cli.export.names import identifier

    taken = set(_POSE_RESERVED) | set(reserved)
    return {name: identifier(name, "matlab", taken) for name in poses}


def pose_lines(conv, values=None, reserved=()) -> list[str]:
    """``NAME = [q];`` per named pose (SRDF group_states), as RTB's mdl_* scripts define qz and
    qr; ``values``: name -> the row written (default: the pose's value per DH row)."""
    poses = getattr(conv, "poses", None) or {}
    if not poses:
        return []
    lines = ["% Named poses (SRDF group_states), one value per joint, as RTB's mdl_* scripts define qz, qr:"]
    for name, ident in pose_names(poses, reserved).items():
        q = conv.chain.expand(list(poses[name])) if values is None else values[name]
        note = "" if ident == name else f"  % {matlab_comment(name)}"
        lines.append(f"{ident} = [{', '.join(exact(v) for v in q)}];{note}")
    return lines

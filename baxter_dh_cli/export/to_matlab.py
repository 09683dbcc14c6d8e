"""A toolbox-free MATLAB/Octave function file: ``T = NAME_fkine(q)``, core language only.

For people without any toolbox, and for testing in GNU Octave. With mass properties the same
file gives the inverse dynamics, ``tau = NAME_fkine('rne', q, qd, qdd, g)``: a function file
exposes only its main function, so the torques are a mode of it (the header prints the one line
that makes a separate ``NAME_rne.m``). The file carries its own self-check (``NAME_fkine()`` or
``NAME_fkine('selfcheck')``: poses, and torques where there are masses) as local functions,
which MATLAB and Octave both allow in a function file.
"""

from __future__ import annotations

import re

import numpy as np

from baxter_dh_cli.errors import DHError
from baxter_dh_cli.export import common, matlab_common, samples
from baxter_dh_cli.export.common import exact, with_pi
from baxter_dh_cli.export.escape import matlab_comment, matlab_format_text
from baxter_dh_cli.export.names import MATLAB_KEYWORDS, MATLAB_MAX, identifier, shortened
from baxter_dh_cli.export.samples import base_gravity, torque_self_check

SUFFIX = "_fkine"

_LINK = {
    # Link i = Rz(theta) Tz(d) Tx(a) Rx(alpha)
    "standard": [
        "A = [ct, -st * ca, st * sa, a * ct",
        "     st, ct * ca, -ct * sa, a * st",
        "     0, sa, ca, d",
        "     0, 0, 0, 1];",
    ],
    # Link i = Rx(alpha) Tx(a) Rz(theta) Tz(d)
    "modified": [
        "A = [ct, -st, 0, a",
        "     st * ca, ct * ca, -sa, -sa * d",
        "     st * sa, ct * sa, ca, ca * d",
        "     0, 0, 0, 1];",
    ],
}


def function_name(conv) -> str:
    """NAME_fkine: the robot and chain name as a MATLAB identifier, within namelengthmax."""
    model = conv.model
    label = f"{model.robot}_{conv.chain_name or model.tip_link}"
    stem = shortened(identifier(label, "matlab"), MATLAB_MAX - len(SUFFIX), label).rstrip("_")
    return stem + SUFFIX


# The file's own local functions, and the functions it calls: a file (and so its main function)
# of one of these names would call itself or clash with its local function.
LOCAL_FUNCTIONS = frozenset(
    "check_joints pose rows row_rates model row_link dh_link inertials rne self_check".split()
)
CALLED = frozenset(
    "abs cos cross double error fprintf isempty ischar isnumeric isreal isvector max numel "
    "sin size strcmp struct zeros nargin nargout varargin pi".split()
)
_IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*")


def name_problem(name: str) -> str | None:
    """Why ``name`` cannot name the function file (and so the function), or None."""
    if not _IDENTIFIER.fullmatch(name) or len(name) > MATLAB_MAX:
        return (
            f"{name!r} is not a MATLAB function name (a letter, then letters, digits or _, "
            f"at most {MATLAB_MAX} characters); MATLAB and Octave call a function file by its file name"
        )
    if name in MATLAB_KEYWORDS:
        return f"{name!r} is a MATLAB keyword and cannot name a function"
    if name in LOCAL_FUNCTIONS or name in CALLED:
        return f"{name!r} is a function the file defines or calls; choose another file name"
    return None


def file_name(name: str) -> str:
    """A file name whose stem can name the function: ``name`` itself where it can, else its
    stem as an identifier (ur5-e.m -> ur5_e.m; pose.m -> pose_fkine.m)."""
    stem = name[: -len(".m")] if name.endswith(".m") else name
    if name_problem(stem) is None:
        return name
    original, stem = stem, identifier(stem, "matlab")
    if name_problem(stem) is not None:
        stem = shortened(stem, MATLAB_MAX - len(SUFFIX), original) + SUFFIX
    return stem + ".m"


def row_sources(model, rates: bool = False) -> list[str]:
    """MATLAB expressions for every row's joint value, in an order where masters come first.

    Returns the assignment lines; a mimic row reads its master's row (q_row = m * q_master +
    offset), or its offset alone when the master is outside the chain. With ``rates``, the lines
    for joint rates (or accelerations): a mimic row is m times its master's, a constant offset
    drops out, and a master outside the chain stands still.
    """
    rows = model.rows
    index = {row.joint: i for i, row in enumerate(rows)}
    variables = {name: k for k, name in enumerate(model.variables)}
    lines: dict[int, str] = {}

    def emit(i: int, path: tuple[int, ...] = ()) -> None:
        if i in lines:
            return
        row = rows[i]
        note = matlab_comment(row.joint)
        if row.mimic is None:
            lines[i] = f"qj({i + 1}) = q({variables[row.joint] + 1});  % {note}"
            return
        mimic = row.mimic
        master = index.get(mimic.joint)
        follows = matlab_comment(mimic.joint)
        if master is None:
            # As chain.expand: a master outside the chain stands at 0, so the offset alone.
            value = "0" if rates else exact(mimic.offset)
            lines[i] = f"qj({i + 1}) = {value};  % {note}: mimics '{follows}' (outside the chain: 0)"
            return
        if master in path:
            raise DHError(f"mimic joints form a cycle through '{row.joint}'")
        emit(master, path + (i,))
        offset = "" if rates else f" + {exact(mimic.offset)}"
        value = f"{exact(mimic.multiplier)} * qj({master + 1}){offset}"
        lines[i] = f"qj({i + 1}) = {value};  % {note}: mimics '{follows}'"

    for i in range(len(rows)):
        emit(i)
    return list(lines.values())


def _matrix(t, indent: str = "    ") -> list[str]:
    """A matrix literal, one row per line, every number exact."""
    body = [indent + ", ".join(exact(v) for v in row) for row in t]
    body[-1] += "];"
    return ["[ ...", *body]


def _table(name: str, rows, notes=None) -> list[str]:
    """``name = [ ... ];`` one row per line (or zeros(k, 0) for no columns), with row comments."""
    rows = np.asarray(rows, dtype=float)
    if rows.shape[1] == 0:
        return [f"{name} = zeros({rows.shape[0]}, 0);"]
    body = ["    " + ", ".join(exact(v) for v in row) for row in rows]
    body[-1] += "]"
    body = [line + ("" if notes is None else f"  % {notes[k]}") for k, line in enumerate(body)]
    body[-1] = body[-1].replace("]", "];", 1) if notes is None else body[-1].replace("]  %", "];  %", 1)
    return [f"{name} = [ ...", *body]


def render(conv, command: str | None = None, self_check: str | bool = "all", name: str | None = None) -> str:
    """The function file; ``name`` is the function's (the file's stem: MATLAB and Octave call a
    function file by its file name), by default NAME_fkine from the robot and chain."""
    self_check = samples.SelfCheck(self_check)  # all, poses or none
    model = conv.model
    if name is not None:
        problem = name_problem(name)
        if problem:
            raise DHError(f"-f matlab: {problem}")
    fname = function_name(conv) if name is None else name
    n, n_vars = len(model.rows), len(model.variables)
    upper = fname.upper()
    var_names = ", ".join(matlab_format_text(v) for v in model.variables) or "none"
    dyn = conv.dynamics
    gravity = None if dyn is None else base_gravity(conv)
    base_name, tip_name = matlab_comment(model.base_link), matlab_comment(model.tip_link)

    lines = [
        f"function out = {fname}(q, varargin)",
        f"%{upper} Forward kinematics{' and inverse dynamics' if dyn else ''} of robot "
        f"'{matlab_comment(model.robot)}', {base_name} -> {tip_name} ({model.convention} DH).",
        f"%   T = {upper}(q) is the 4x4 pose of link '{tip_name}' in link '{base_name}'",
        f"%   for q, a row or column vector of the {n_vars} independent joint values in the URDF's",
        "%   order, sign and zero (metres, radians):",
    ]
    lines += [f"%     q({k}) {matlab_comment(v)}" for k, v in enumerate(model.variables, start=1)]
    if n_vars != n:
        lines.append("%   Mimic joints are computed from their masters inside (see qj below).")
    if dyn is not None:
        stem = (fname[: -len(SUFFIX)] if fname.endswith(SUFFIX) else fname)[: MATLAB_MAX - len("_rne")]
        lines += [
            f"%   tau = {upper}('rne', q, qd, qdd) are the joint torques (N m; N for prismatic joints),",
            f"%   one per DH row ({n}), for joint values q, rates qd and accelerations qdd (vectors like q;",
            "%   a row q gives a row tau), by recursive Newton-Euler with the URDF's masses, under gravity",
            f"%   g0 = [{'; '.join(exact(v) for v in gravity)}] m/s^2 in link '{base_name}' "
            "(the URDF root's (0, 0, -9.81));",
            f"%   {upper}('rne', q, qd, qdd, g) under gravity g instead (3 values, in link '{base_name}').",
            "%   Rigid bodies only: no motor inertia, no friction.",
        ]
        if n_vars != n:
            lines.append("%   Mimic rows get their own torque: the coupling is not applied to torques.")
        lines += [
            f"%   For a function {stem}_rne(q, qd, qdd, g), save this one line as {stem}_rne.m:",
            f"%     function tau = {stem}_rne(varargin), tau = {fname}('rne', varargin{{:}}); end",
        ]
    if getattr(conv, "poses", None):
        shown = ", ".join(matlab_comment(v) for v in matlab_common.pose_names(conv.poses).values())
        lines.append(f"%   P = {upper}('poses') gives the named poses as fields of P: {shown}.")
    if self_check:
        k = len(samples.self_check(conv)[0])
        what = "poses and inverse dynamics torques" if dyn is not None and self_check.torques else "poses"
        lines += [
            f"%   {upper}() or {upper}('selfcheck') runs the self-check: it compares this function",
            f"%   with the URDF's own {what} at {k} configurations and raises an error beyond "
            f"{common.short_number(samples.SELF_CHECK_TOLERANCE)};",
            f"%   err = {upper}('selfcheck') returns the largest difference.",
        ]
    lines += [
        "%",
        f"%   Save this file as {fname}.m: MATLAB and Octave call a function file by its file name.",
        "%   Core language only: no toolbox needed; runs in MATLAB and GNU Octave.",
        "%",
        "%   Written by baxter-dh.",
    ]
    lines += [f"%   {k}: {matlab_comment(v)}" for k, v in common.provenance(conv, command)]
    lines += [
        "%",
        f"%   T = base * A1(q1) * ... * A{n}(q{n}) * tool, link i = {common.FORMULA[model.convention]};",
        "%   revolute: theta_i = theta + q_i + offset; prismatic: d_i = d + q_i + offset.",
    ]
    if dyn is not None:
        lines += ["%", *_dynamics_doc(conv)]
    lines.append("")

    if self_check:
        lines += [
            "if nargin == 0 || (ischar(q) && strcmp(q, 'selfcheck'))",
            "    err = self_check();",
            "    if nargout > 0",
            "        out = err;",
            "    end",
            "    return",
            "end",
        ]
    else:
        lines += [
            "if nargin == 0",
            f"    error('{fname}:noSelfCheck', '{fname}: q is required (a vector of {n_vars} joint "
            "values); this file was written without a self-check (--no-self-check)');",
            "end",
        ]
    poses = getattr(conv, "poses", None) or {}
    if poses:
        lines += [
            "if ischar(q) && strcmp(q, 'poses')",
            "    % Named poses (SRDF group_states), values of q as above (RTB's qz, qr as fields).",
            "    out = struct();",
        ]
        for name, ident in matlab_common.pose_names(poses).items():
            note = "" if ident == name else f"  % {matlab_comment(name)}"
            lines.append(f"    out.{ident} = [{', '.join(exact(v) for v in poses[name])}];{note}")
        lines += ["    return", "end"]
    usage = f"tau = {fname}(''rne'', q, qd, qdd) or {fname}(''rne'', q, qd, qdd, g)"
    lines.append("if ischar(q) && strcmp(q, 'rne')")
    if dyn is None:
        lines += [
            f"    error('{fname}:rne', '{fname}: this file was written without mass properties: "
            "no torques');",
        ]
    else:
        lines += [
            "    if nargin ~= 4 && nargin ~= 5",
            f"        error('{fname}:rne', '{fname}: torques are {usage}');",
            "    end",
            "    [m, r, I, g] = inertials();",
            "    if nargin == 5",
            "        g = varargin{4};",
            "        if ~(isnumeric(g) && isreal(g) && numel(g) == 3)",
            f"            error('{fname}:g', '{fname}: g must be a real vector of 3 values (gravity in link "
            f"''{matlab_format_text(model.base_link)}'', m/s^2), got %d values', numel(g));",
            "        end",
            "    end",
            "    q = varargin{1};",
            "    qd = varargin{2};",
            "    qdd = varargin{3};",
            "    check_joints(q, 'q');",
            "    check_joints(qd, 'qd');",
            "    check_joints(qdd, 'qdd');",
            "    out = rne(double(q(:)), double(qd(:)), double(qdd(:)), double(g(:)));",
            "    if size(q, 1) == 1  % a row q gives a row of torques",
            "        out = out.';",
            "    end",
        ]
    lines += [
        "    return",
        "end",
        "if nargin > 1",
        f"    error('{fname}:nargin', '{fname}: T = {fname}(q) takes one argument"
        + (f"; torques: {usage}');" if dyn is not None else "');"),
        "end",
        "check_joints(q, 'q');",
        "out = pose(double(q(:)));",
        "end",
        "",
        "",
        "function check_joints(v, name)",
        f"% An error unless v is a real vector of the {n_vars} independent joint values (or their rates).",
        f"if ~(isnumeric(v) && isreal(v) && (isvector(v) || isempty(v)) && numel(v) == {n_vars})",
        f"    error(['{fname}:' name], ['{fname}: ' name ' must be a real vector of {n_vars} joint values "
        f"({var_names}), got %d values'], numel(v));",
        "end",
        "end",
        "",
        "",
        "function T = pose(q)",
        "% The 4x4 pose for a column vector q of the independent joint values.",
        "[dh, base, tool] = model();",
        "qj = rows(q);",
        "T = base;",
        f"for i = 1:{n}",
        "    T = T * row_link(dh(i, :), qj(i));",
        "end",
        "T = T * tool;",
        "end",
        "",
        "",
        "function qj = rows(q)",
        "% Joint value of every row: the variables, and mimic rows from their masters.",
        f"qj = zeros({n}, 1);",
        *row_sources(model),
        "end",
        "",
        "",
    ]
    if dyn is not None:
        lines += [
            "function qj = row_rates(q)",
            "% Joint rate (or acceleration) of every row: mimic rows follow their masters'; offsets",
            "% drop out, and a master outside the chain stands still.",
            f"qj = zeros({n}, 1);",
            *row_sources(model, rates=True),
            "end",
            "",
            "",
        ]
    lines += [
        "function [dh, base, tool] = model()",
        "% One row per link: theta, d, a, alpha, offset, sigma (0 revolute, 1 prismatic).",
        "dh = [ ...",
    ]
    for i, row in enumerate(model.rows, start=1):
        values = [row.theta, row.d, row.a, row.alpha, row.offset]
        angles = (0, 3, 4) if row.type == "revolute" else (0, 3)  # theta, alpha (offset: revolute)
        cells = ", ".join(with_pi(v) if k in angles else exact(v) for k, v in enumerate(values))
        cells += f", {0 if row.type == 'revolute' else 1}"
        qlim = "no limits" if row.qlim is None else f"qlim [{exact(row.qlim[0])}, {exact(row.qlim[1])}]"
        lines.append(f"    {cells}  % {i} {matlab_comment(row.joint)} ({row.type}, {qlim})")
    lines[-1] = lines[-1].replace("  %", "];  %", 1)
    lines.append(f"base = {_matrix(model.base)[0]}  % {base_name} -> frame 0")
    lines += _matrix(model.base)[1:]
    lines.append(f"tool = {_matrix(model.tool)[0]}  % frame {n} -> {tip_name}")
    lines += _matrix(model.tool)[1:]
    lines += [
        "end",
        "",
        "",
        "function A = row_link(row, qi)",
        "% The transform of one DH row (theta, d, a, alpha, offset, sigma) at joint value qi.",
        "if row(6) == 0",
        "    A = dh_link(row(1) + qi + row(5), row(2), row(3), row(4));",
        "else",
        "    A = dh_link(row(1), row(2) + qi + row(5), row(3), row(4));",
        "end",
        "end",
        "",
        "",
        "function A = dh_link(theta, d, a, alpha)",
        f"% One {model.convention} DH link: {common.FORMULA[model.convention]}.",
        "ct = cos(theta);",
        "st = sin(theta);",
        "ca = cos(alpha);",
        "sa = sin(alpha);",
        *_LINK[model.convention],
        "end",
    ]
    if dyn is not None:
        lines += ["", "", *_inertials(conv, gravity), "", "", *_rne(model)]
    if self_check:
        lines += ["", "", *_self_check(conv, fname, gravity if self_check.torques else None)]
    return "\n".join(lines) + "\n"


def _dynamics_doc(conv) -> list[str]:
    """The header's paragraph on the mass properties and what was merged."""
    model, dyn = conv.model, conv.dynamics
    standard = model.convention == "standard"
    frame = "distal DH frame i, on axis i+1" if standard else "proximal DH frame i, on axis i"
    lines = [
        "%   Mass properties (see inertials below): per link, m (kg), the centre of mass r (m) and the",
        "%   3x3 inertia I about the centre of mass (kg m^2), in the link's frame, the " + frame + ";",
        "%   every link rigidly attached to a moving body is merged into it.",
    ]
    lines += [f"%   mass note: {matlab_comment(note)}" for note in dyn.bodies.notes]
    if dyn.bodies.massless:
        massless = ", ".join(matlab_comment(x) for x in dyn.bodies.massless)
        lines.append(f"%   massless links (no <inertial>): {massless}")
    return lines


def _inertials(conv, gravity) -> list[str]:
    model, dyn = conv.model, conv.dynamics
    n = len(model.rows)
    names = [f"{i} {matlab_comment(r.joint)}" for i, r in enumerate(model.rows, start=1)]
    lines = [
        "function [m, r, I, g0] = inertials()",
        "% Mass properties of link i in its DH frame i: mass m(i) (kg), centre of mass r(i, :) (m),",
        "% inertia I(:, :, i) about the centre of mass, in frame i's axes (kg m^2); and g0, the",
        f"% default gravity in link '{matlab_comment(model.base_link)}' (m/s^2): the URDF root's "
        "(0, 0, -9.81).",
        *_table("m", [[b.m] for b in dyn.inertials], names),
        *_table("r", [b.r for b in dyn.inertials], names),
        f"I = zeros(3, 3, {n});",
    ]
    for i, body in enumerate(dyn.inertials, start=1):
        block = _matrix(body.I)
        lines.append(f"I(:, :, {i}) = {block[0]}  % {names[i - 1]}")
        lines += block[1:]
    lines += [f"g0 = [{'; '.join(exact(v) for v in gravity)}];", "end"]
    return lines


def _rne(model) -> list[str]:
    n = len(model.rows)
    # Joint i turns about the z axis of DH frame i-1 (standard) or i (modified); F(:, :, j + 1) is frame j.
    axis_frame = "i" if model.convention == "standard" else "i + 1"
    which = "i-1" if model.convention == "standard" else "i"
    return [
        "function tau = rne(q, qd, qdd, g)",
        "% Joint torques, one per DH row, by recursive Newton-Euler in the base link's coordinates.",
        "[dh, base] = model();",
        "[m, r, I] = inertials();",
        "qj = rows(q);",
        "qdj = row_rates(qd);",
        "qddj = row_rates(qdd);",
        "% DH frames 0..N in the base link: F(:, :, j + 1) is frame j.",
        f"F = zeros(4, 4, {n + 1});",
        "F(:, :, 1) = base;",
        f"for i = 1:{n}",
        "    F(:, :, i + 1) = F(:, :, i) * row_link(dh(i, :), qj(i));",
        "end",
        "% Outwards: each body's motion; the base accelerates at -g, which is what gravity does.",
        f"u = zeros(3, {n});  % joint axes",
        f"o = zeros(3, {n});  % a point on each axis",
        f"c = zeros(3, {n});  % centres of mass",
        f"f = zeros(3, {n});  % force on each body, m times its centre's acceleration",
        f"n = zeros(3, {n});  % moment on each body about its centre of mass",
        "w = zeros(3, 1);  % angular velocity",
        "dw = zeros(3, 1);  % angular acceleration",
        "acc = -g;  % acceleration of the point o(:, i) of the body",
        f"for i = 1:{n}",
        f"    Fa = F(:, :, {axis_frame});  % joint i turns or slides along z of frame {which}",
        "    u(:, i) = Fa(1:3, 3);",
        "    o(:, i) = Fa(1:3, 4);",
        "    if i > 1",
        "        p = o(:, i) - o(:, i - 1);",
        "        acc = acc + cross(dw, p) + cross(w, cross(w, p));",
        "    end",
        "    if dh(i, 6) == 0",
        "        dw = dw + u(:, i) * qddj(i) + cross(w, u(:, i) * qdj(i));",
        "        w = w + u(:, i) * qdj(i);",
        "    else",
        "        acc = acc + u(:, i) * qddj(i) + 2 * cross(w, u(:, i) * qdj(i));",
        "    end",
        "    R = F(1:3, 1:3, i + 1);",
        "    c(:, i) = R * r(i, :)' + F(1:3, 4, i + 1);",
        "    Ic = R * I(:, :, i) * R';",
        "    p = c(:, i) - o(:, i);",
        "    f(:, i) = m(i) * (acc + cross(dw, p) + cross(w, cross(w, p)));",
        "    n(:, i) = Ic * dw + cross(w, Ic * w);",
        "end",
        "% Inwards: the wrench joint i carries (about o(:, i)), projected on its axis.",
        f"tau = zeros({n}, 1);",
        "fi = zeros(3, 1);",
        "ni = zeros(3, 1);",
        f"onext = o(:, {n});",
        f"for i = {n}:-1:1",
        "    ni = n(:, i) + cross(c(:, i) - o(:, i), f(:, i)) + ni + cross(onext - o(:, i), fi);",
        "    fi = f(:, i) + fi;",
        "    if dh(i, 6) == 0",
        "        tau(i) = u(:, i)' * ni;",
        "    else",
        "        tau(i) = u(:, i)' * fi;",
        "    end",
        "    onext = o(:, i);",
        "end",
        "end",
    ]


def _self_check(conv, fname: str, gravity) -> list[str]:
    q, poses = samples.self_check(conv)
    k, n_vars = q.shape
    tol = common.short_number(samples.SELF_CHECK_TOLERANCE)
    lines = [
        "function err = self_check()",
        "% Compare pose() with the URDF's own poses (from its joint origins and axes, not from",
        f"% this DH table) at the zero pose and {k - 1} random configurations; error beyond {tol}.",
        "% Q(k, :) is configuration k; P(:, :, k) the URDF's pose there.",
        *_table("Q", q),
        f"P = zeros(4, 4, {k});",
    ]
    for j, pose in enumerate(poses, start=1):
        m = _matrix(pose)
        lines.append(f"P(:, :, {j}) = {m[0]}")
        lines += m[1:]
    lines += [
        "err = 0;",
        "for k = 1:size(Q, 1)",
        "    e = max(max(abs(pose(Q(k, :)') - P(:, :, k))));",
        f"    if ~(e <= {tol})",
        f"        error('{fname}:selfcheck', ['{fname} self-check FAILED: configuration %d differs "
        f"from the URDF''s pose by %g (tolerance {tol}); this file does not reproduce the URDF'], k, e);",
        "    end",
        "    err = max(err, e);",
        "end",
    ]
    what = ""
    if gravity is not None:
        _, qd, qdd, tau = torque_self_check(conv, gravity)
        what = " (poses and torques)"
        lines += [
            "% And rne() against the URDF chain's own inverse dynamics (URDF joint frames and link",
            "% inertials, not this table) there, with rates QD(k, :), accelerations QDD(k, :) and the",
            "% default gravity g0: TAU(k, :) are the torques (N m; N for prismatic joints).",
            *_table("QD", qd),
            *_table("QDD", qdd),
            *_table("TAU", tau),
            "[m, r, I, g0] = inertials();",
            "for k = 1:size(Q, 1)",
            "    e = max(abs(rne(Q(k, :)', QD(k, :)', QDD(k, :)', g0) - TAU(k, :)'));",
            f"    if ~(e <= {tol})",
            f"        error('{fname}:selfcheck', ['{fname} self-check FAILED: the torques at state %d differ "
            f"from the URDF''s inverse dynamics by %g N m (tolerance {tol}); this file does not reproduce "
            "the URDF'], k, e);",
            "    end",
            "    err = max(err, e);",
            "end",
        ]
    lines += [
        f"fprintf('{fname} self-check passed: %d configurations{what}, largest difference %g "
        f"(tolerance {tol})\\n', size(Q, 1), err);",
        "end",
    ]
    return lines

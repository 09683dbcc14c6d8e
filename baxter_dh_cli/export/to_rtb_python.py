"""A Python script for Peter Corke's Robotics Toolbox for Python: ``robot``, a DHRobot.

The script defines ``robot`` (RevoluteDH/PrismaticDH links, or RevoluteMDH/PrismaticMDH for
modified DH), ``base`` and ``tool`` (spatialmath SE3 from the exact 4x4 numbers), ``name``;
importing it runs the self-check, running it prints the robot. Where the conversion has mass
properties, each link carries ``m``, ``r`` and ``I`` (DHLink: I about the centre of mass, in the
link frame's axes, exactly the DH-frame values) and ``robot.gravity`` is the base-frame gravity,
so ``robot.rne`` gives the URDF's rigid-body torques; the self-check then also compares those.
"""

from __future__ import annotations

from baxter_dh_cli.errors import DHError
from baxter_dh_cli.export import common, samples
from baxter_dh_cli.export.common import exact, with_pi
from baxter_dh_cli.export.escape import python_comment, python_docstring, python_string
from baxter_dh_cli.export.names import identifier
from baxter_dh_cli.export.samples import base_gravity, torque_self_check

# Names the script itself defines or imports: link variables must not take them.
_RESERVED = {
    "np",
    "DHRobot",
    "DHRobotPythonRNE",
    "RevoluteDH",
    "PrismaticDH",
    "RevoluteMDH",
    "PrismaticMDH",
    "SE3",
    "robot",
    "base",
    "tool",
    "gravity",
    "name",
    "links",
    "joint_names",
    "self_check",
    "SELF_CHECK_Q",
    "SELF_CHECK_POSES",
    "SELF_CHECK_QD",
    "SELF_CHECK_QDD",
    "SELF_CHECK_TAU",
    "SELF_CHECK_TOLERANCE",
}
WIDTH = 110
# roboticstoolbox's compiled rne (ne.c, shared with the MATLAB toolbox's MEX) mishandles a
# prismatic first joint: standard DH adds gravity into the joint acceleration vector it reuses
# for every later joint; modified DH gives link 1 the joint rate as an angular velocity and
# skips its rotation and acceleration. Its own pure-Python rne_python is right (the tests
# compare both with pinocchio), so such a robot computes torques with it.
PYTHON_RNE = "DHRobotPythonRNE"
_PYTHON_RNE_CLASS = [
    "",
    f"class {PYTHON_RNE}(DHRobot):",
    '    """A DHRobot whose rne is the toolbox\'s own pure-Python rne_python.',
    "",
    "    roboticstoolbox's compiled rne (ne.c) mishandles a prismatic first joint; rne_python",
    "    does not (the self-check compares it with the URDF's inverse dynamics).",
    '    """',
    "",
    "    def rne(self, q, qd=None, qdd=None, gravity=None, fext=None, base_wrench=False):",
    "        return self.rne_python(q, qd, qdd, gravity=gravity, fext=fext, base_wrench=base_wrench)",
]


def robot_name(conv) -> str:
    """The robot and chain name as a Python identifier: 'baxter_left'."""
    model = conv.model
    return identifier(f"{model.robot}_{conv.chain_name or model.tip_link}", "python")


def _matrix(t, indent: str) -> list[str]:
    """A 4x4 nested list literal, one row per line, every number exact."""
    rows = [f"{indent}    [{', '.join(exact(v) for v in row)}]," for row in t]
    return [f"{indent}[", *rows, f"{indent}]"]


def _call(target: str, func: str, args: list[str], note: str = "") -> list[str]:
    """``target = func(args)`` on one line, or wrapped as ruff would wrap it (line length 110)."""
    one = f"{target} = {func}({', '.join(args)})"
    if len(one) + len(note) <= WIDTH:
        return [one + note]
    head = [note.strip()] if note else []
    inner = "    " + ", ".join(args)
    if len(inner) <= WIDTH:
        return [*head, f"{target} = {func}(", inner, ")"]
    return [*head, f"{target} = {func}(", *[f"    {a}," for a in args], ")"]


def _link(row, modified: bool) -> tuple[str, list[str]]:
    """(RevoluteDH etc., its arguments) for one row; the constant part of the joint's coordinate
    joins offset."""
    kind = ("Revolute" if row.type == "revolute" else "Prismatic") + ("MDH" if modified else "DH")
    if row.type == "revolute":
        # The solver stores theta as 0 for revolute rows; folding it into offset keeps any other value.
        args = [f"d={exact(row.d)}", f"a={exact(row.a)}", f"alpha={with_pi(row.alpha, 'np.pi')}"]
        offset = row.theta + row.offset if row.theta else row.offset
        args.append(f"offset={with_pi(offset, 'np.pi')}")
    else:
        args = [f"theta={with_pi(row.theta, 'np.pi')}", f"a={exact(row.a)}"]
        args.append(f"alpha={with_pi(row.alpha, 'np.pi')}")
        offset = row.d + row.offset if row.d else row.offset
        args.append(f"offset={exact(offset)}")
    if row.qlim is not None:
        args.append(f"qlim=[{exact(row.qlim[0])}, {exact(row.qlim[1])}]")
    return kind, args


def _vector(v) -> str:
    return "[" + ", ".join(exact(x) for x in v) + "]"


# The public attributes of an RTB-Python DHRobot and Robot (roboticstoolbox 1.x;
# tests/test_srdf_poses.py checks the list against the one installed): addconfiguration_attr
# sets the pose as an attribute, so a pose named 'fkine' or 'n' would replace the robot's own.
ROBOT_ATTRIBUTES = frozenset(
    """
    A T URDF a accel accel_x addconfiguration addconfiguration_attr alpha analytic_ik attach
    attach_to base base_link basemesh cinertia closest_point collided comment config_validate
    configs configurations_str control_mode copy coriolis coriolis_x d default_backend delete_rne
    dfs_links dhunique dotfile dynamics dynamics_list dynchanged ee_links ets fdyn fellipse fkine
    fkine_all fkine_geometry fkine_path friction get_path graph gravity gravload gravload_x grippers
    hascollision hasdynamics hasgeometry hessian0 hessiane hierarchy ik_GN ik_LM ik_NR ikine_6s
    ikine_GN ikine_LM ikine_NR ikine_QP ikine_analytic inertia inertia_x iscollided islimit
    isprismatic isrevolute isselfcollided isspherical itorque jacob0 jacob0_analytical jacob0_dot
    jacobe jacobm joint_velocity_damper jointdynamics jtraj keywords link_collision_damper link_dict
    linkcolormap links manipulability manufacturer mdh n name nbranches nlinks nofriction offset
    partial_fkine0 payload payload_capacity perturb plot plot_ellipse plot_fellipse plot_vellipse
    prismaticjoints q qd qdd qlim r random_q reach revolutejoints rne rne_python scene_children
    scene_parent segments set_default_backend showgraph structure symbolic teach theta todegrees
    tool toradians tree tree_children twists update urdf_filepath urdf_string vellipse
    vision_collision_damper
    """.split()
)


def pose_names(poses) -> dict[str, str]:
    """SRDF pose name -> a Python identifier that is no attribute of an RTB robot (unique)."""
    taken = set(ROBOT_ATTRIBUTES)
    return {name: identifier(name, "python", taken) for name in poses}


def pose_lines(conv, target: str = "robot", per: str = "link") -> list[str]:
    """``target.addconfiguration_attr(name, q)`` per named pose (SRDF group_states), so that
    ``robot.tuck`` and ``robot.configs["tuck"]`` work as RTB's own ``qz``, ``qr``; q has a value per
    link (mimic rows follow their masters; ``per`` says so: "joint" in the ETS export, whose
    robot has a link per moving joint only). Shared by the DHRobot and the ETS exports."""
    poses = getattr(conv, "poses", None) or {}
    if not poses:
        return []
    lines = [
        f"# Named poses (SRDF group_states), one value per {per}: robot.NAME and robot.configs['NAME'],",
        "# as RTB's own models define qz and qr.",
    ]
    for name, attr in pose_names(poses).items():
        q = conv.chain.expand(list(poses[name]))
        note = "" if attr == name else f"  # {python_comment(name)}"
        lines.append(f"{target}.addconfiguration_attr({python_string(attr)}, np.array({_vector(q)})){note}")
    return lines


def _call_with_inertial(target: str, func: str, args: list[str], body, note: str = "") -> list[str]:
    """``target = func(kinematics, m=, r=, I=)`` over several lines: I one row per line."""
    head = [note.strip()] if note else []
    kinematics = "    " + ", ".join(args) + ","
    lines = [*head, f"{target} = {func}("]
    lines += [kinematics] if len(kinematics) <= WIDTH else [f"    {a}," for a in args]
    lines += [f"    m={exact(body.m)}, r={_vector(body.r)},", "    I=["]
    lines += [f"        {_vector(row)}," for row in body.I]
    lines += ["    ],", ")"]
    return lines


def render(conv, command: str | None = None, self_check: str | bool = "all") -> str:
    self_check = samples.SelfCheck(self_check)  # all, poses or none
    model = conv.model
    for row in model.rows:
        if row.mimic is not None:
            raise DHError(
                f"rtb-python cannot express mimic joint '{row.joint}' (follows '{row.mimic.joint}'): "
                f"a DHRobot has one independent variable per link; convert a chain without it "
                f"(--base/--tip), or use -f matlab"
            )
    modified = model.convention == "modified"
    name = robot_name(conv)
    n = len(model.rows)
    kinds = sorted(
        {
            ("Revolute" if r.type == "revolute" else "Prismatic") + ("MDH" if modified else "DH")
            for r in model.rows
        }
    )

    doc = [
        f"Robotics Toolbox for Python model of robot '{python_docstring(model.robot)}', "
        f"{python_docstring(model.base_link)} -> {python_docstring(model.tip_link)} ({model.convention} DH).",
        "",
        f"Written by baxter-dh. Save it as a module, e.g. {name}.py: ``import {name}`` gives",
        "``robot``, a roboticstoolbox DHRobot (and ``base``, ``tool``, ``name``, ``joint_names``);",
        f"``python {name}.py`` prints the robot.",
    ]
    dyn = conv.dynamics
    gravity = None if dyn is None else base_gravity(conv)
    check_torques = samples.has_torque_check(conv, self_check)
    if self_check:
        k, tol = len(samples.self_check(conv)[0]), common.short_number(samples.SELF_CHECK_TOLERANCE)
        doc += [
            "Either way the self-check runs first: robot.fkine must reproduce the URDF's own poses",
            f"at {k} configurations to {tol}, or it raises RuntimeError"
            + ("; so must robot.rne" if check_torques else "."),
        ]
        if check_torques:
            doc.append(f"the URDF's inverse dynamics torques at {k} states (q, qd, qdd), to 1e-9 N m.")
    doc += [""]
    doc += [f"{k}: {python_docstring(v)}" for k, v in common.provenance(conv, command)]
    doc += [
        "",
        "q = the URDF's joint values (same order, sign and zero), metres and radians:",
        "    " + ", ".join(f"q{i} {python_docstring(r.joint)}" for i, r in enumerate(model.rows, start=1)),
        f"fkine(q) = base * A1(q1) * ... * A{n}(q{n}) * tool, link i = {common.FORMULA[model.convention]};",
        "revolute: theta_i = q_i + offset; prismatic: d_i = q_i + offset.",
    ]
    if dyn is not None:
        doc += ["", *_dynamics_doc(conv, gravity)]
    # A raw docstring: every name and path in it went through python_docstring, which leaves no
    # double quote and no backslash that could end it.
    lines = ['r"""' + doc[0], *doc[1:], '"""', ""]
    lines += [
        "import numpy as np",
        f"from roboticstoolbox import DHRobot, {', '.join(kinds)}",
        "from spatialmath import SE3",
        "",
        f"name = {python_string(name)}",
        "# The URDF's joint names, one per link (DHRobot names its links link1, link2, ...).",
        f"joint_names = [{', '.join(python_string(r.joint) for r in model.rows)}]",
        "",
        "# One link per joint, in the URDF's order.",
    ]
    taken = set(_RESERVED)
    variables = []
    for row in model.rows:
        var = identifier(row.joint, "python", taken)
        variables.append(var)
        note = "" if var == row.joint else f"  # {python_comment(row.joint)}"
        if dyn is None:
            lines += _call(var, *_link(row, modified), note)
        else:
            lines += _call_with_inertial(var, *_link(row, modified), dyn.inertials[len(variables) - 1], note)
    lines += [
        "",
        "# Exact 4x4 numbers; check=False keeps them as they are (SE3 would re-check orthogonality).",
        f"# base: {python_comment(model.base_link)} -> frame 0; "
        f"tool: frame {n} -> {python_comment(model.tip_link)}.",
        "base = SE3(",
        "    np.array(",
        *_matrix(model.base, "        "),
        "    ),",
        "    check=False,",
        ")",
        "tool = SE3(",
        "    np.array(",
        *_matrix(model.tool, "        "),
        "    ),",
        "    check=False,",
        ")",
        "",
    ]
    robot_args = [f"[{', '.join(variables)}]", "name=name", "base=base", "tool=tool"]
    if dyn is not None:
        lines += [
            "# Gravity in the base link frame (m/s^2): the URDF root's (0, 0, -9.81) through the joints",
            "# above the base (at zero); robot.rne uses it unless given gravity=...",
            f"gravity = {_vector(gravity)}",
            "",
        ]
        robot_args.append("gravity=gravity")
    robot_class = "DHRobot"
    if dyn is not None and model.rows and model.rows[0].type == "prismatic":
        robot_class = PYTHON_RNE
        lines += [*_PYTHON_RNE_CLASS, "", ""]
    lines += _call("robot", robot_class, robot_args)
    poses = pose_lines(conv)
    if poses:
        lines += ["", *poses]
    if self_check:
        lines += ["", *_self_check(conv, gravity if check_torques else None)]
    lines += ["", "", 'if __name__ == "__main__":', "    print(robot)"]
    if self_check:
        what = " (poses and torques)" if check_torques else ""
        lines += [
            f'    print(f"self-check passed: {{len(SELF_CHECK_Q)}} configurations{what}, "',
            '          f"largest difference {self_check():.3g} (tolerance {SELF_CHECK_TOLERANCE:g})")',
        ]
    return "\n".join(lines) + "\n"


def _array(name: str, rows) -> list[str]:
    return [f"{name} = np.array(", "    [", *[f"        {_vector(row)}," for row in rows], "    ]", ")"]


def _self_check(conv, gravity, model: str = "DH table") -> list[str]:
    """The self-check's data and code; torques too where ``gravity`` is given. ``model`` names
    what the script's robot is built from (the ETS export's is not a DH table)."""
    q, poses = samples.self_check(conv)
    lines = [
        "# The self-check: the URDF's own poses (from its joint origins and axes, not from this",
        f"# {model}) at the zero pose and {len(q) - 1} random configurations.",
        f"SELF_CHECK_TOLERANCE = {exact(samples.SELF_CHECK_TOLERANCE)}",
        *_array("SELF_CHECK_Q", q),
        "SELF_CHECK_POSES = np.array(",
        "    [",
    ]
    for pose in poses:
        lines += [*_matrix(pose, "        ")]
        lines[-1] += ","
    lines += ["    ]", ")"]
    if gravity is not None:
        _, qd, qdd, tau = torque_self_check(conv, gravity)
        lines += [
            "# And the URDF chain's own inverse dynamics (URDF joint frames and link inertials) there,",
            "# with joint rates SELF_CHECK_QD, accelerations SELF_CHECK_QDD and gravity as above:",
            "# torques in N m (N for prismatic joints).",
            *_array("SELF_CHECK_QD", qd),
            *_array("SELF_CHECK_QDD", qdd),
            *_array("SELF_CHECK_TAU", tau),
        ]
    lines += [
        "",
        "",
        "def self_check(tolerance=SELF_CHECK_TOLERANCE):",
        f'    """Largest difference of robot.fkine{" and robot.rne" if gravity is not None else ""} from '
        'the URDF\'s; RuntimeError beyond tolerance."""',
        "    worst = 0.0",
        "    for k in range(len(SELF_CHECK_Q)):",
        "        q, expected = SELF_CHECK_Q[k], SELF_CHECK_POSES[k]",
        "        error = float(np.max(np.abs(robot.fkine(q).A - expected)))",
        "        if not error <= tolerance:  # also catches NaN",
        "            raise RuntimeError(",
        '                f"{name} self-check FAILED: configuration {k} ({q.tolist()}) differs from the "',
        '                f"URDF\'s pose by {error:.3g} (tolerance {tolerance:g}); this model does not "',
        '                "reproduce the URDF"',
        "            )",
        "        worst = max(worst, error)",
    ]
    if gravity is not None:
        lines += [
            "    tau = robot.rne(SELF_CHECK_Q, SELF_CHECK_QD, SELF_CHECK_QDD)  # with robot.gravity",
            "    for k in range(len(SELF_CHECK_Q)):",
            "        error = float(np.max(np.abs(tau[k] - SELF_CHECK_TAU[k])))",
            "        if not error <= tolerance:  # also catches NaN",
            "            raise RuntimeError(",
            '                f"{name} self-check FAILED: robot.rne at state {k} (q = "',
            '                f"{SELF_CHECK_Q[k].tolist()}) differs from the URDF\'s inverse dynamics by "',
            '                f"{error:.3g} N m (tolerance {tolerance:g}); this toolbox\'s rne does not "',
            '                "reproduce the URDF"',
            "            )",
            "        worst = max(worst, error)",
        ]
    lines += [
        "    return worst",
        "",
        "",
        "self_check()",
    ]
    return lines


def _dynamics_doc(conv, gravity) -> list[str]:
    """The docstring's paragraph on m, r, I, gravity and what was merged."""
    model, dyn = conv.model, conv.dynamics
    standard = model.convention == "standard"
    frame = "distal DH frame i, on axis i+1" if standard else "proximal DH frame i, on axis i"
    lines = [
        "Dynamics: each link carries m (kg), r (m), the centre of mass in the link frame, and I (kg m^2),",
        f"the 3x3 inertia about the centre of mass in the link frame's axes; the link frame is the {frame}.",
        "Every link rigidly attached to a moving body is merged into it.",
        f"robot.gravity = {_vector(gravity)} m/s^2: the URDF root's (0, 0, -9.81) in the base frame.",
        "tau = robot.rne(q, qd, qdd) gives the rigid-body joint torques (N m; N for prismatic joints):",
        "no motor inertia or friction (the toolbox's defaults Jm = B = Tc = 0, G = 1).",
    ]
    lines += [f"mass note: {python_docstring(note)}" for note in dyn.bodies.notes]
    if dyn.bodies.massless:
        massless = ", ".join(python_docstring(n) for n in dyn.bodies.massless)
        lines.append(f"massless links (no <inertial>): {massless}")
    return lines

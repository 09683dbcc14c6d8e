"""A Python script for the Robotics Toolbox for Python: ``robot``, a ``Robot`` built from an ETS.

No DH table: the chain's URDF joints as written, each ``<origin>`` as ``ET.tx/ty/tz`` and
``ET.Rz(yaw) * ET.Ry(pitch) * ET.Rx(roll)`` (URDF's rpy), each moving joint as its own ``ET``:
``ET.Rx/Ry/Rz`` or ``ET.tx/ty/tz`` (``flip=True`` for a negative axis) where the axis is a
coordinate axis, and otherwise a constant rotation that turns z onto the axis, ``ET.Rz()`` (or
``ET.tz()``) and, at the start of the next link, the rotation back. So it is exact where a DH
table is ill-conditioned (nearly parallel axes, calibrated descriptions).

The script defines ``robot`` (an ``roboticstoolbox.Robot`` of ``Link`` objects: the chain's base
link, one link per moving joint named after its child link, and the tip link where fixed joints
follow the last moving joint), ``name`` and ``joint_names``; each moving link carries ``qlim``
and the mass properties of its body (``m``, ``r``, ``I`` in the link frame), and ``robot.gravity``
is the base-frame gravity. Importing it runs the self-check: ``robot.fkine`` against the URDF's
own poses (and ``robot.rne`` against the URDF's inverse dynamics where there is mass).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from baxter_dh_cli.errors import DHError
from baxter_dh_cli.export import common, samples
from baxter_dh_cli.export.common import exact, with_pi
from baxter_dh_cli.export.escape import python_comment, python_docstring, python_string
from baxter_dh_cli.export.names import identifier
from baxter_dh_cli.export.samples import base_gravity
from baxter_dh_cli.model import transforms as tf

WIDTH = 110
# Names the script defines or imports: link variables must not take them.
_RESERVED = {
    "np",
    "ET",
    "ETS",
    "Link",
    "Robot",
    "robot",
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
# An rpy decomposition is kept where it rebuilds the origin's rotation to this (else ET.SE3).
_RPY_EXACT = 1e-15
_AXES = ("x", "y", "z")


@dataclass(frozen=True, slots=True)
class Elementary:
    """One elementary transform: kind 'tx'..'Rz' (or 'SE3', a constant 4x4), a constant value,
    or the joint variable (``value`` None) with ``flip``."""

    kind: str
    value: float | None = None
    flip: bool = False
    matrix: np.ndarray | None = None  # for 'SE3'

    def text(self) -> str:
        if self.kind == "SE3":
            assert self.matrix is not None
            rows = ", ".join("[" + ", ".join(exact(v) for v in row) + "]" for row in self.matrix)
            return f"ET.SE3(np.array([{rows}]))"
        if self.value is None:
            return f"ET.{self.kind}(flip=True)" if self.flip else f"ET.{self.kind}()"
        shown = with_pi(self.value, "np.pi") if self.kind.startswith("R") else exact(self.value)
        return f"ET.{self.kind}({shown})"

    def matrix_at(self, q: np.ndarray) -> np.ndarray:
        """(..., 4, 4) for joint values q (a constant ignores them)."""
        if self.kind == "SE3":
            assert self.matrix is not None
            return np.broadcast_to(self.matrix, q.shape + (4, 4))
        v = np.broadcast_to(np.asarray(self.value if self.value is not None else 0.0), q.shape)
        if self.value is None:
            v = -q if self.flip else q
        if self.kind.startswith("R"):
            return {"Rx": tf.rotx, "Ry": tf.roty, "Rz": tf.rotz}[self.kind](v)
        t = np.zeros(q.shape + (4, 4))
        t[..., 0, 0] = t[..., 1, 1] = t[..., 2, 2] = t[..., 3, 3] = 1.0
        t[..., _AXES.index(self.kind[1]), 3] = v
        return t


@dataclass(frozen=True, slots=True)
class LinkSpec:
    """One Link of the script: its ETS (the joint's ET last, if it moves) and where it is."""

    name: str  # the URDF link whose frame it is (or '<child> (axis)': see module docstring)
    ets: tuple[Elementary, ...]
    joint: int | None = None  # index into chain.joints
    turn: np.ndarray | None = None  # 4x4: URDF child link frame -> this link's frame (an axis off x/y/z)


def origin_ets(t: np.ndarray, written: tuple[list[float], list[float]] | None = None) -> list[Elementary]:
    """A URDF <origin> as tx, ty, tz, Rz(yaw), Ry(pitch), Rx(roll), zeros left out.

    ``written``: the origin's (xyz, rpy) as the file writes them, used where they give ``t``
    (so a calibrated rpy stays the 16 digits it was); else rpy from ``t``, and ET.SE3 where no
    rpy rebuilds ``t`` exactly (never for an origin yourdfpy parsed).
    """
    if written is not None:
        xyz, rpy = written
        if np.max(np.abs(tf.origin(xyz, rpy) - t)) <= _RPY_EXACT:
            return _named(xyz, rpy)
    r = t[:3, :3]
    if np.array_equal(r, np.eye(3)):
        return _named(t[:3, 3], (0.0, 0.0, 0.0))
    # The atan2 forms keep full precision even at pitch = ±90° for a matrix built from rpy
    # (yourdfpy's): every entry is a product with cos(pitch), not a difference.
    pitch = math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0]))
    roll = math.atan2(r[2, 1], r[2, 2])
    yaw = math.atan2(r[1, 0], r[0, 0])
    rebuilt = tf.rpy(roll, pitch, yaw)[:3, :3]
    if np.max(np.abs(rebuilt - r)) > _RPY_EXACT:
        return [Elementary("SE3", matrix=np.array(t, dtype=float))]
    return _named(t[:3, 3], (roll, pitch, yaw))


def _named(xyz, rpy) -> list[Elementary]:
    out = [Elementary(f"t{a}", float(v)) for a, v in zip(_AXES, xyz, strict=True) if v != 0.0]
    roll, pitch, yaw = (float(v) for v in rpy)
    return out + [Elementary(k, v) for k, v in (("Rz", yaw), ("Ry", pitch), ("Rx", roll)) if v != 0.0]


def inverse_ets(t: np.ndarray, written=None) -> list[Elementary]:
    """The inverse of an <origin>: Rx(-roll), Ry(-pitch), Rz(-yaw), then the translation back."""
    ets = origin_ets(t, written)
    if ets and ets[-1].kind == "SE3":
        return [Elementary("SE3", matrix=tf.inverse(np.asarray(t, dtype=float)))]
    rotations = [Elementary(e.kind, -float(e.value or 0.0)) for e in reversed(ets) if e.kind.startswith("R")]
    moves = [Elementary(e.kind, -float(e.value or 0.0)) for e in ets if e.kind.startswith("t")]
    return rotations + moves


def written_origins(text: str, label: str) -> dict[str, tuple[list[float], list[float]]]:
    """joint name -> (xyz, rpy) of its first <origin> as the URDF text writes them (the numbers
    yourdfpy reads; the safe parser of urdfcheck)."""
    from baxter_dh_cli.source import urdfcheck

    root = urdfcheck.parse_xml(text, label)
    out: dict[str, tuple[list[float], list[float]]] = {}
    for joint in root.iter("{*}joint"):
        name = joint.get("name")
        if name is None or name in out or joint.getparent() is not root:
            continue
        origin = joint.find("{*}origin")
        try:
            xyz = [float(v) for v in (origin.get("xyz", "0 0 0") if origin is not None else "0 0 0").split()]
            rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None else "0 0 0").split()]
        except ValueError:
            continue
        if len(xyz) == 3 and len(rpy) == 3:
            out[name] = (xyz, rpy)
    return out


def joint_ets(joint) -> tuple[list[Elementary], Elementary, list[Elementary], np.ndarray | None]:
    """(turn onto the axis, the joint's ET, turn back, the turn as 4x4 or None) for a chain joint."""
    kind = "R" if joint.type == "revolute" else "t"
    u = np.asarray(joint.axis, dtype=float)
    nonzero = np.flatnonzero(u)
    if len(nonzero) == 1:
        i = int(nonzero[0])
        axis = _AXES[i]
        return [], Elementary(f"{kind}{axis}", flip=bool(u[i] < 0)), [], None
    # z turned onto u: Rz(phi) Ry(theta) e_z = (sin theta cos phi, sin theta sin phi, cos theta).
    theta = math.atan2(math.hypot(u[0], u[1]), u[2])
    phi = math.atan2(u[1], u[0])
    onto = [Elementary(k, v) for k, v in (("Rz", phi), ("Ry", theta)) if v != 0.0]
    back = [Elementary(k, -v) for k, v in (("Ry", theta), ("Rz", phi)) if v != 0.0]
    turn = tf.rotz(phi) @ tf.roty(theta)
    return onto, Elementary(f"{kind}z"), back, turn


def build(conv) -> tuple[object, list[LinkSpec]]:
    """(the chain as written, the script's links): from the URDF's own joints on the chain."""
    from baxter_dh_cli.model import chain as chain_mod
    from baxter_dh_cli.source import load

    chain = written_chain(conv)
    for joint in chain.joints:
        if joint.mimic is not None:
            raise DHError(
                f"rtb-python-ets cannot express mimic joint '{joint.name}' (follows '{joint.mimic.joint}'): "
                f"a roboticstoolbox Robot has one independent variable per joint; convert a chain "
                f"without it (--base/--tip), or use -f matlab"
            )
    urdf = load.parse(conv.source.urdf, conv.source.label)
    up, path = chain_mod.Tree(urdf).route(chain.base_link, chain.tip_link)
    written = written_origins(conv.source.urdf, conv.source.label)
    pending: list[Elementary] = []
    for j in up:  # a base beside the chain: back up the fixed joints to where it meets the chain
        pending += inverse_ets(chain_mod.urdf_origin(j), written.get(j.name))
    links = [LinkSpec(chain.base_link, ())]
    index = {j.name: i for i, j in enumerate(chain.joints)}
    for j in path:
        pending += origin_ets(chain_mod.urdf_origin(j), written.get(j.name))
        if j.name not in index:
            continue
        i = index[j.name]
        onto, variable, back, turn = joint_ets(chain.joints[i])
        name = j.child if turn is None else f"{j.child} (axis)"
        links.append(LinkSpec(name, tuple(pending + onto + [variable]), i, turn))
        pending = list(back)
    if pending or links[-1].name != chain.tip_link:
        links.append(LinkSpec(chain.tip_link, tuple(pending)))
    return chain, links


def written_chain(conv):
    """The chain as the URDF writes it (rounded angles not idealised: the ETS needs no table)."""
    return conv.chain if conv.idealisation is None else conv.idealisation.written_chain


def fk(links: list[LinkSpec], q: np.ndarray) -> np.ndarray:
    """The script's forward kinematics computed here (numpy), for the check before writing."""
    q = np.asarray(q, dtype=float)
    pose = np.broadcast_to(np.eye(4), q.shape[:-1] + (4, 4))
    still = np.zeros(q.shape[:-1])
    for link in links:
        for e in link.ets:
            moving = e.value is None and e.kind != "SE3" and link.joint is not None
            pose = pose @ e.matrix_at(q[..., link.joint] if moving else still)
    return pose


def _inertial(conv, link: LinkSpec):
    """The body of a moving link in its frame (the child link's, turned where the axis is off x/y/z)."""
    from baxter_dh_cli.model import inertia, numbers

    body = conv.dynamics.bodies.links[link.joint]
    if link.turn is not None:
        body = body.transformed(tf.inverse(link.turn))
    # Written as the DH exports write them: each number the shortest decimal within 1e-12.
    i = [[numbers.shortest(body.I[min(a, b), max(a, b)]) for b in range(3)] for a in range(3)]
    return inertia.Inertial(
        numbers.shortest(body.m), np.array([numbers.shortest(v) for v in body.r]), np.array(i)
    )


def _vector(v) -> str:
    return "[" + ", ".join(exact(x) for x in v) + "]"


def _ets_text(ets) -> list[str]:
    if not ets:
        return ["ETS()"]
    return [e.text() for e in ets]


def _link_lines(var: str, link: LinkSpec, parent: str | None, chain, conv, note: str) -> list[str]:
    """``var = Link(ets, name=..., ...)``, wrapped one argument per line where it is long."""
    parts = _ets_text(link.ets)
    ets = " * ".join(parts)
    args = [f"name={python_string(link.name)}"]
    if link.joint is not None:
        joint = chain.joints[link.joint]
        args.append(f"joint_name={python_string(joint.name)}")
    if parent is not None:
        args.append(f"parent={parent}")
    if link.joint is not None and chain.joints[link.joint].qlim is not None:
        lo, hi = chain.joints[link.joint].qlim
        args.append(f"qlim=[{exact(lo)}, {exact(hi)}]")
    body = None
    if link.joint is not None and conv.dynamics is not None:
        body = _inertial(conv, link)
    one = f"{var} = Link({ets}, {', '.join(args)})"
    head = [note.strip()] if note else []
    if body is None and len(one) + len(note) <= WIDTH:
        return [one + note]
    lines = [*head, f"{var} = Link("]
    if len(ets) + 5 <= WIDTH:
        lines.append(f"    {ets},")
    else:
        lines.append(f"    {parts[0]}")
        lines += [f"    * {p}" for p in parts[1:]]
        lines[-1] += ","
    lines += [f"    {a}," for a in args]
    if body is not None:
        lines += [f"    m={exact(body.m)},", f"    r={_vector(body.r)},", "    I=["]
        lines += [f"        {_vector(row)}," for row in body.I]
        lines.append("    ],")
    lines.append(")")
    return lines


def robot_name(conv) -> str:
    from baxter_dh_cli.export.to_rtb_python import robot_name as dh_name

    return dh_name(conv)


def render(conv, command: str | None = None, self_check: bool = True) -> str:
    chain, links = build(conv)
    # The self-check's poses and torques come from the chain as written, as the ETS is.
    conv = dataclasses.replace(conv, chain=chain)
    name = robot_name(conv)
    worst = _require_exact(conv, chain, links)
    dyn = conv.dynamics
    gravity = None if dyn is None else base_gravity(conv)
    check_torques = samples.has_torque_check(conv, self_check)
    k = len(samples.self_check(conv)[0])
    doc = [
        f"Robotics Toolbox for Python model of robot '{python_docstring(chain.robot)}', "
        f"{python_docstring(chain.base_link)} -> {python_docstring(chain.tip_link)} (ETS, no DH table).",
        "",
        f"Written by baxter-dh. Save it as a module, e.g. {name}.py: ``import {name}`` gives",
        "``robot``, a roboticstoolbox Robot built from elementary transforms (and ``name``,",
        f"``joint_names``); ``python {name}.py`` prints the robot.",
    ]
    if self_check:
        tol = common.short_number(samples.SELF_CHECK_TOLERANCE)
        doc += [
            "Either way the self-check runs first: robot.fkine must reproduce the URDF's own poses",
            f"at {k} configurations to {tol}, or it raises RuntimeError"
            + ("; so must robot.rne" if check_torques else "."),
        ]
        if check_torques:
            doc.append(f"the URDF's inverse dynamics torques at {k} states (q, qd, qdd), to 1e-9 N m.")
    doc += [""]
    doc += [f"{key}: {python_docstring(v)}" for key, v in _provenance(conv, command, worst)]
    doc += [
        "",
        "q = the URDF's joint values (same order, sign and zero), metres and radians:",
        "    " + ", ".join(f"q{i} {python_docstring(j.name)}" for i, j in enumerate(chain.joints, start=1)),
        "Each link's ETS is the URDF's fixed origins from the previous link (tx ty tz, then",
        "Rz(yaw) Ry(pitch) Rx(roll)), then the joint's own ET. A joint whose axis is not x, y or z",
        "turns z onto its axis first (Rz Ry), so its link, named '<child> (axis)', is the child link's",
        "frame turned that way; the next link turns back first.",
    ]
    if dyn is not None:
        doc += [
            "",
            "Dynamics: each moving link carries m (kg), r (m), the centre of mass in the link frame, and",
            "I (kg m^2) about the centre of mass in the link frame's axes; every link rigidly attached to",
            f"a moving body is merged into it. robot.gravity = {_vector(gravity)} m/s^2 (base frame).",
        ]
        doc += [f"mass note: {python_docstring(note)}" for note in dyn.bodies.notes]
    lines = ['r"""' + doc[0], *doc[1:], '"""', ""]
    lines += [
        "import numpy as np",
        "from roboticstoolbox import ET, ETS, Link, Robot",
        "",
        f"name = {python_string(name)}",
        "# The URDF's joint names, in the chain's order (robot.n joints).",
        f"joint_names = [{', '.join(python_string(j.name) for j in chain.joints)}]",
        "",
        "# The chain's base link, one link per moving joint, the tip.",
    ]
    taken = set(_RESERVED)
    variables: list[str] = []
    for link in links:
        label = link.name if link.joint is None else chain.joints[link.joint].name
        var = identifier(label, "python", taken)
        note = "" if var == label else f"  # {python_comment(label)}"
        lines += _link_lines(var, link, variables[-1] if variables else None, chain, conv, note)
        variables.append(var)
    lines.append("")
    robot_args = [f"[{', '.join(variables)}]", "name=name"]
    if dyn is not None:
        lines += [
            "# Gravity in the base link frame (m/s^2): the URDF root's (0, 0, -9.81) through the joints",
            "# above the base (at zero); robot.rne uses it unless given gravity=...",
            f"gravity = {_vector(gravity)}",
            "",
        ]
        robot_args.append("gravity=gravity")
    one = f"robot = Robot({', '.join(robot_args)})"
    lines += [one] if len(one) <= WIDTH else ["robot = Robot(", *[f"    {a}," for a in robot_args], ")"]
    from baxter_dh_cli.export.to_rtb_python import pose_lines

    poses = pose_lines(conv, per="joint")
    if poses:
        lines += ["", *poses]
    if self_check:
        from baxter_dh_cli.export.to_rtb_python import _self_check

        lines += ["", *_self_check(conv, gravity if check_torques else None, model="ETS")]
    lines += ["", "", 'if __name__ == "__main__":', "    print(robot)"]
    if self_check:
        what = " (poses and torques)" if check_torques else ""
        lines += [
            f'    print(f"self-check passed: {{len(SELF_CHECK_Q)}} configurations{what}, "',
            '          f"largest difference {self_check():.3g} (tolerance {SELF_CHECK_TOLERANCE:g})")',
        ]
    return "\n".join(lines) + "\n"


def _provenance(conv, command, worst: float):
    """The header lines: the convention is the ETS, the verification this ETS's (not the DH table's)."""
    out = []
    for key, value in common.provenance(conv, command):
        if key == "convention":
            value = "ETS (elementary transforms, no DH table)"
        elif key == "verification":
            value = (
                f"passed: the ETS (in numpy) is {worst:.3g} m/rad off the URDF chain's FK at the zero "
                f"pose and {_CHECKS} random configurations (seed {samples.SELF_CHECK_SEED})"
            )
        out.append((key, value))
    return out


_CHECKS = 64  # random configurations the ETS is checked on before it is written


def _require_exact(conv, chain, links) -> float:
    """The largest difference of the ETS, evaluated here, from the URDF chain's FK (zero pose
    and _CHECKS random configurations); DHError above the self-check's tolerance."""
    from baxter_dh_cli.model import kinematics, verify

    q = verify.configurations(chain, _CHECKS, seed=samples.SELF_CHECK_SEED)
    expected = kinematics.chain_fk(chain, chain.expand(q))
    error = float(np.max(np.abs(fk(links, q) - expected)))
    if not error <= samples.SELF_CHECK_TOLERANCE:
        raise DHError(
            f"rtb-python-ets: the ETS differs from the URDF's forward kinematics by {error:.3g} "
            f"(tolerance {samples.SELF_CHECK_TOLERANCE:g}); this is a bug, please report it"
        )
    return error

"""Mass properties of each moving body of a chain, in the URDF link frames and in the DH frames.

Body i is everything that moves with joint i: the child link of joint i and every link
rigidly attached to it, up to the next moving joint of the chain. Links that hang off the
chain through a moving joint that is not on the chain (Baxter's fingers, when the chain ends at
the gripper) are merged into the body they hang from at that joint's zero value, and named in
``notes``. What sits on the base before joint 1 does not move: it is body 0, reported only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from baxter_dh_cli.errors import ChainError
from baxter_dh_cli.model import kinematics
from baxter_dh_cli.model.chain import MAX_COUPLING, MOVING, Tree, mimic_of, urdf_origin


@dataclass(frozen=True, slots=True)
class Inertial:
    """Mass m (kg), centre of mass r (m) and inertia I about the centre of mass (kg·m²), in one frame."""

    m: float
    r: np.ndarray
    I: np.ndarray  # noqa: E741 (the field's own name)

    @staticmethod
    def zero() -> Inertial:
        return Inertial(0.0, np.zeros(3), np.zeros((3, 3)))

    def transformed(self, t: np.ndarray) -> Inertial:
        """The same body expressed in a frame where this one's frame has pose ``t``."""
        rot = t[:3, :3]
        inertia = rot @ self.I @ rot.T
        # Exactly symmetric, as every toolbox checks: rounding leaves ~1e-17 asymmetry.
        return Inertial(self.m, rot @ self.r + t[:3, 3], (inertia + inertia.T) / 2.0)

    def __add__(self, other: Inertial) -> Inertial:
        m = self.m + other.m
        if m == 0.0:
            return Inertial.zero()
        com = (self.m * self.r + other.m * other.r) / m
        return Inertial(m, com, self._about(com) + other._about(com))

    def _about(self, point: np.ndarray) -> np.ndarray:
        """The inertia about ``point`` (parallel axis theorem)."""
        d = self.r - point
        return self.I + self.m * (np.dot(d, d) * _EYE3 - d[:, None] * d[None, :])


_EYE3 = np.eye(3)


@dataclass(frozen=True)
class Bodies:
    """The chain's moving bodies: per row, in the URDF frame of the joint's child link."""

    links: tuple[Inertial, ...]  # body i in the frame of chain.joints[i].child
    base: Inertial  # what does not move (before joint 1), in the base link frame
    members: tuple[tuple[str, ...], ...]  # the links merged into each body (body 0 first)
    massless: tuple[str, ...]  # links without <inertial>: counted as massless
    notes: tuple[str, ...]  # what was merged or left out, and why


def link_inertial(link) -> Inertial | None:
    """A yourdfpy link's <inertial> in the link frame, or None where it has none."""
    raw = _raw_inertial(link)
    if raw is None:
        return None
    mass, origin, inertia = raw
    return Inertial(mass, np.zeros(3), inertia).transformed(origin)


def _raw_inertial(link) -> tuple[float, np.ndarray, np.ndarray] | None:
    """A yourdfpy link's <inertial> as written: mass, origin, inertia about the origin."""
    inertial = link.inertial
    if inertial is None or inertial.mass is None:
        return None
    origin = urdf_origin(inertial)
    inertia = np.zeros((3, 3)) if inertial.inertia is None else np.asarray(inertial.inertia, dtype=float)
    return float(inertial.mass), origin, inertia


def _transformed_all(r: np.ndarray, inertia: np.ndarray, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``Inertial.transformed`` for a stack of bodies at once (centres (k, 3), inertias and poses
    (k, 3, 3) and (k, 4, 4)): numpy's stacked matmul is its 3x3 one per item, so the same bits."""
    rot = poses[:, :3, :3]
    turned = rot @ inertia @ rot.transpose(0, 2, 1)
    return (rot @ r[:, :, None])[:, :, 0] + poses[:, :3, 3], (turned + turned.transpose(0, 2, 1)) / 2.0


def _summed(
    n: int, owner: list[int], masses: list[float], r: np.ndarray, inertia: np.ndarray
) -> list[Inertial]:
    """Per body b < n, ``Inertial.zero() + ...`` over the links ``owner`` gives b, in their order
    (masses, centres (k, 3), inertias (k, 3, 3)): the operations of ``Inertial.__add__`` in its
    order, the same bits, with the parallel axis terms of all steps formed at once (a step's centre
    of mass needs only the masses and centres before it)."""
    total, com = [0.0] * n, [[0.0, 0.0, 0.0] for _ in range(n)]
    before_m, before_r, after_r, reset = [], [], [], []
    for body, mass, centre in zip(owner, masses, r.tolist(), strict=True):
        now = total[body]
        m = now + mass
        before_m.append(now)
        before_r.append(com[body])
        if m == 0.0:  # Inertial.__add__ gives Inertial.zero()
            total[body], com[body] = 0.0, [0.0, 0.0, 0.0]
        else:  # (self.m * self.r + other.m * other.r) / m, elementwise as numpy does it
            total[body] = m
            com[body] = [(now * a + mass * b) / m for a, b in zip(com[body], centre, strict=True)]
        reset.append(m == 0.0)
        after_r.append(com[body])
    point = np.array(after_r)
    # _about(point) for the sum so far (its I added below, in order) and for each new body.
    mine = np.array(before_m)[:, None, None] * _parallel_axis(np.array(before_r) - point)
    theirs = inertia + np.array(masses)[:, None, None] * _parallel_axis(r - point)
    summed = [np.zeros((3, 3)) for _ in range(n)]
    for k, body in enumerate(owner):
        summed[body] = np.zeros((3, 3)) if reset[k] else (summed[body] + mine[k]) + theirs[k]
    out = [Inertial.zero() for _ in range(n)]
    for body in range(n):
        if total[body] != 0.0:
            out[body] = Inertial(total[body], np.array(com[body]), summed[body])
    return out


def _parallel_axis(d: np.ndarray) -> np.ndarray:
    """d·d·E - d dᵀ for each row of ``d`` (k, 3), as ``Inertial._about`` forms it per body."""
    dd = (d[:, None, :] @ d[:, :, None])[:, 0, 0]  # row @ column: numpy's dot per row, as _about's
    return dd[:, None, None] * _EYE3 - d[:, :, None] * d[:, None, :]


def bodies(urdf, chain) -> Bodies:
    """Merge every link below the chain's base into the body that carries it (zero pose)."""
    tree = Tree(urdf)
    by_link = {link.name: link for link in tree.robot.links}
    chain_joints = {j.name: i for i, j in enumerate(chain.joints)}
    on_chain = set(chain.links)
    n = len(chain.joints)
    sums = [Inertial.zero() for _ in range(n + 1)]
    members: list[list[str]] = [[] for _ in range(n + 1)]
    massless: list[str] = []
    notes: list[str] = []
    # The chain's joint values at its zero pose (a mimic row stands at its offset).
    at_zero = dict(
        zip((j.name for j in chain.joints), chain.expand(np.zeros(len(chain.variables))), strict=True)
    )
    # Walk the subtree below the base: (link, body index, pose in that body's frame).
    # A base beside the chain (fixed joints up from it): the walk starts where it meets the chain.
    start, start_pose = chain.base_link, np.eye(4)
    for name in chain.fixed_joints:
        joint = tree.joints[name]
        if joint.child != start:
            break
        start, start_pose = joint.parent, start_pose @ np.linalg.inv(urdf_origin(joint))
    stack = [(start, 0, start_pose)]
    found: list[tuple[int, float, np.ndarray, np.ndarray, np.ndarray]] = []  # body, m, origin, I, pose
    while stack:
        name, body, pose = stack.pop()
        members[body].append(name)
        raw = _raw_inertial(by_link[name])
        if raw is None:
            massless.append(name)
        else:
            found.append((body, *raw, pose))
        for joint in tree.children[name]:
            origin = urdf_origin(joint)
            if joint.name in chain_joints:
                stack.append((joint.child, chain_joints[joint.name] + 1, np.eye(4)))
                continue
            if joint.type in MOVING and joint.child not in on_chain:
                value = _zero_value(tree, joint, at_zero)
                notes.append(
                    f"joint '{joint.name}' ({joint.type}) is not on the chain: the links below it are "
                    f"merged into body {body} at q = {value:g}"
                )
                motion = _motion(joint, value)
                stack.append((joint.child, body, pose @ origin @ motion))
                continue
            if joint.type not in ("fixed", *MOVING):
                notes.append(f"joint '{joint.name}' is {joint.type}: the links below it are left out")
                continue
            stack.append((joint.child, body, pose @ origin))
    if found:
        # Each link's <inertial> into its link frame, then into its body's frame (link_inertial,
        # then Inertial.transformed), all links at once; then summed in the walk's order.
        _, masses, origins, inertias, poses = zip(*found, strict=True)
        r, inertia = _transformed_all(np.zeros((len(found), 3)), np.array(inertias), np.array(origins))
        r, inertia = _transformed_all(r, inertia, np.array(poses))
        sums = _summed(n + 1, [entry[0] for entry in found], list(masses), r, inertia)
    for joint in chain.joints:
        if joint.mimic is not None:
            notes.append(
                f"joint '{joint.name}' mimics '{joint.mimic.joint}': its torque is reported per row, "
                f"the coupling is not applied to torques"
            )
    return Bodies(
        tuple(sums[1:]), sums[0], tuple(tuple(m) for m in members), tuple(sorted(massless)), tuple(notes)
    )


def _zero_value(tree, joint, at_zero: dict) -> float:
    """An off-chain joint's value at the chain's zero pose: 0, or its mimic composed through
    off-chain mimic joints down to a chain joint (at its zero-pose value) or an independent one (0)."""
    mimic = mimic_of(tree, joint, set(at_zero))
    if mimic is None:
        return 0.0
    value = mimic.multiplier * float(at_zero.get(mimic.joint, 0.0)) + mimic.offset
    if not abs(value) <= MAX_COUPLING:  # (NaN too) a product of multipliers along mimic joints
        raise ChainError(
            f"joint '{joint.name}' (off the chain) follows '{mimic.joint}' with multiplier "
            f"{mimic.multiplier:g} and offset {mimic.offset:g}: its value {value:g} overflows "
            f"the mass properties merged below it"
        )
    return value


def _motion(joint, value: float) -> np.ndarray:
    from baxter_dh_cli.model import transforms as tf

    axis = np.asarray(joint.axis if joint.axis is not None else (1.0, 0.0, 0.0), dtype=float)
    axis = axis / tf.norm(axis)
    if joint.type == "prismatic":
        return tf.axis_translation(axis, value)
    return tf.axis_rotation(axis, value)


def in_dh_frames(chain, model, found: Bodies) -> tuple[Inertial, ...]:
    """Each body in its DH frame (standard: the distal frame i; modified: the proximal one)."""
    n = len(chain.joints)
    zero = np.zeros(n)
    urdf_frames = kinematics.chain_frames(chain, zero)
    dh_poses = kinematics.dh_frames(model, zero)
    if n == 0:
        return ()
    # child link of joint i at the zero pose = joint frame i after a zero motion; all rows at once
    # (numpy's stacked inv and matmul are its 4x4 ones per item: the same bits as row by row)
    to_dh = np.linalg.inv(np.array(dh_poses[1 : n + 1])) @ np.array(urdf_frames[:n])
    r, inertia = _transformed_all(
        np.array([body.r for body in found.links]), np.array([body.I for body in found.links]), to_dh
    )
    return tuple(
        _written(Inertial(body.m, r_i, inertia_i))
        for body, r_i, inertia_i in zip(found.links, r, inertia, strict=True)
    )


def _written(body: Inertial) -> Inertial:
    """The body as it is written out and verified: each number the shortest decimal within
    numbers.BOUND (0.05117, not 0.05117000000000001), the inertia symmetric."""
    from baxter_dh_cli.model import numbers

    # The upper triangle written once (6 numbers, not 9) and mirrored: the same values, fewer calls.
    (xx, xy, xz), (_, yy, yz), (_, _, zz) = body.I.tolist()
    xx, xy, xz, yy, yz, zz = (numbers.shortest(v) for v in (xx, xy, xz, yy, yz, zz))
    inertia = np.array(((xx, xy, xz), (xy, yy, yz), (xz, yz, zz)))
    com = np.array([numbers.shortest(v) for v in body.r.tolist()])
    return Inertial(numbers.shortest(body.m), com, inertia)

"""Vectorised forward kinematics of a URDF chain and of a DH model.

Both take joint values of shape (..., n) and return (..., 4, 4) poses with one array
operation per joint, never a Python loop per configuration.
"""

from __future__ import annotations

import numpy as np

from baxter_dh_cli.model import transforms as tf


def joint_motion(joint, q) -> np.ndarray:
    """The motion of one URDF joint by q: rotation about or translation along its axis."""
    if joint.type == "prismatic":
        return tf.axis_translation(joint.axis, q)
    return tf.axis_rotation(joint.axis, q)


def chain_frames(chain, q) -> list[np.ndarray]:
    """Poses of every moving joint's frame (before its motion) and of the tip, in the base.

    ``q`` holds the values of every chain joint (mimic joints included), shape (..., n).
    """
    q = np.asarray(q, dtype=float)
    pose = np.broadcast_to(np.eye(4), q.shape[:-1] + (4, 4))
    frames = []
    for i, joint in enumerate(chain.joints):
        pose = pose @ joint.origin
        frames.append(pose)
        pose = pose @ joint_motion(joint, q[..., i])
    frames.append(pose @ chain.tail)
    return frames


def link_frames(chain, q, before: list | None = None) -> list[np.ndarray]:
    """Each moving joint's child-link frame at q (after its motion), then the tip, in the base.

    ``before``: ``chain_frames(chain, q)`` where the caller has it already.
    """
    q = np.asarray(q, dtype=float)
    before = chain_frames(chain, q) if before is None else before
    moved = [
        f @ joint_motion(j, q[..., i]) for i, (f, j) in enumerate(zip(before[:-1], chain.joints, strict=True))
    ]
    return [*moved, before[-1]]


def dh_frames(model, q, start: np.ndarray | None = None) -> list[np.ndarray]:
    """DH frames 0..n for row values q (..., n), in the base link (``start`` · base if given)."""
    q = np.asarray(q, dtype=float)
    pose = model.base if start is None else start @ model.base
    frames = [np.broadcast_to(pose, q.shape[:-1] + (4, 4))]
    for a in dh_links(model, q):
        frames.append(frames[-1] @ a)
    return frames


def chain_fk(chain, q) -> np.ndarray:
    """Pose of the tip link in the base link's frame; q of every chain joint."""
    return _product(_chain_steps(chain), q, np.eye(4))


def dh_links(model, q) -> list[np.ndarray]:
    """The link transforms A_i(q_i) of a DH model; q of every row, shape (..., n)."""
    q = np.asarray(q, dtype=float)
    link = tf.dh_standard if model.convention == "standard" else tf.dh_modified
    out = []
    for i, row in enumerate(model.rows):
        qi = q[..., i]
        if row.type == "revolute":
            out.append(link(row.theta + qi + row.offset, row.d, row.a, row.alpha))
        else:
            out.append(link(row.theta, row.d + qi + row.offset, row.a, row.alpha))
    return out


def dh_fk(model, q) -> np.ndarray:
    """base · A1(q1) ··· An(qn) · tool; q of every row (mimic rows included)."""
    return _product(_dh_steps(model), q, model.base)


# --- the fast product ------------------------------------------------------------------
#
# Every joint moves about (or along) the z axis of a frame fixed to its parent: a URDF joint
# about its axis u is Q · Rz(q) · Qᵀ with Q a constant rotation taking z to u; a DH joint is
# Rz(θ) or Tz(d) between constant factors. So a chain is M_1 · Z_1(q_1) · M_2 · Z_2(q_2) ···
# M_end with constant 4x4 matrices M. Over all configurations at once each step is one large
# matrix product (pose · M, one BLAS call) and, for the motion, a rotation of two columns of the
# pose (revolute) or a shift of its translation column (prismatic): a few vector operations,
# never a stack of small 4x4 products, which numpy would multiply one by one.


def _z_to(u) -> np.ndarray:
    """A rotation (4x4) taking z to the unit vector u."""
    u = np.asarray(u, dtype=float)
    helper = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = tf.cross(helper, u)
    x /= np.linalg.norm(x)
    y = tf.cross(u, x)
    q = np.eye(4)
    q[:3, 0], q[:3, 1], q[:3, 2] = x, y, u
    return q


def _chain_steps(chain) -> tuple[list, np.ndarray]:
    """[(M_i, prismatic, shift)], M_end for the URDF chain (shift: added to q; 0 here)."""
    steps = []
    undo = np.eye(4)  # Qᵀ of the previous joint
    for j in chain.joints:
        q = _z_to(j.axis)
        steps.append((undo @ j.origin @ q, j.type == "prismatic", 0.0))
        undo = q.T
    return steps, undo @ np.asarray(chain.tail)


def _dh_steps(model) -> tuple[list, np.ndarray]:
    """[(M_i, prismatic, shift)], M_end for a DH model (revolute: θ = q + shift about z)."""
    steps = []
    after = np.eye(4)  # the constant factor of the previous link, after its motion
    for row in model.rows:
        if model.convention == "standard":  # Rz(theta) Tz(d) Tx(a) Rx(alpha)
            tail = tf.translation(0, 0, row.d) @ tf.translation(row.a, 0, 0) @ tf.rotx(row.alpha)
            if row.type == "revolute":
                steps.append((after, False, row.theta + row.offset))
            else:  # Rz(theta) Tz(q + offset) Tx(a) Rx(alpha), d = 0 in the row
                steps.append((after @ tf.rotz(row.theta), True, row.offset))
        else:  # Rx(alpha) Tx(a) Rz(theta) Tz(d)
            before = after @ tf.rotx(row.alpha) @ tf.translation(row.a, 0, 0)
            tail = tf.translation(0, 0, row.d)
            if row.type == "revolute":
                steps.append((before, False, row.theta + row.offset))
            else:
                steps.append((before @ tf.rotz(row.theta), True, row.offset))
        after = tail
    return steps, after @ np.asarray(model.tool)


def _product(plan, q, start) -> np.ndarray:
    """start · M_1 · Z_1(q_1) ··· M_end over configurations q (..., n), as (..., 4, 4)."""
    q = np.asarray(q, dtype=float)
    top = _poses_3x4(plan, q.reshape(-1, q.shape[-1]), start)
    result = np.zeros((top.shape[0], 4, 4))
    result[:, :3, :] = top
    result[:, 3, 3] = 1.0
    return result.reshape(q.shape[:-1] + (4, 4))


def _poses_3x4(plan, q, start, trig=None) -> np.ndarray:
    """The top three rows of the product, (count, 3, 4), for configurations q (count, n)."""
    return poses_columns(plan, q, start, trig).transpose(2, 1, 0)


def poses_columns(plan, q, start, trig=None) -> np.ndarray:
    """The top three rows of the product, as columns: (4, 3, count), ``[k, r, i]`` being row r,
    column k of configuration i's pose, for configurations q (count, n).

    ``trig``: (cos q, sin q), when the caller has them (verification shares them between the
    URDF and the DH product: the sines and cosines are most of the arithmetic).
    """
    steps, end = plan
    count = q.shape[0]
    cos_q, sin_q = (np.cos(q), np.sin(q)) if trig is None else trig
    start = np.asarray(start, dtype=float)
    # The first constant factor folds into the start. The poses are kept transposed: each
    # column of all three rows of every pose is one contiguous (3, count) block, so pose · M
    # is Mᵀ · (4, 3·count), one BLAS call, and a joint's motion is whole-vector arithmetic with
    # the configuration's cos and sin broadcast over the three rows.
    first = (start @ steps[0][0])[:3] if steps else start[:3]
    cols = np.empty((4, 3, count))
    cols[...] = first.T[:, :, None]
    scratch = np.empty((3, count))
    for i, (m, prismatic, shift) in enumerate(steps):
        if i:
            cols = (m.T @ cols.reshape(4, -1)).reshape(4, 3, count)
        if prismatic:  # · Tz(q + shift): the translation column gains that times the z column
            cols[3] += (q[:, i] + shift) * cols[2]
            continue
        # · Rz(q + shift): the x and y columns turn; cos and sin of the sum from q's
        c, s = cos_q[:, i], sin_q[:, i]
        if shift:
            cs, ss = np.cos(shift), np.sin(shift)
            c, s = c * cs - s * ss, s * cs + c * ss
        x, y = cols[0], cols[1]
        np.multiply(x, s, out=scratch)  # x·s, before x turns
        x *= c
        x += s * y
        y *= c
        y -= scratch
    return (end.T @ cols.reshape(4, -1)).reshape(4, 3, count)


def chain_plan(chain) -> tuple[list, np.ndarray]:
    """The constant factors of a URDF chain's product (``poses_columns``'s plan)."""
    return _chain_steps(chain)


def dh_plan(model) -> tuple[list, np.ndarray]:
    """The constant factors of a DH model's product, base not included."""
    return _dh_steps(model)


def chain_poses_3x4(chain, q, trig=None) -> np.ndarray:
    """Top three rows of the tip pose (count, 3, 4) for q (count, n): the fast path of verify."""
    return _poses_3x4(_chain_steps(chain), np.asarray(q, dtype=float), np.eye(4), trig)


def dh_poses_3x4(model, q, trig=None) -> np.ndarray:
    """Top three rows of the DH model's pose (count, 3, 4) for q (count, n)."""
    return _poses_3x4(_dh_steps(model), np.asarray(q, dtype=float), model.base, trig)

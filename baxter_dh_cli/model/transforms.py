"""Homogeneous transforms as plain numpy functions (no classes, no state).

Every function that takes joint values accepts arrays and returns a stack of 4x4 matrices,
so forward kinematics over many configurations is one array operation per joint.
"""

from __future__ import annotations

import numpy as np


def translation(x: float, y: float, z: float) -> np.ndarray:
    """T(x, y, z)."""
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t


def cross(a, b) -> np.ndarray:
    """a × b of two 3-vectors: what np.cross gives bit for bit, without its axis handling
    (~10x its cost on one pair; the solver and the chain take dozens per conversion)."""
    a0, a1, a2 = (float(v) for v in a)
    b0, b1, b2 = (float(v) for v in b)
    return np.array((a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0))


def norm(v) -> np.floating:
    """|v|, the Euclidean norm of a vector (or of a matrix's entries): what np.linalg.norm(v)
    gives bit for bit (it computes sqrt(v·v) too), without its checks and dispatch (~4x its
    cost on a 3-vector; the solver takes a hundred or more per conversion)."""
    flat = np.asarray(v, dtype=float).ravel()
    return np.sqrt(flat.dot(flat))


def rotx(angle) -> np.ndarray:
    """Rx(angle) as 4x4 matrices; shape (..., 4, 4) for array input."""
    c, s = np.cos(angle), np.sin(angle)
    t = _eye_like(c)
    t[..., 1, 1], t[..., 1, 2], t[..., 2, 1], t[..., 2, 2] = c, -s, s, c
    return t


def roty(angle) -> np.ndarray:
    """Ry(angle) as 4x4 matrices."""
    c, s = np.cos(angle), np.sin(angle)
    t = _eye_like(c)
    t[..., 0, 0], t[..., 0, 2], t[..., 2, 0], t[..., 2, 2] = c, s, -s, c
    return t


def rotz(angle) -> np.ndarray:
    """Rz(angle) as 4x4 matrices."""
    c, s = np.cos(angle), np.sin(angle)
    t = _eye_like(c)
    t[..., 0, 0], t[..., 0, 1], t[..., 1, 0], t[..., 1, 1] = c, -s, s, c
    return t


def rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll), as a 4x4 matrix."""
    return rotz(yaw) @ roty(pitch) @ rotx(roll)


def origin(xyz, rpy_angles) -> np.ndarray:
    """A URDF <origin>: T(xyz) Rz Ry Rx."""
    t = rpy(*rpy_angles)
    t[:3, 3] = xyz
    return t


def inverse(t: np.ndarray) -> np.ndarray:
    """Inverse of rigid transforms (..., 4, 4)."""
    if np.ndim(t) == 2:  # one transform (dozens per conversion): the same sums, term by term
        return _inverse_one(t)
    r = t[..., :3, :3]
    inv = np.zeros_like(t)
    rt = np.swapaxes(r, -1, -2)
    inv[..., :3, :3] = rt
    inv[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, t[..., :3, 3])
    inv[..., 3, 3] = 1.0
    return inv


def _inverse_one(t) -> np.ndarray:
    """``inverse`` of one 4x4, bit for bit what the einsum gives (-(r0i p0 + r1i p1 + r2i p2)),
    at less than half its cost."""
    r = t[:3, :3]
    p0, p1, p2 = float(t[0, 3]), float(t[1, 3]), float(t[2, 3])
    inv = np.zeros((4, 4))
    inv[:3, :3] = r.T
    inv[0, 3] = -(r[0, 0] * p0 + r[1, 0] * p1 + r[2, 0] * p2)
    inv[1, 3] = -(r[0, 1] * p0 + r[1, 1] * p1 + r[2, 1] * p2)
    inv[2, 3] = -(r[0, 2] * p0 + r[1, 2] * p1 + r[2, 2] * p2)
    inv[3, 3] = 1.0
    return inv


def dh_standard(theta, d, a, alpha) -> np.ndarray:
    """Standard DH link: Rz(theta) Tz(d) Tx(a) Rx(alpha); broadcasts over arrays."""
    theta, d, a, alpha = np.broadcast_arrays(*map(np.asarray, (theta, d, a, alpha)))
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    t = _eye_like(ct)
    t[..., 0, 0], t[..., 0, 1], t[..., 0, 2], t[..., 0, 3] = ct, -st * ca, st * sa, a * ct
    t[..., 1, 0], t[..., 1, 1], t[..., 1, 2], t[..., 1, 3] = st, ct * ca, -ct * sa, a * st
    t[..., 2, 1], t[..., 2, 2], t[..., 2, 3] = sa, ca, d
    return t


def dh_modified(theta, d, a, alpha) -> np.ndarray:
    """Modified (Craig) DH link: Rx(alpha) Tx(a) Rz(theta) Tz(d); broadcasts over arrays."""
    theta, d, a, alpha = np.broadcast_arrays(*map(np.asarray, (theta, d, a, alpha)))
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    t = _eye_like(ct)
    t[..., 0, 0], t[..., 0, 1], t[..., 0, 3] = ct, -st, a
    t[..., 1, 0], t[..., 1, 1], t[..., 1, 2], t[..., 1, 3] = st * ca, ct * ca, -sa, -sa * d
    t[..., 2, 0], t[..., 2, 1], t[..., 2, 2], t[..., 2, 3] = st * sa, ct * sa, ca, ca * d
    return t


def axis_rotation(axis, q) -> np.ndarray:
    """Rotation by q about a unit axis through the origin (Rodrigues), (..., 4, 4)."""
    x, y, z = axis
    q = np.asarray(q, dtype=float)
    c, s = np.cos(q), np.sin(q)
    v = 1.0 - c
    t = _eye_like(c)
    t[..., 0, 0], t[..., 0, 1], t[..., 0, 2] = c + x * x * v, x * y * v - z * s, x * z * v + y * s
    t[..., 1, 0], t[..., 1, 1], t[..., 1, 2] = y * x * v + z * s, c + y * y * v, y * z * v - x * s
    t[..., 2, 0], t[..., 2, 1], t[..., 2, 2] = z * x * v - y * s, z * y * v + x * s, c + z * z * v
    return t


def axis_translation(axis, q) -> np.ndarray:
    """Translation by q along a unit axis, (..., 4, 4)."""
    q = np.asarray(q, dtype=float)
    t = _eye_like(q)
    t[..., :3, 3] = q[..., None] * np.asarray(axis, dtype=float)
    return t


def rotation_angle(r1: np.ndarray, r2: np.ndarray) -> np.ndarray:
    """Angle (rad) of the rotation between r1 and r2, accurate for tiny angles.

    Uses |R1 - R2|_F = 2 sqrt(2) sin(angle / 2), which keeps full precision near zero
    where the trace formula loses half the digits.
    """
    diff = np.linalg.norm(r1[..., :3, :3] - r2[..., :3, :3], axis=(-2, -1))
    return 2.0 * np.arcsin(np.clip(diff / (2.0 * np.sqrt(2.0)), 0.0, 1.0))


def rpy_from_matrix(t: np.ndarray) -> np.ndarray:
    """URDF rpy (roll, pitch, yaw) of rotations (..., 3|4, 3|4); yaw-pitch-roll Z-Y-X."""
    r = t[..., :3, :3]
    pitch = np.arcsin(np.clip(-r[..., 2, 0], -1.0, 1.0))
    roll = np.arctan2(r[..., 2, 1], r[..., 2, 2])
    yaw = np.arctan2(r[..., 1, 0], r[..., 0, 0])
    return np.stack([roll, pitch, yaw], axis=-1)


def _eye_like(arr) -> np.ndarray:
    shape = np.shape(arr)
    t = np.zeros(shape + (4, 4))
    t[..., 0, 0] = t[..., 1, 1] = t[..., 2, 2] = t[..., 3, 3] = 1.0
    return t


def frozen(a) -> np.ndarray:
    """A read-only float copy: the matrices of chains and models are values, never edited."""
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a

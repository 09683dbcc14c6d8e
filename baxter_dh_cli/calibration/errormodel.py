"""The error model: every joint origin corrected by a small rigid motion, every encoder zero by
an offset, and the unknown measurement frame and marker, with an exact analytic Jacobian.

The measured pose of pose k is

    Y_k = W · Π_i [O_i · C_i · Z_i(q_ik + Δq_i)] · tail · C_tool · X

with O_i the URDF joint origins (fixed joints folded in), Z_i the joint's motion about or along
its axis, W the measurement frame (tracker -> the chain's base link) and X the marker (tip link
-> measured frame); C_tool corrects the tail. Each correction C = T(t)·R(r), with t a
translation (m) and r a rotation vector (rad) in the frame it corrects: a product of
exponentials error model, as well
conditioned for parallel axes as for any others (DH's d and a are not used here; Hayati's β is
not needed). The parameters are complete and redundant; ``identify`` keeps the independent
ones (a rank-revealing selection on the Jacobian) and holds the rest at nominal.

Residuals are mm and mrad (1 mm weighs as 1 mrad): positions p_pred - p_meas, orientations the
rotation vector of R_pred · R_measᵀ (in the measurement frame).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from baxter_dh_cli.model import transforms as tf

COMPONENTS = ("x", "y", "z", "rx", "ry", "rz")
SCALE = 1e3  # m -> mm, rad -> mrad


@dataclass(frozen=True, slots=True)
class Parameter:
    """One parameter: ``block`` (measurement_frame, marker, or a joint's name), what it is."""

    name: str  # measurement_frame.x, marker.rz, <joint>.origin.y, <joint>.offset
    block: str
    kind: str  # "frame" (measurement frame or marker), "origin", "offset"
    component: str  # x y z rx ry rz, or offset
    unit: str  # m or rad


def rotation(r: np.ndarray) -> np.ndarray:
    """3x3 rotation of a rotation vector (Rodrigues)."""
    r = np.asarray(r, dtype=float)
    theta = float(np.linalg.norm(r))
    k = _skew(r)
    if theta < 1e-8:
        return np.eye(3) + k + 0.5 * k @ k
    return np.eye(3) + np.sin(theta) / theta * k + (1 - np.cos(theta)) / theta**2 * k @ k


def right_jacobian(r: np.ndarray) -> np.ndarray:
    """J_r(r): R(r + dr) = R(r) · R(J_r(r) dr) to first order."""
    theta = float(np.linalg.norm(r))
    k = _skew(r)
    if theta < 1e-6:
        return np.eye(3) - 0.5 * k + k @ k / 6.0
    return np.eye(3) - (1 - np.cos(theta)) / theta**2 * k + (theta - np.sin(theta)) / theta**3 * k @ k


def correction(v: np.ndarray) -> np.ndarray:
    """C = T(t) · R(r) of a 6-vector (t, r) as a 4x4 matrix."""
    c = np.eye(4)
    c[:3, :3] = rotation(v[3:])
    c[:3, 3] = v[:3]
    return c


def rotation_vector(r: np.ndarray) -> np.ndarray:
    """The rotation vectors (..., 3) of rotations (..., 3, 3), exact for small angles."""
    w = 0.5 * np.stack(
        [r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]], -1
    )
    s = np.linalg.norm(w, axis=-1)
    c = 0.5 * (np.trace(r, axis1=-2, axis2=-1) - 1.0)
    theta = np.arctan2(s, c)
    factor = np.where(s > 1e-12, theta / np.where(s > 1e-12, s, 1.0), 1.0)
    return w * factor[..., None]


def left_jacobian_inverse(e: np.ndarray) -> np.ndarray:
    """J_l(e)⁻¹ of rotation vectors (N, 3), (N, 3, 3): d log(R) = J_l⁻¹ · ω for dR = [ω]× R."""
    theta = np.linalg.norm(e, axis=-1)
    k = np.zeros(e.shape[:-1] + (3, 3))
    k[..., 0, 1], k[..., 0, 2], k[..., 1, 2] = -e[..., 2], e[..., 1], -e[..., 0]
    k -= np.swapaxes(k, -1, -2)
    small = theta < 1e-4
    t = np.where(small, 1.0, theta)
    coef = np.where(small, 1.0 / 12.0, 1.0 / t**2 - (1 + np.cos(t)) / (2 * t * np.sin(t)))
    return np.eye(3) - 0.5 * k + coef[..., None, None] * (k @ k)


def _skew(v) -> np.ndarray:
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


class Model:
    """The error model of one chain for one kind of measurement (poses, or points alone).

    ``measurement_frame`` and ``marker``: 4x4, the values the corrections start from; with
    ``known_frame`` or ``known_marker`` they are given, not parameters.
    """

    def __init__(
        self,
        chain,
        points: bool,
        measurement_frame=None,
        marker=None,
        known_frame: bool = False,
        known_marker: bool = False,
    ):
        self.chain = chain
        self.points = points
        self.known_frame = known_frame
        self.known_marker = known_marker
        self.frame0 = np.eye(4) if measurement_frame is None else np.asarray(measurement_frame, dtype=float)
        self.marker0 = np.eye(4) if marker is None else np.asarray(marker, dtype=float)
        params: list[Parameter] = []
        self.blocks: dict[str, int] = {}  # block -> index of its first parameter
        for j in chain.joints:
            params.append(Parameter(f"{j.name}.offset", j.name, "offset", "offset", _unit_of(j)))
        if not self.known_frame:
            self.blocks["measurement_frame"] = len(params)
            params += [_frame_param("measurement_frame", c) for c in COMPONENTS]
        if not self.known_marker:
            self.blocks["marker"] = len(params)
            params += [_frame_param("marker", c) for c in COMPONENTS]
        for j in chain.joints:
            self.blocks[j.name] = len(params)
            params += [
                Parameter(f"{j.name}.origin.{c}", j.name, "origin", c, "m" if i < 3 else "rad")
                for i, c in enumerate(COMPONENTS)
            ]
        # The tail (last joint's child -> tip link): six more, last in the pivot order, so an
        # unknown marker takes them (they are one with it); with a known marker four remain.
        self.blocks["tool"] = len(params)
        params += [
            Parameter(f"tool.{c}", "tool", "tool", c, "m" if i < 3 else "rad")
            for i, c in enumerate(COMPONENTS)
        ]
        self.parameters = tuple(params)
        self.z_to = {j.name: _z_to(j.axis) for j in chain.joints}
        self.size = len(params)
        self.width = 3 if points else 6

    # --- the parts of a parameter vector -----------------------------------------------

    def offsets(self, x: np.ndarray) -> np.ndarray:
        return x[: len(self.chain.joints)]

    def block(self, x: np.ndarray, name: str) -> np.ndarray:
        i = self.blocks[name]
        return x[i : i + 6]

    def frame(self, x: np.ndarray) -> np.ndarray:
        """W: the measurement frame's pose (tracker -> base link)."""
        if self.known_frame:
            return self.frame0
        return self.frame0 @ correction(self.block(x, "measurement_frame"))

    def marker(self, x: np.ndarray) -> np.ndarray:
        """X: tip link -> measured frame (point: its origin)."""
        if self.known_marker:
            return self.marker0
        return self.marker0 @ correction(self.block(x, "marker"))

    def tool(self, x: np.ndarray) -> np.ndarray:
        """The tail's correction (the tip link's frame moved, in its own axes)."""
        return correction(self.block(x, "tool"))

    @property
    def tool_in_tail(self) -> bool:
        """Whether a fixed joint ends the chain at the tip link (its origin can take the tool's
        correction); else the tip link is the last joint's child and the marker takes it."""
        return self.chain.joints[-1].child != self.chain.tip_link

    def reported_marker(self, x: np.ndarray) -> np.ndarray:
        """Tip link (of the corrected description) -> the measured frame."""
        return self.marker(x) if self.tool_in_tail else self.tool(x) @ self.marker(x)

    def origins(self, x: np.ndarray) -> list[np.ndarray]:
        """O_i · C_i · Z_i(Δq_i): each joint's corrected origin with its zero folded in."""
        out = []
        for j, dq in zip(self.chain.joints, self.offsets(x), strict=True):
            moved = tf.axis_translation(j.axis, dq) if j.type == "prismatic" else tf.axis_rotation(j.axis, dq)
            out.append(np.asarray(j.origin) @ correction(self.block(x, j.name)) @ moved)
        return out

    # --- forward kinematics and its derivatives ----------------------------------------

    def _forward(self, x: np.ndarray, q: np.ndarray, keep: bool):
        """Predicted poses (N, 4, 4) and, with ``keep``, the frames the derivatives need.

        Every product is a stack of poses times one constant 4x4 (one BLAS call, ``_times``);
        a joint's motion turns two columns of the pose in a frame whose z is its axis.
        """
        count = q.shape[0]
        frames: dict = {}
        w = self.frame(x)
        if keep and not self.known_frame:
            frames["measurement_frame"] = (
                np.broadcast_to(self.frame0, (count, 4, 4)),
                np.broadcast_to(w, (count, 4, 4)),
            )
        pose = np.array(np.broadcast_to(w, (count, 4, 4)))
        offsets = self.offsets(x)
        for i, j in enumerate(self.chain.joints):
            c = correction(self.block(x, j.name))
            z_to = self.z_to[j.name]
            if keep:
                before = _times(pose, np.asarray(j.origin))
                turned = _times(before, c @ z_to)  # the corrected frame, its z along the axis
                frames[j.name] = (before, turned.copy())
            else:
                turned = _times(pose, np.asarray(j.origin) @ c @ z_to)
            value = q[:, i] + offsets[i]
            if j.type == "prismatic":
                turned[:, :, 3] += value[:, None] * turned[:, :, 2]
            else:
                cq, sq = np.cos(value)[:, None], np.sin(value)[:, None]
                x_col = turned[:, :, 0].copy()
                turned[:, :, 0] = cq * x_col + sq * turned[:, :, 1]
                turned[:, :, 1] = cq * turned[:, :, 1] - sq * x_col
            pose = _times(turned, z_to.T)
        pose = _times(pose, np.asarray(self.chain.tail))
        tool = correction(self.block(x, "tool"))
        if keep:
            frames["tool"] = (pose, _times(pose, tool))
        end = tool @ self.marker0
        if self.known_marker:
            return _times(pose, end), frames
        pose = _times(pose, end)
        c = correction(self.block(x, "marker"))
        if keep:
            frames["marker"] = (pose, _times(pose, c))
        return _times(pose, c), frames

    def predict(self, x: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Predicted measured poses (N, 4, 4) at full joint values q (N, n)."""
        return self._forward(x, q, keep=False)[0]

    def residuals(self, x: np.ndarray, q: np.ndarray, measured: np.ndarray) -> np.ndarray:
        """(N, 3|6) residuals in mm and mrad: predicted minus measured."""
        return residuals_of(self.predict(x, q), measured, self.points)

    def jacobian(self, x: np.ndarray, q: np.ndarray, measured: np.ndarray | None = None) -> np.ndarray:
        """d residuals / d x, (N·width, size), in mm and mrad per m and rad.

        Each parameter moves the prediction by a twist at a known frame: a translation t_j of a
        correction is the spatial velocity R_A e_j; a rotation r_j turns about R_AC · J_r(r) e_j
        through the corrected frame's origin; an offset turns about (or slides along) the joint
        axis at the frame before the motion. The orientation residual e moves by J_l(e)⁻¹ · ω
        (``measured`` given; else by ω, its first order).
        """
        pose, frames = self._forward(x, q, keep=True)
        count = q.shape[0]
        p = pose[:, :3, 3]
        out = np.zeros((count, 6, self.size))
        for i, j in enumerate(self.chain.joints):
            _, turned = frames[j.name]
            axis = turned[:, :3, 2]
            if j.type == "prismatic":
                out[:, :3, i] = axis
            else:
                out[:, :3, i] = _cross(axis, p - turned[:, :3, 3])
                out[:, 3:, i] = axis
        for name, start in self.blocks.items():
            before, after = frames[name]
            # the rotation of the corrected frame (a joint's is turned to its axis: undo that)
            r_after = after[:, :3, :3] if name in ("measurement_frame", "marker", "tool") else None
            if r_after is None:
                r_after = _times3(after[:, :3, :3], self.z_to[name][:3, :3].T)
            out[:, :3, start : start + 3] = before[:, :3, :3]
            omega = _times3(r_after, right_jacobian(self.block(x, name)[3:]))  # columns: ω_j
            out[:, 3:, start + 3 : start + 6] = omega
            lever = p - after[:, :3, 3]
            for k in range(3):
                out[:, :3, start + 3 + k] = _cross(omega[:, :, k], lever)
        if self.points:
            out = out[:, :3]
        elif measured is not None:
            e = rotation_vector(pose[:, :3, :3] @ np.swapaxes(measured[:, :3, :3], 1, 2))
            out[:, 3:] = left_jacobian_inverse(e) @ out[:, 3:]
        return SCALE * out.reshape(count * self.width, self.size)

    def corrected(self, x: np.ndarray):
        """The calibrated chain: W folded into joint 1's origin, the marker into the tail, so
        its FK maps the measurement frame to the measured frame."""
        import dataclasses

        origins = self.origins(x)
        origins[0] = self.frame(x) @ origins[0]
        joints = tuple(
            dataclasses.replace(j, origin=tf.frozen(o))
            for j, o in zip(self.chain.joints, origins, strict=True)
        )
        tail = tf.frozen(np.asarray(self.chain.tail) @ self.tool(x) @ self.marker(x))
        return dataclasses.replace(self.chain, joints=joints, tail=tail)


def _times(poses: np.ndarray, m: np.ndarray) -> np.ndarray:
    """poses (N, 4, 4) · m (4, 4) as one matrix product."""
    return (poses.reshape(-1, 4) @ m).reshape(poses.shape)


def _times3(rotations: np.ndarray, m: np.ndarray) -> np.ndarray:
    """rotations (N, 3, 3) · m (3, 3) as one matrix product."""
    return (np.ascontiguousarray(rotations).reshape(-1, 3) @ m).reshape(-1, 3, 3)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross products of (N, 3) arrays (np.cross is slow on short rows)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def _z_to(u) -> np.ndarray:
    """A rotation (4x4) taking z to the unit vector u."""
    u = np.asarray(u, dtype=float)
    helper = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, u)
    x /= np.linalg.norm(x)
    y = np.cross(u, x)
    q = np.eye(4)
    q[:3, 0], q[:3, 1], q[:3, 2] = x, y, u
    return q


def residuals_of(predicted: np.ndarray, measured: np.ndarray, points: bool) -> np.ndarray:
    """(N, 3|6) mm and mrad."""
    dp = predicted[:, :3, 3] - measured[:, :3, 3]
    if points:
        return SCALE * dp
    dr = rotation_vector(predicted[:, :3, :3] @ np.swapaxes(measured[:, :3, :3], 1, 2))
    return SCALE * np.concatenate([dp, dr], axis=1)


def _frame_param(block: str, c: str) -> Parameter:
    return Parameter(f"{block}.{c}", block, "frame", c, "rad" if c.startswith("r") else "m")


def _unit_of(joint) -> str:
    return "m" if joint.type == "prismatic" else "rad"

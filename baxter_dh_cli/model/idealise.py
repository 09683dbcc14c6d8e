"""Rounded angles recognised: the geometry a URDF's author meant where π/2 is written 1.5708.

A joint's <origin> rotation (and its <axis>) whose matrix entries miss 0 by a rounding error
(at most ``TOL``) is replaced by the nearest rotation with those entries exactly 0: axes meant
perpendicular or parallel become so, and the DH table loses the kilometre-long common normals
that a miss of 1e-6 rad makes. ``--exact`` (``exact=True`` in the API) keeps the file as written.

The threshold comes from measurement (docs/solver.md, "Rounded angles"): over every joint of the
descriptions rtb-data and pybullet_data ship, the entries that miss 0 by less than 0.1 are
1.3e-6 .. 7.3e-6 (π/2 and π written 1.5708, 3.14159, 3.1416, ...) and 4.57e-5 .. 4.70e-5
(1.57075); the next is 0.087 (minitaur's 5° chassis tilt, deliberate). ``TOL`` = 1e-4 lies in
that gap, with a factor of two above the largest rounding.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from baxter_dh_cli.model import transforms as tf

TOL = 1e-4  # rad: a matrix entry or axis component this close to 0 (and not 0) is rounding
# Moves below this are float noise (cos(pi/2) = 6e-17): made exact, but not worth a notice.
NOISE = 1e-12


@dataclass
class Rounding:
    """Collects what was idealised while a chain is extracted (``chain.extract(ideal=...)``)."""

    angles: dict[str, float] = field(default_factory=dict)  # joint -> rotation moved (rad)
    axes: dict[str, float] = field(default_factory=dict)  # joint -> axis turned (rad)

    @property
    def changed(self) -> bool:
        return bool(self.angles or self.axes)

    @property
    def total(self) -> float:
        """Sum of every angle moved (rad): bounds the orientation change of the chain."""
        return sum(self.angles.values()) + sum(self.axes.values())

    def origin(self, joint) -> np.ndarray:
        """The joint's <origin> with a rounded rotation made exact."""
        from baxter_dh_cli.model.chain import urdf_origin

        t = urdf_origin(joint)
        r = snap_rotation(t[:3, :3])
        if r is None:
            return t
        moved = float(tf.rotation_angle(t, _as4(r)))
        if moved > NOISE:
            self.angles[joint.name] = max(self.angles.get(joint.name, 0.0), moved)
        t = t.copy()
        t[:3, :3] = r
        return t

    def axis(self, joint, axis: np.ndarray) -> np.ndarray:
        """The joint's unit axis with components that miss 0 by rounding set to 0."""
        small = (np.abs(axis) <= TOL) & (axis != 0)
        if not small.any() or small.all():
            return axis
        snapped = np.where(small, 0.0, axis)
        snapped = snapped / np.linalg.norm(snapped)
        moved = float(np.linalg.norm(tf.cross(snapped, axis)))
        if moved > NOISE:
            self.axes[joint.name] = moved
        return snapped


def _as4(r: np.ndarray) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = r
    return t


def snap_rotation(r: np.ndarray) -> np.ndarray | None:
    """The nearest rotation whose entries within TOL of 0 are exactly 0, or None (nothing to do).

    Alternating projections (zero the pattern, nearest rotation by SVD) converge in a few steps
    for misses of 1e-4 and below; a pattern that no rotation near r has is left alone.
    """
    small = (np.abs(r) <= TOL) & (r != 0)
    if not small.any():
        return None
    pattern = np.abs(r) <= TOL
    out = np.array(r, dtype=float)
    for _ in range(6):
        out[pattern] = 0.0
        u, _, vt = np.linalg.svd(out)
        step = u @ vt
        if np.array_equal(step, out):  # a fixed point: the remaining steps would repeat it
            break
        out = step
    out[pattern] = 0.0
    out /= np.linalg.norm(out, axis=0)
    out[np.abs(out - 1.0) <= 1e-15] = 1.0
    out[np.abs(out + 1.0) <= 1e-15] = -1.0
    if np.linalg.det(out) < 0 or np.abs(out.T @ out - np.eye(3)).max() > 1e-14:
        return None
    if float(tf.rotation_angle(_as4(r), _as4(out))) > 3 * TOL:
        return None
    return out


def extent(chain) -> float:
    """The chain's size (m): its joint offsets and tail, plus each prismatic joint's travel."""
    from baxter_dh_cli.model.verify import sample_ranges

    size = sum(float(np.linalg.norm(j.origin[:3, 3])) for j in chain.joints)
    size += float(np.linalg.norm(chain.tail[:3, 3]))
    ranges = dict(zip(chain.variables, sample_ranges(chain), strict=True))
    for j in chain.joints:
        if j.type == "prismatic" and j.name in ranges:
            size += float(np.abs(ranges[j.name]).max())
    return size


def bound(rounding: Rounding, chain) -> tuple[float, float]:
    """(m, rad) the idealised chain may differ from the URDF as written, at any configuration:
    each angle moved turns what follows it by that angle, about a point within the chain."""
    return rounding.total * max(extent(chain), 1e-9) + 1e-12, rounding.total + 1e-12


def notices(rounding: Rounding, distance) -> list[str]:
    """One line per kind of rounding: joints, by how much, the table's distance from the URDF."""
    far = (
        f"the table is {distance.max_position_mm:.3g} mm, {distance.max_orientation_mrad:.3g} mrad "
        f"from the URDF as written; --exact keeps it"
    )
    lines = []
    for kind, found in (("angles", rounding.angles), ("axes", rounding.axes)):
        if found:
            names = ", ".join(found)
            what = "right angles" if kind == "angles" else "coordinate axes"
            most = max(found.values())
            lines.append(f"rounded {kind} idealised: {names} missed {what} by up to {most:.2g} rad; {far}")
    return lines

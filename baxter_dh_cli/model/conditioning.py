"""Rows whose exact DH numbers are ill-conditioned: consecutive axes nearly parallel.

Two axes ε rad from parallel, r m apart and tilted within their common plane, meet their
common normal about r / ε away, so the exact table's d on both rows is of that length (a
calibrated UR5e: d2 = 1163 m, 2.2e-4 rad) and moves by about (r / ε²) per rad the axes turn:
metres per µrad. The table stays exact (the verification proves it); this module only says
which rows are so, by how much, so a user can choose a well-conditioned form (the URDF itself,
or an ETS model) where the numbers must be read, fitted or trusted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from baxter_dh_cli.model import dh, kinematics
from baxter_dh_cli.model import transforms as tf
from baxter_dh_cli.model.chain import Chain

URAD = 1e-6  # rad: the sensitivity is said per µrad, the scale of a calibration's corrections


@dataclass(frozen=True, slots=True)
class IllConditioned:
    """A pair of consecutive rows whose axes are nearly parallel and whose d are long."""

    rows: tuple[int, int]  # 1-based rows of the two axes
    joints: tuple[str, str]
    angle: float  # rad between the axes (from parallel or antiparallel, in (0, pi/2])
    distance: float  # m: how far from the joints the common normal meets the axes
    d_per_urad: float  # m: how far d moves per µrad the axes turn towards each other


def size(chain: Chain) -> float:
    """The chain's size (m): its joint offsets and tail, at least 1 mm."""
    total = sum(float(tf.norm(j.origin[:3, 3])) for j in chain.joints)
    return max(total + float(tf.norm(chain.tail[:3, 3])), 1e-3)


def ill_conditioned(chain: Chain, model: dh.DHModel) -> tuple[IllConditioned, ...]:
    """The pairs of consecutive axes whose common normal lies beyond the chain's size from the
    joints, where the table's d (or prismatic offset) is longer than the chain, too."""
    frames = kinematics.chain_frames(chain, np.zeros(len(chain.joints)))
    points = [f[:3, 3] for f in frames[:-1]]
    axes = [f[:3, :3] @ j.axis / tf.norm(j.axis) for f, j in zip(frames[:-1], chain.joints, strict=True)]
    limit = size(chain)
    found = []
    for k in range(len(chain.joints) - 1):
        rows = model.rows[k : k + 2]
        long = max(abs(r.d if r.type == "revolute" else r.offset) for r in rows)
        if long <= limit:  # the usual case, read off the table: no geometry needed
            continue
        s = float(tf.norm(tf.cross(axes[k], axes[k + 1])))
        if s <= dh.PARALLEL_TOL:
            continue
        foot_a, foot_b, _, _ = dh._feet(points[k], axes[k], points[k + 1], axes[k + 1])
        far = max(float(tf.norm(foot_a - points[k])), float(tf.norm(foot_b - points[k + 1])))
        if far <= limit:
            continue
        angle = math.asin(min(s, 1.0))
        found.append(
            IllConditioned((k + 1, k + 2), (rows[0].joint, rows[1].joint), angle, far, far / angle * URAD)
        )
    return tuple(found)


def notices(found: tuple[IllConditioned, ...]) -> list[str]:
    """One line per ill-conditioned pair, and where the well-conditioned forms are."""
    return [
        f"ill-conditioned rows {c.rows[0]}, {c.rows[1]} ({c.joints[0]}, {c.joints[1]}): the axes are "
        f"{c.angle:.2g} rad from parallel and their common normal lies {c.distance:.3g} m out, so d "
        f"moves {c.d_per_urad:.2g} m per µrad they turn; the table is exact, but for numbers to read "
        f"or fit use the corrected URDF (calibrate --urdf-out) or -f rtb-python-ets"
        for c in found
    ]

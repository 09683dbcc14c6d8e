"""The mass-properties stage, rewritten for speed, gives the bits of its definition.

``bodies`` moves every link's <inertial> into its link frame and then into its body's frame for
all links at once (``_transformed_all``); the definition is ``Inertial.transformed``, one link at
a time. They must agree bit for bit, the sign of zero included, on many generated bodies."""

from __future__ import annotations

import numpy as np
import pytest

from baxter_dh_cli.model import chain, dh, inertia, kinematics, numbers
from baxter_dh_cli.model import transforms as tf
from baxter_dh_cli.model.inertia import Inertial, _summed, _transformed_all
from baxter_dh_cli.source import load


def _pose(rng: np.random.Generator) -> np.ndarray:
    kind = rng.integers(0, 4)
    if kind == 0:
        return np.eye(4)  # the pose of a link on the chain in its own body's frame
    axis = rng.standard_normal(3)
    pose = tf.axis_rotation(axis / np.linalg.norm(axis), float(rng.uniform(-np.pi, np.pi)))
    pose = np.array(pose)
    if kind == 1:  # rpy of quarter turns, as URDFs write them
        pose[:3, :3] = np.round(pose[:3, :3])
    pose[:3, 3] = rng.standard_normal(3) * 10.0 ** rng.uniform(-3, 1)
    if kind == 2:
        pose[:3, 3] = np.round(pose[:3, 3], 3)
    return pose


def _inertia(rng: np.random.Generator) -> np.ndarray:
    inertia = rng.standard_normal((3, 3)) * 10.0 ** rng.uniform(-9, 1)
    inertia = (inertia + inertia.T) / 2.0
    if rng.random() < 0.5:  # a diagonal tensor with short decimals, zeros of either sign
        inertia = np.diag(np.round(np.abs(np.diag(inertia)), 6))
        inertia[0, 1] = inertia[1, 0] = rng.choice([0.0, -0.0])
    return inertia


def _bits(a: np.ndarray) -> bytes:
    return np.ascontiguousarray(a, dtype=float).tobytes()


@pytest.mark.parametrize("seed", range(3))
def test_stacked_transforms_are_one_link_at_a_time_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    for k in (1, 2, 7, 22):
        for _ in range(100):
            origins = np.array([_pose(rng) for _ in range(k)])
            poses = np.array([_pose(rng) for _ in range(k)])
            inertias = np.array([_inertia(rng) for _ in range(k)])
            r, inertia = _transformed_all(np.zeros((k, 3)), inertias, origins)
            r, inertia = _transformed_all(r, inertia, poses)
            for i in range(k):
                one = Inertial(1.0, np.zeros(3), inertias[i]).transformed(origins[i]).transformed(poses[i])
                assert _bits(r[i]) == _bits(one.r)
                assert _bits(inertia[i]) == _bits(one.I)


def _mass(rng: np.random.Generator) -> float:
    return float(rng.choice([0.0, round(rng.uniform(0, 5), 5), 10.0 ** rng.uniform(-6, 3)]))


@pytest.mark.parametrize("seed", range(3))
def test_summed_bodies_are_sequential_sums_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    for _ in range(300):
        n, k = int(rng.integers(1, 5)), int(rng.integers(1, 12))
        owner = [int(b) for b in rng.integers(0, n, size=k)]
        masses = [_mass(rng) for _ in range(k)]
        if rng.random() < 0.2:  # a mass cancelling the sum so far: __add__ resets to zero
            masses[-1] = -sum(m for m, b in zip(masses[:-1], owner, strict=False) if b == owner[-1])
        r = rng.standard_normal((k, 3)) * 10.0 ** rng.uniform(-4, 1)
        r[rng.random((k, 3)) < 0.2] = 0.0
        inertia = np.array([_inertia(rng) for _ in range(k)])
        expected = [Inertial.zero() for _ in range(n)]
        for body, m, r_i, inertia_i in zip(owner, masses, r, inertia, strict=True):
            expected[body] = expected[body] + Inertial(m, r_i, inertia_i)
        for got, want in zip(_summed(n, owner, masses, r, inertia), expected, strict=True):
            assert np.float64(got.m).tobytes() == np.float64(want.m).tobytes()
            assert _bits(got.r) == _bits(want.r)
            assert _bits(got.I) == _bits(want.I)


def _in_dh_frames_row_by_row(the_chain, model, found):
    """``inertia.in_dh_frames`` as defined: one row at a time."""
    n = len(the_chain.joints)
    urdf_frames = kinematics.chain_frames(the_chain, np.zeros(n))
    dh_poses = kinematics.dh_frames(model, np.zeros(n))
    out = []
    for i in range(n):
        to_dh = np.linalg.inv(dh_poses[i + 1]) @ urdf_frames[i]
        out.append(inertia._written(found.links[i].transformed(to_dh)))
    return tuple(out)


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize(
    ("base", "tip"),
    [("left_arm_mount", "left_gripper"), ("right_arm_mount", "right_gripper"), ("base", "left_gripper")],
)
def test_dh_frame_bodies_are_row_by_row_bit_for_bit(convention, base, tip):
    urdf = load.parse(load.load().urdf)
    the_chain = chain.extract(urdf, base, tip)
    model = numbers.written(dh.solve(the_chain, convention))
    found = inertia.bodies(urdf, the_chain)
    got = inertia.in_dh_frames(the_chain, model, found)
    want = _in_dh_frames_row_by_row(the_chain, model, found)
    assert len(got) == len(want) == len(the_chain.joints)
    for a, b in zip(got, want, strict=True):
        assert (np.float64(a.m).tobytes(), _bits(a.r), _bits(a.I)) == (
            np.float64(b.m).tobytes(),
            _bits(b.r),
            _bits(b.I),
        )


def test_stacked_inverse_is_one_pose_at_a_time_bit_for_bit():
    rng = np.random.default_rng(11)
    for k in (1, 7, 22):
        for _ in range(100):
            a = np.array([_pose(rng) @ _pose(rng) for _ in range(k)])
            b = np.array([_pose(rng) for _ in range(k)])
            stacked = np.linalg.inv(a) @ b
            for i in range(k):
                assert _bits(stacked[i]) == _bits(np.linalg.inv(a[i]) @ b[i])


def test_stacked_dot_products_are_numpys_dot_bit_for_bit():
    rng = np.random.default_rng(13)
    for _ in range(500):
        d = rng.standard_normal((int(rng.integers(1, 30)), 3)) * 10.0 ** rng.uniform(-6, 3)
        d[rng.random(d.shape) < 0.1] = 0.0
        stacked = (d[:, None, :] @ d[:, :, None])[:, 0, 0]
        assert _bits(stacked) == _bits(np.array([np.dot(row, row) for row in d]))

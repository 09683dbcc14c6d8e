"""transforms.py against explicit matrices and products of elementary motions."""

from __future__ import annotations

import math

import numpy as np
import pytest
import urdfgen

from baxter_dh_cli.model import transforms as tf

RNG_SEED = 11


def _elementary(kind: str, value: float) -> np.ndarray:
    """Hand-written elementary motions, independent of transforms.py."""
    c, s = math.cos(value), math.sin(value)
    t = np.eye(4)
    if kind == "rx":
        t[1:3, 1:3] = [[c, -s], [s, c]]
    elif kind == "ry":
        t[0, 0], t[0, 2], t[2, 0], t[2, 2] = c, s, -s, c
    elif kind == "rz":
        t[0:2, 0:2] = [[c, -s], [s, c]]
    elif kind == "tx":
        t[0, 3] = value
    elif kind == "tz":
        t[2, 3] = value
    return t


def _product(*factors) -> np.ndarray:
    out = np.eye(4)
    for kind, value in factors:
        out = out @ _elementary(kind, value)
    return out


def test_elementary_rotations_are_right_handed():
    q = math.pi / 2
    assert tf.rotz(q)[:3, :3] @ (1, 0, 0) == pytest.approx((0, 1, 0), abs=1e-16)
    assert tf.rotx(q)[:3, :3] @ (0, 1, 0) == pytest.approx((0, 0, 1), abs=1e-16)
    assert tf.roty(q)[:3, :3] @ (0, 0, 1) == pytest.approx((1, 0, 0), abs=1e-16)
    for f, kind in ((tf.rotx, "rx"), (tf.roty, "ry"), (tf.rotz, "rz")):
        assert np.array_equal(f(0.37), _elementary(kind, 0.37))


def test_rotations_broadcast():
    angles = np.linspace(-3, 3, 7).reshape(7, 1) + np.zeros((1, 5))
    out = tf.rotz(angles)
    assert out.shape == (7, 5, 4, 4)
    assert np.array_equal(out[3, 2], tf.rotz(angles[3, 2]))


@pytest.mark.parametrize(
    "rpy", [(0.1, 0.2, 0.3), (1.57079632679, 0, 1.57079632679), (-1.5708, -1.5708, 0), (math.pi, 0.4, -2.0)]
)
def test_rpy_is_rz_ry_rx(rpy):
    roll, pitch, yaw = rpy
    expected = _product(("rz", yaw), ("ry", pitch), ("rx", roll))
    assert np.abs(tf.rpy(*rpy) - expected).max() <= 1e-16
    # The same as urdfgen's own Rodrigues-based origin.
    assert (
        np.abs(
            tf.origin((0.1, -0.2, 0.3), rpy) - urdfgen.origin_matrix(urdfgen.J(xyz=(0.1, -0.2, 0.3), rpy=rpy))
        ).max()
        <= 1e-15
    )


def test_rpy_known_matrix():
    # rpy (pi/2, 0, pi/2): x -> y, y -> z, z -> x (Baxter's e0/w0/w2 joint frames).
    r = tf.rpy(math.pi / 2, 0, math.pi / 2)[:3, :3]
    assert r == pytest.approx(np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0]]), abs=1e-16)


def test_rpy_from_matrix_round_trip():
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(50):
        rpy = rng.uniform((-math.pi, -1.5, -math.pi), (math.pi, 1.5, math.pi))
        assert tf.rpy_from_matrix(tf.rpy(*rpy)) == pytest.approx(rpy, abs=1e-14)


@pytest.mark.parametrize(
    "theta,d,a,alpha", [(0.3, 0.2, 0.1, -1.2), (-2.0, 0.0, 0.069, math.pi / 2), (math.pi, -0.4, 0.0, math.pi)]
)
def test_dh_standard_is_the_product(theta, d, a, alpha):
    expected = _product(("rz", theta), ("tz", d), ("tx", a), ("rx", alpha))
    assert np.abs(tf.dh_standard(theta, d, a, alpha) - expected).max() <= 1e-16


@pytest.mark.parametrize(
    "theta,d,a,alpha", [(0.3, 0.2, 0.1, -1.2), (-2.0, 0.0, 0.069, math.pi / 2), (math.pi, -0.4, 0.0, math.pi)]
)
def test_dh_modified_is_the_product(theta, d, a, alpha):
    expected = _product(("rx", alpha), ("tx", a), ("rz", theta), ("tz", d))
    assert np.abs(tf.dh_modified(theta, d, a, alpha) - expected).max() <= 1e-16


def test_dh_broadcasts_over_theta():
    theta = np.linspace(-3, 3, 11)
    for f in (tf.dh_standard, tf.dh_modified):
        out = f(theta, 0.2, 0.1, 0.5)
        assert out.shape == (11, 4, 4)
        assert np.array_equal(out[4], f(theta[4], 0.2, 0.1, 0.5))


def test_inverse_of_rigid_transforms():
    rng = np.random.default_rng(RNG_SEED)
    ts = np.stack([tf.origin(rng.uniform(-1, 1, 3), rng.uniform(-3, 3, 3)) for _ in range(20)])
    inv = tf.inverse(ts)
    assert np.abs(ts @ inv - np.eye(4)).max() <= 1e-15
    assert np.abs(inv @ ts - np.eye(4)).max() <= 1e-15
    assert np.abs(inv[5] - np.linalg.inv(ts[5])).max() <= 1e-15


def test_one_transform_is_inverted_as_a_stack_of_them_is_bit_for_bit():
    """The 2-D fast path gives what the batched einsum gives, signs of zeros included, and the
    inverse that numpy's general one gives to rounding."""
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(2000):
        t = np.eye(4)
        t[:3, :3] = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        t[:3, 3] = rng.normal(size=3) * 10 ** rng.uniform(-6, 3)
        one, stacked = tf.inverse(t), tf.inverse(t[None])[0]
        assert np.array_equal(one, stacked) and np.array_equal(np.signbit(one), np.signbit(stacked))
        assert np.abs(one - np.linalg.inv(t)).max() <= 1e-12 * max(1.0, np.abs(t).max())
    assert np.array_equal(tf.inverse(np.eye(4)), np.eye(4))


def test_axis_rotation_and_translation():
    axis = np.array([1.0, 2.0, -2.0]) / 3.0
    for q in (0.0, 0.4, -2.5):
        expected = urdfgen.motion(urdfgen.J(axis=tuple(axis)), q)
        assert np.abs(tf.axis_rotation(axis, q) - expected).max() <= 1e-15
        moved = tf.axis_translation(axis, q)
        assert np.array_equal(moved[:3, :3], np.eye(3)) and moved[:3, 3] == pytest.approx(q * axis, abs=1e-16)
    assert tf.axis_rotation(axis, np.zeros((3, 2))).shape == (3, 2, 4, 4)


@pytest.mark.parametrize("angle", [1e-15, 1e-12, 1e-9, 1e-6, 1e-3, 1.0, 3.0, math.pi])
def test_rotation_angle_exact_for_tiny_angles(angle):
    axis = np.array([0.6, 0.0, 0.8])
    got = tf.rotation_angle(np.eye(4), tf.axis_rotation(axis, angle))
    assert got == pytest.approx(angle, rel=1e-6)


def test_rotation_angle_beats_the_trace_formula():
    # The trace formula acos((tr R - 1) / 2) returns 0 (or ~1e-8) for 1e-12 rad.
    r = tf.rotz(1e-12)
    trace_angle = math.acos(min(1.0, (np.trace(r[:3, :3]) - 1) / 2))
    assert trace_angle == 0.0
    assert tf.rotation_angle(np.eye(4), r) == pytest.approx(1e-12, rel=1e-9)


def test_rotation_angle_is_batched():
    angles = np.array([0.0, 1e-10, 0.5])
    got = tf.rotation_angle(np.eye(4), tf.rotx(angles))
    assert got == pytest.approx(angles, rel=1e-9, abs=0)


def test_cross_is_numpys_bit_for_bit():
    """tf.cross replaces np.cross on single 3-vectors (the solver's and the chain's): the same
    floats, not merely close ones, so no table changes."""
    rng = np.random.default_rng(RNG_SEED)
    for scale in (1e-9, 1.0, 1e6):
        for _ in range(2000):
            a, b = rng.normal(size=3) * scale, rng.normal(size=3)
            assert np.array_equal(tf.cross(a, b), np.cross(a, b))
    assert np.array_equal(tf.cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0])


def test_norm_is_numpys_bit_for_bit():
    """tf.norm replaces np.linalg.norm(v) in the model (axes, offsets, feet of normals): the same
    floats, not merely close ones, so no table changes; and the same type (a numpy float: a
    division by a zero norm stays numpy's inf or nan, never ZeroDivisionError)."""
    rng = np.random.default_rng(RNG_SEED)
    for scale in (1e-300, 1e-9, 1.0, 1e6, 1e300):
        for size in (2, 3, 4, 9):
            for _ in range(500):
                v = rng.normal(size=size) * scale
                with np.errstate(over="ignore"):  # 1e300: both overflow to inf
                    got, expected = tf.norm(v), np.linalg.norm(v)
                assert got == expected or (np.isnan(got) and np.isnan(expected))
    for v in (
        [3, 4],
        (0.0, 0.0, 0.0),
        np.eye(3),
        np.arange(12.0).reshape(3, 4)[:, 1:],
        [np.inf, 1.0],
        [np.nan],
    ):
        got, expected = tf.norm(v), np.linalg.norm(v)
        assert got == expected or (np.isnan(got) and np.isnan(expected))
        assert type(got) is type(expected) is np.float64

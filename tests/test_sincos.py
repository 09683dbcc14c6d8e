"""The verification's own cosines and sines (kinematics.sincos: a table and a short series)
against libm's, and the products it feeds against the plain products of 4x4 transforms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baxter_dh_cli import api
from baxter_dh_cli.model import kinematics, verify

ULP_1 = 2.0**-52  # the spacing of doubles just above 1: one unit in the last place of cos, sin


@pytest.mark.parametrize(
    "low, high",
    [(-3.2, 3.2), (-2 * math.pi, 2 * math.pi), (-1e4, 1e4), (-4e5, 4e5), (-1e-3, 1e-3)],
    ids=["pi", "two-pi", "reduced", "reduced-far", "small"],
)
def test_sincos_is_within_one_unit_of_libm(low, high):
    x = np.random.default_rng(3).uniform(low, high, 4000)
    out = np.empty(x.shape, complex)
    kinematics.sincos(x, out, kinematics.Work())
    cos = np.array([math.cos(v) for v in x])
    sin = np.array([math.sin(v) for v in x])
    # libm is within half a unit; these within one, so the two differ by at most 1.5 units
    assert np.abs(out.real - cos).max() <= 1.5 * ULP_1
    assert np.abs(out.imag - sin).max() <= 1.5 * ULP_1


def test_sincos_of_exact_angles():
    x = np.array([0.0, -0.0, math.pi / 2, math.pi, 2 * math.pi, -2 * math.pi, 1e-300, 7.0])
    out = np.empty(x.shape, complex)
    kinematics.sincos(x, out, kinematics.Work())
    assert out[0] == 1 and out[1] == 1 and out[6] == complex(1.0, 1e-300)
    np.testing.assert_allclose(out.real, np.cos(x), rtol=0, atol=1.5 * ULP_1)
    np.testing.assert_allclose(out.imag, np.sin(x), rtol=0, atol=1.5 * ULP_1)


def test_sincos_leaves_huge_and_nan_angles_to_libm():
    x = np.array([1e12, -3e9, 0.5])
    out = np.empty(x.shape, complex)
    kinematics.sincos(x, out, kinematics.Work())
    assert np.array_equal(out.real, np.cos(x)) and np.array_equal(out.imag, np.sin(x))
    x[1] = np.nan
    kinematics.sincos(x, out, kinematics.Work())
    assert np.isnan(out[1].real) and np.isnan(out[1].imag)


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_the_verifications_products_are_the_products_of_the_transforms(convention):
    conv = api.convert(chain="left", convention=convention, samples=10)
    chain, written, model = conv.chain, conv.idealisation.written_chain, conv.model
    q = verify.configurations(chain, 3000, seed=8)
    motions = kinematics.Motions(q, kinematics.Work())  # the table's cosines and sines
    dh = kinematics.poses_columns(kinematics.dh_plan(model), q, model.base, motions).transpose(2, 1, 0)
    expected = model.base
    for a in kinematics.dh_links(model, q):
        expected = expected @ a
    expected = expected @ model.tool
    np.testing.assert_allclose(dh, expected[:, :3, :], rtol=0, atol=1e-13)
    for c in (chain, written):
        urdf = kinematics.poses_columns(kinematics.chain_plan(c), q, np.eye(4), motions).transpose(2, 1, 0)
        plain = kinematics.chain_frames(c, q)[-1]
        np.testing.assert_allclose(urdf, plain[:, :3, :], rtol=0, atol=1e-13)

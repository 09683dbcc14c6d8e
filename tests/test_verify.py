"""Verification is vectorised: whole blocks of configurations per array operation, never a
Python loop per sample, and the fast products equal the plain products of 4x4 transforms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baxter_dh_cli import api, kinematics, verify


@pytest.fixture(scope="module", params=["standard", "modified"])
def baxter(request):
    conv = api.convert(chain="left", convention=request.param, samples=10)
    return conv.chain, conv.model


def test_fast_rows_are_the_products_of_the_transforms(baxter):
    chain, model = baxter
    q = verify.configurations(chain, 500, seed=4)
    urdf = kinematics.chain_frames(chain, q)[-1]  # joint origin · motion, link by link
    dh = model.base
    for a in kinematics.dh_links(model, q):
        dh = dh @ a
    dh = dh @ model.tool
    np.testing.assert_allclose(kinematics.chain_rows(chain, q), urdf[:, :3, :], rtol=0, atol=1e-13)
    np.testing.assert_allclose(kinematics.dh_rows(model, q), dh[:, :3, :], rtol=0, atol=1e-13)


def test_100000_samples_take_a_handful_of_array_calls(baxter, monkeypatch):
    chain, model = baxter
    calls = {"urdf": [], "dh": []}
    chain_rows, dh_rows = kinematics.chain_rows, kinematics.dh_rows

    def counted(name, f):
        def wrapper(what, q, trig=None):
            calls[name].append(len(q))
            return f(what, q, trig)

        return wrapper

    monkeypatch.setattr(kinematics, "chain_rows", counted("urdf", chain_rows))
    monkeypatch.setattr(kinematics, "dh_rows", counted("dh", dh_rows))
    report = verify.check(chain, model, samples=100_000)
    blocks = math.ceil(100_001 / verify.BLOCK)  # the zero pose and the samples
    assert calls["urdf"] == calls["dh"] and len(calls["urdf"]) == blocks
    assert sum(calls["urdf"]) == 100_001 and max(calls["urdf"]) == verify.BLOCK
    assert report.passed and report.samples == 100_000

"""Verification is vectorised: whole blocks of configurations per array operation, never a
Python loop per sample, and the fast products equal the plain products of 4x4 transforms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baxter_dh_cli import api
from baxter_dh_cli.model import kinematics, verify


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
    np.testing.assert_allclose(kinematics.chain_poses_3x4(chain, q), urdf[:, :3, :], rtol=0, atol=1e-13)
    np.testing.assert_allclose(kinematics.dh_poses_3x4(model, q), dh[:, :3, :], rtol=0, atol=1e-13)


def _counted_products(monkeypatch) -> list[int]:
    """The number of configurations of each product ``verify`` computes (URDF or DH)."""
    calls: list[int] = []
    poses_columns = kinematics.poses_columns

    def counted(plan, q, start, trig=None):
        calls.append(len(q))
        return poses_columns(plan, q, start, trig)

    monkeypatch.setattr(kinematics, "poses_columns", counted)
    return calls


def test_100000_samples_take_a_handful_of_array_calls(baxter, monkeypatch):
    chain, model = baxter
    calls = _counted_products(monkeypatch)
    report = verify.check(chain, model, samples=100_000)
    blocks = math.ceil(100_001 / verify.BLOCK)  # the zero pose and the samples
    assert len(calls) == 2 * blocks  # the URDF's and the DH model's product, block by block
    assert sum(calls) == 2 * 100_001 and max(calls) == verify.BLOCK
    assert report.passed and report.samples == 100_000


def test_the_distance_from_the_urdf_as_written_shares_the_pass(monkeypatch):
    """Baxter's rounded angles: verified against the idealised chain and measured against the
    chain as written on the same configurations, with one DH product for both."""
    conv = api.convert(chain="left", samples=10)
    solved, written, model = conv.chain, conv.idealisation.written_chain, conv.model
    alone = [verify.check(c, model, samples=3000, seed=5) for c in (solved, written)]
    calls = _counted_products(monkeypatch)
    both = verify.check_each([solved, written], model, samples=3000, seed=5)
    assert len(calls) == 3 and sum(calls) == 3 * 3001  # URDF as meant, as written, DH: once each
    for one, shared in zip(alone, both, strict=True):
        assert (one.samples, one.seed) == (shared.samples, shared.seed)
        for key in ("max_position", "mean_position", "max_orientation", "mean_orientation"):
            assert getattr(shared, key) == pytest.approx(getattr(one, key), rel=1e-12, abs=1e-18)
    assert both[1].max_position > 1e3 * both[0].max_position  # the written chain is the far one


def test_configurations_are_numpys_uniform_draws():
    """The same configurations as ``rng.uniform(lower, upper)`` draws, bit for bit."""
    conv = api.convert(chain="left", samples=10)
    bounds = verify.sample_ranges(conv.chain)
    q = verify.configurations(conv.chain, 5000, seed=9)
    expected = np.random.default_rng(9).uniform(bounds[:, 0], bounds[:, 1], size=(5000, len(bounds)))
    assert np.array_equal(q[0], np.zeros(len(bounds))) and np.array_equal(q[1:], expected)


@pytest.mark.parametrize(("lower", "upper"), [("0", "0"), ("0.7", "0.7"), ("0.2", "0.2001")])
def test_a_locked_joint_is_still_moved_so_a_wrong_row_is_caught(tmp_path, lower, upper):
    """lower = upper locks a joint in use, but the FK identity must hold for every value."""
    import dataclasses

    from paths import FIXTURES

    text = (FIXTURES / "three_link.urdf").read_text()
    path = tmp_path / "locked.urdf"
    path.write_text(text.replace('lower="-2.5" upper="2.5"', f'lower="{lower}" upper="{upper}"'))
    conv = api.convert(str(path), tip="tool0")
    assert conv.report.passed
    lo, hi = verify.sample_ranges(conv.chain)[0]
    assert hi - lo >= 2 * verify.REVOLUTE_SPAN - 1e-12 and lo < float(lower) <= float(upper) < hi
    # joint 1 made prismatic: right at the locked value, wrong everywhere else
    row = conv.model.rows[0]
    wrong = dataclasses.replace(row, type="prismatic", theta=row.theta + row.offset, d=0.0, offset=row.d)
    model = dataclasses.replace(conv.model, rows=(wrong, *conv.model.rows[1:]))
    assert not verify.check(conv.chain, model).passed


@pytest.mark.parametrize(("lower", "upper"), [(7.0, 7.5), (-7.5, -7.0), (20.0, 40.0)])
def test_limits_beyond_the_span_are_sampled_within_them(tmp_path, lower, upper):
    from paths import FIXTURES

    text = (FIXTURES / "three_link.urdf").read_text()
    path = tmp_path / "far.urdf"
    path.write_text(text.replace('lower="-2.5" upper="2.5"', f'lower="{lower}" upper="{upper}"'))
    conv = api.convert(str(path), tip="tool0")
    lo, hi = verify.sample_ranges(conv.chain)[0]
    assert lower <= lo < hi <= upper and hi - lo == min(upper - lower, verify.REVOLUTE_SPAN)
    q = verify.configurations(conv.chain, 500)[1:, 0]
    assert lower <= q.min() and q.max() <= upper


def test_the_pass_verifies_the_configurations_that_configurations_draws(monkeypatch):
    """Issue 21's guarantee: drawn block by block into reused buffers, the configurations
    verified are ``configurations(chain, samples, seed)``, bit for bit, across block edges."""
    conv = api.convert(chain="left", samples=10)
    seen: list[np.ndarray] = []
    real = verify._errors

    def recorded(chains, model, q, *args, **kwargs):
        seen.append(np.array(q, copy=True))
        return real(chains, model, q, *args, **kwargs)

    monkeypatch.setattr(verify, "_errors", recorded)
    samples = 2 * verify.BLOCK + 17
    verify.check_each([conv.chain, conv.idealisation.written_chain], conv.model, samples=samples, seed=3)
    assert [len(q) for q in seen] == [verify.BLOCK, verify.BLOCK, 18]
    expected = verify.configurations(conv.chain, samples, seed=3)
    assert np.array_equal(np.concatenate(seen), expected)


def test_pooled_buffers_are_apart_aligned_and_of_their_type():
    """Work(pooled=True) cuts its arrays from shared chunks: none overlaps another, each is
    aligned as numpy's own (64 bytes), and one larger than a chunk gets a chunk of its own."""
    work = kinematics.Work(pooled=True)
    shapes = [((3, 8192), float), ((7, 8192), complex), ((4, 3, 8193), float), ((11,), float)]
    arrays = [work.get(("k", i), shape, dtype) for i, (shape, dtype) in enumerate(shapes)]
    arrays.append(work.get("big", (kinematics.Work.CHUNK // 8 + 5,)))
    for i, a in enumerate(arrays):
        assert a.ctypes.data % 64 == 0 and a.flags.c_contiguous and a.flags.writeable
        for b in arrays[i + 1 :]:
            assert not np.shares_memory(a, b)
    assert [a.dtype for a in arrays] == [np.dtype(float), np.dtype(complex), np.dtype(float)] + 2 * [
        np.dtype(float)
    ]
    assert work.get(("k", 0), (3, 100)).base is not None  # the same buffer again, a smaller view
    assert np.shares_memory(work.get(("k", 0), (3, 100)), arrays[0])


def test_pooled_buffers_give_the_same_errors_bit_for_bit(baxter):
    chain, model = baxter
    q = verify.configurations(chain, verify.BLOCK - 1, seed=11)
    plans = [kinematics.chain_plan(chain)]
    dh_plan = kinematics.dh_plan(model)
    found = []
    for pooled in (False, True):
        work = kinematics.Work(pooled=pooled)
        ((position, orientation),) = verify._errors([chain], model, q, dh_plan, plans, work)
        found.append((position.copy(), orientation.copy()))
    (p0, o0), (p1, o1) = found
    assert np.array_equal(p0, p1) and np.array_equal(o0, o1)
    independent_p, independent_o = verify.errors(chain, model, q)  # a fresh, plain Work
    assert np.array_equal(p1, independent_p) and np.array_equal(o1, independent_o)

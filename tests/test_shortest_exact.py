"""``numbers.shortest``'s fast path gives exactly the float of its definition, for every input.

The definition (brute force): the first d in 1..17 whose ``float(f"{v:.{d}g}")`` is within the
bound of v, else v; 0 where |v| <= bound; inf and nan passed on. The bisection the tool used
before the fast path is checked too. Bits are compared, so the sign of zero and nan count."""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest

from baxter_dh_cli.model import numbers


def brute_force(value: float, bound: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        return value
    if abs(value) <= bound:
        return 0.0
    for digits in range(1, 18):
        candidate = float(f"{value:.{digits}g}")
        if abs(candidate - value) <= bound:
            return candidate
    return value


def bisection(value: float, bound: float) -> float:
    """The bisection ``shortest`` was before its fast path (kept verbatim as a second oracle)."""
    value = float(value)
    if abs(value) <= bound or not math.isfinite(value):
        return 0.0 if math.isfinite(value) else value
    low, high = 1, 17
    while low < high:
        digits = (low + high) // 2
        if abs(float(f"{value:.{digits}g}") - value) <= bound:
            high = digits
        else:
            low = digits + 1
    candidate = float(f"{value:.{low}g}")
    return candidate if abs(candidate - value) <= bound else value


def bits(value: float) -> bytes:
    return struct.pack("<d", value)


def generated(rng: np.random.Generator, count: int) -> list[float]:
    sign = rng.choice([-1.0, 1.0], size=count)
    magnitude = 10.0 ** rng.uniform(-15, 6, size=count)
    short = [
        round(float(m), int(k))
        for m, k in zip(rng.uniform(-10, 10, count), rng.integers(0, 13, count), strict=True)
    ]
    scaled = [
        float(f"{m:.{int(k)}g}") for m, k in zip(magnitude * sign, rng.integers(1, 13, count), strict=True)
    ]
    noise = 10.0 ** rng.uniform(-17, -11, size=count) * rng.choice([-1.0, 1.0], size=count)
    values = list(sign * magnitude)
    values += short + scaled
    values += [
        s + float(e) for s, e in zip(short + scaled, np.concatenate([noise, noise[::-1]]), strict=True)
    ]
    values += [s * (1.0 + float(e)) for s, e in zip(scaled, noise, strict=True)]  # a few ulps off
    values += [math.nextafter(s, math.inf) for s in short] + [math.nextafter(s, -math.inf) for s in scaled]
    return values


EDGES = [0.0, -0.0, math.inf, -math.inf, math.nan, -math.nan, 5e-324, -5e-324, 2.2e-308, 1e-310,
         1e-12, -1e-12, math.nextafter(1e-12, 1.0), math.nextafter(1e-12, 0.0), 1e-15, 1.5e-12, 2e-12,
         0.5, 0.05, 1.0, 9.999999999999, 99.9999999999995, 1e6, 123456.789012345, 1e16, 1e300, 1.7e308,
         0.36441999999999997, 0.06900000000000003, -4.994520637349681e-13, 0.05117000000000001]  # fmt: skip


@pytest.mark.parametrize("bound", [numbers.BOUND, numbers.ROTATION_BOUND, 1e-9, 0.5e-12])
def test_edges_are_the_definition(bound):
    for value in EDGES + [bound, -bound, math.nextafter(bound, 1.0), bound + 1e-27]:
        for v in (value, bound - value, value + bound, value - bound):
            got = numbers.shortest(v, bound)
            assert bits(got) == bits(brute_force(v, bound)) == bits(bisection(v, bound)), (v, bound)


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("bound", [numbers.BOUND, numbers.ROTATION_BOUND, 1e-9])
def test_generated_values_are_the_definition(seed, bound):
    rng = np.random.default_rng(seed)
    values = generated(rng, 4000)
    values += [bound * float(x) for x in rng.uniform(0.5, 3.0, 2000)]  # near the bound's edge
    values += [-v for v in values]
    for v in values:
        got = numbers.shortest(v, bound)
        assert bits(got) == bits(brute_force(v, bound)) == bits(bisection(v, bound)), (v, bound)


def test_the_fast_path_serves_the_numbers_the_tool_writes():
    """Not vacuous: for lengths, inertias and masses at BOUND the fast path answers nearly always."""
    rng = np.random.default_rng(5)
    values = [v for v in generated(rng, 4000) if numbers.BOUND < abs(v) < 10.0]
    proven = [numbers._proven(v, numbers.BOUND) for v in values]
    assert sum(p is not None for p in proven) > 0.95 * len(values)
    for v, p in zip(values, proven, strict=True):
        if p is not None:
            assert bits(p) == bits(brute_force(v, numbers.BOUND))

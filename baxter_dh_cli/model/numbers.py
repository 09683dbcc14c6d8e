"""Numbers as a person writes them: the DH model rounded to the shortest decimals within BOUND.

``written(model)`` replaces every value of a table (theta, d, a, alpha, offset, the translations
of base and tool) by the shortest decimal within ``BOUND`` of it (0.36441999999999997 -> 0.36442,
-4.99e-13 -> 0), and angles within their bound of a multiple of π/2 by that multiple exactly (so
scripts can write ``pi/2``). An angle's bound is ``BOUND`` per metre of the chain's lengths (at
most ``BOUND``), so no written angle moves the tip by more than ``BOUND``: the written table is
within about (2n + 2)·BOUND of the computed one for n rows. The model the tool verifies and
exports is the written one, so the reported error is that of the table as printed.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from baxter_dh_cli.model import transforms as tf

BOUND = 1e-12  # m and rad: how far a written number may be from the computed one


def shortest(value: float, bound: float = BOUND) -> float:
    """The float of the shortest decimal within ``bound`` of ``value`` (0 where |value| <= bound)."""
    value = float(value)
    if abs(value) <= bound or not math.isfinite(value):
        return 0.0 if math.isfinite(value) else value
    fast = _proven(value, bound)
    return _searched(value, bound) if fast is None else fast


def _proven(value: float, bound: float) -> float | None:
    """``shortest`` of a finite |value| > bound where it can be proven quickly, else None.

    A guess from the value rounded to the bound's decimal place (within half the bound), proven
    by roundings clear of the bound by more than float error: a clear hit at d digits (every
    longer rounding is as near: they are the nearest decimals) and a clear miss at d - 1 (every
    shorter one as far) make d the first within, as ``_searched`` finds. Where a rounding is not
    clear (within a few ulps of the bound's edge, or ulps near the bound), None."""
    slack = 32.0 * math.ulp(value) + 1e-15 * bound
    places = _PLACES if bound == BOUND else math.ceil(-math.log10(2.0 * bound))
    if not (slack < 0.25 * bound and 0 <= places <= 30):
        return None
    digits = len(f"{abs(value):.{places}f}".replace(".", "").strip("0"))
    if not 1 <= digits <= 17:
        return None
    candidate = float(f"{value:.{digits}g}")
    if not abs(candidate - value) <= bound - slack:
        return None
    while digits > 1:
        shorter = float(f"{value:.{digits - 1}g}")
        miss = abs(shorter - value)
        if miss * (1.0 - 1e-15) > bound + slack:
            return candidate
        if not miss <= bound - slack:
            return None
        digits, candidate = digits - 1, shorter
    return candidate


_PLACES = math.ceil(-math.log10(2.0 * BOUND))  # 12: rounding there is within BOUND / 2


def _searched(value: float, bound: float) -> float:
    """``shortest`` by bisection over the digit count: its definition, where the fast path is unsure."""
    # The fewest digits that come within the bound, by bisection: rounding to one more digit
    # is never farther (the shorter decimal is one of its candidates), so "within" is monotone.
    low, high = 1, 17  # 17 digits always give the value back
    while low < high:
        digits = (low + high) // 2
        if abs(float(f"{value:.{digits}g}") - value) <= bound:
            high = digits
        else:
            low = digits + 1
    candidate = float(f"{value:.{low}g}")
    return candidate if abs(candidate - value) <= bound else value


def angle(value: float, bound: float = BOUND) -> float:
    """An angle: k·π/2 exactly where within ``bound`` of it (π, not -π), else ``shortest``."""
    k = round(float(value) / (math.pi / 2))
    if abs(value - k * math.pi / 2) <= bound:
        k = 2 if k == -2 else k
        return 0.0 if k == 0 else k * math.pi / 2
    return shortest(value, bound)


ROTATION_BOUND = 1e-15  # rotation entries are only cleaned of noise: they must stay orthonormal


def matrix(t, bound: float = BOUND) -> np.ndarray:
    """A rigid transform: translation written shortest within ``bound``, rotation entries within
    ROTATION_BOUND (so 6e-17 is 0 and 0.7071067811865476 stays; rounding those to 1e-12 would
    break orthonormality by as much and read no better)."""
    t = np.asarray(t, dtype=float)
    out = np.array([[shortest(v, ROTATION_BOUND) for v in row] for row in t])
    out[:3, 3] = [shortest(v, bound) for v in t[:3, 3]]
    out[3] = (0.0, 0.0, 0.0, 1.0)
    return tf.frozen(out)


def written(model, bound: float = BOUND):
    """The model with every number written as a person would (see the module docstring)."""
    # An angle written ε off turns the rest of the chain by ε: over a lever of the chain's lengths
    # (a km-long normal of nearly parallel axes kept --exact), so angles get the bound per metre.
    lever = sum(abs(r.d) + abs(r.a) + (abs(r.offset) if r.type == "prismatic" else 0.0) for r in model.rows)
    lever += float(tf.norm(model.base[:3, 3]) + tf.norm(model.tool[:3, 3]))
    turn = bound / max(1.0, lever)
    rows = []
    for row in model.rows:
        lengths = {"d": shortest(row.d, bound), "a": shortest(row.a, bound)}
        theta, offset = angle(row.theta, turn), row.offset
        offset = angle(offset, turn) if row.type == "revolute" else shortest(offset, bound)
        alpha = angle(row.alpha, turn)
        rows.append(dataclasses.replace(row, theta=theta, alpha=alpha, offset=offset, **lengths))
    return dataclasses.replace(
        model, rows=tuple(rows), base=matrix(model.base, bound), tool=matrix(model.tool, bound)
    )

"""Prove a DH model: its forward kinematics against the URDF chain's, on many configurations.

Errors are reported in the paper's units: position in mm, orientation in mrad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from baxter_dh_cli import defaults
from baxter_dh_cli.errors import ConversionError, LimitError, VerificationError
from baxter_dh_cli.model import kinematics
from baxter_dh_cli.model import transforms as tf

DEFAULT_SAMPLES = defaults.SAMPLES
DEFAULT_TOLERANCE = defaults.TOLERANCE  # m and rad
# Sampling ranges for joints whose limits do not bound them usefully: continuous and
# "unlimited" (±999999) revolute joints turn through a full circle twice; prismatic joints
# travel at most this far (m) either way.
REVOLUTE_SPAN = 2 * math.pi
PRISMATIC_SPAN = 10.0
# Limits narrower than this (rad or m; lower = upper locks a joint) would leave the joint's
# motion untested, and the FK identity holds for every value: such a joint is sampled over
# the span around its limits instead.
MIN_WIDTH = 1e-3


@dataclass(frozen=True, slots=True)
class Report:
    """Verification result; errors in metres and radians (``*_mm``/``*_mrad`` for display)."""

    samples: int  # random configurations, besides the zero pose
    seed: int
    max_position: float
    mean_position: float
    max_orientation: float
    mean_orientation: float
    tolerance_position: float
    tolerance_orientation: float

    @property
    def passed(self) -> bool:
        return (
            self.max_position <= self.tolerance_position
            and self.max_orientation <= self.tolerance_orientation
        )

    @property
    def failure(self) -> str:
        """What is above the tolerance, each error beside its tolerance in the same unit."""
        return (
            f"DH model differs from the URDF over {self.samples} configurations: "
            f"position max {self.max_position_mm:.3g} mm (tolerance {self.tolerance_position * 1e3:.3g} mm), "
            f"orientation max {self.max_orientation_mrad:.3g} mrad "
            f"(tolerance {self.tolerance_orientation * 1e3:.3g} mrad)"
        )

    @property
    def remedy(self) -> str:
        """The options that go on from here."""
        return f"accept it with --tolerance {_suggest(self)}, or write anyway with --force"

    @property
    def max_position_mm(self) -> float:
        return self.max_position * 1e3

    @property
    def mean_position_mm(self) -> float:
        return self.mean_position * 1e3

    @property
    def max_orientation_mrad(self) -> float:
        return self.max_orientation * 1e3

    @property
    def mean_orientation_mrad(self) -> float:
        return self.mean_orientation * 1e3


def sample_ranges(chain) -> np.ndarray:
    """(n_vars, 2) sampling bounds of the chain's independent joints."""
    by_name = {j.name: j for j in chain.joints}
    bounds = []
    for name in chain.variables:
        joint = by_name[name]
        span = PRISMATIC_SPAN if joint.type == "prismatic" else REVOLUTE_SPAN
        if joint.qlim is None:
            lo, hi = -span, span
        else:
            lower, upper = joint.qlim
            lo, hi = max(lower, -span), min(upper, span)
            if lo > hi:  # limits entirely beyond the span: the span's worth of them
                lo, hi = (lower, min(upper, lower + span)) if lower > 0 else (max(lower, upper - span), upper)
            if hi - lo < MIN_WIDTH:  # (nearly) locked: still move it, around where it is locked
                mid = (lo + hi) / 2
                lo, hi = mid - span, mid + span
        bounds.append((lo, hi))
    return np.array(bounds, dtype=float).reshape(-1, 2)


def available_memory() -> int | None:
    """Bytes of memory this process can still get (Linux: MemAvailable), or None if unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        import os

        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, OSError, ValueError):
        return None


SMALL = 16 * 1024 * 1024  # bytes: a need this small is not checked against what is available


def require_size(samples: int, width: int) -> None:
    """Refuse, before allocating, a number of configurations whose arrays cannot fit in memory.

    Per configuration the pipeline keeps its values, the expanded joint values and a few
    per-configuration results (compare keeps two poses each): ~(4 n + 40) floats.
    """
    need = (int(samples) + 1) * 8 * (4 * max(width, 1) + 40)
    if need <= SMALL:  # not worth reading /proc/meminfo for (~15 µs, every verification)
        return
    have = available_memory()
    if have is not None and need > have:
        raise LimitError(
            f"--samples {samples}: needs about {need / 1e9:.3g} GB of memory, "
            f"{have / 1e9:.3g} GB are available; use fewer samples"
        )


def configurations(chain, samples: int, seed: int = 0) -> np.ndarray:
    """The zero pose followed by ``samples`` uniform random configurations within the limits."""
    bounds = _sampling(chain, samples, seed)
    q = np.empty((samples + 1, len(bounds)))
    for start, block in _draws(bounds, samples, seed, kinematics.Work()):
        q[start : start + len(block)] = block
    return q


def _draws(bounds: np.ndarray, samples: int, seed: int, work: kinematics.Work):
    """(first row, configurations (count, n)) of each block of ``configurations`` in turn, in
    ``work``'s buffers (valid until the next block): the zero pose, then ``samples`` draws.

    rng.uniform(lo, hi) is lo + (hi - lo) · random(), drawn in the same order: the same numbers
    bit for bit (tests/test_verify.py), at half the cost of its broadcasting loop; and the
    generator's stream does not depend on how it is cut, so a block's are those of one draw.
    """
    lo, span = bounds[:, 0], bounds[:, 1] - bounds[:, 0]
    total = samples + 1
    rng = np.random.default_rng(seed)
    for i in range(0, total, BLOCK):
        count = min(BLOCK, total - i)
        u = work.get("u", (count, len(bounds)))
        if i == 0:
            u[0] = 0.0
            rng.random(out=u[1:])
        else:
            rng.random(out=u)
        rows = work.get("q", (len(bounds), count))  # joint by joint: what the products read
        np.multiply(u.T, span[:, None], out=rows)
        rows += lo[:, None]
        if i == 0:
            rows[:, 0] = 0.0  # the zero pose
        yield i, rows.T


def _sampling(chain, samples: int, seed: int) -> np.ndarray:
    """The chain's sampling bounds, once ``samples`` and ``seed`` are found sound."""
    if samples < 0:
        raise ConversionError(f"--samples {samples}: expected a number of configurations, 0 or more")
    if seed < 0:
        raise ConversionError(f"--seed {seed}: expected a non-negative integer")
    bounds = sample_ranges(chain)
    require_size(samples, len(chain.joints))
    return bounds


def errors(chain, model, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position (m) and orientation (rad) error of the DH model at configurations q (independent)."""
    q = np.asarray(q, dtype=float)
    flat = q.reshape(-1, q.shape[-1])
    plans = [kinematics.chain_plan(chain)]
    ((position, orientation),) = _errors([chain], model, flat, kinematics.dh_plan(model), plans)
    return position.reshape(q.shape[:-1]), orientation.reshape(q.shape[:-1])


def _errors(
    chains, model, q, dh_plan, plans, work: kinematics.Work | None = None, bound: float | None = None
) -> list[tuple[np.ndarray, np.ndarray]]:
    """(position, orientation) errors of the DH model against each chain at configurations q
    (count, n_vars): one DH product, shared by every chain; the sines and cosines shared too
    where the chains' joint values are the same.

    ``work``: buffers reused from block to block (the errors returned are among them);
    ``bound`` on |q|, where the caller knows one.
    """
    fresh = work is None
    work = kinematics.Work() if work is None else work
    full = _values(chains[0], q)
    turning = [i for i, j in enumerate(chains[0].joints) if j.type != "prismatic"]
    motions = kinematics.Motions(full, work, bound=bound if full is q else None, turning=turning)
    dh = kinematics.poses_columns(dh_plan, full, model.base, motions)
    out = []
    for k, (chain, plan) in enumerate(zip(chains, plans, strict=True)):
        values = full if chain is chains[0] else _values(chain, q)
        shared = values is full or np.array_equal(values, full)
        moved = motions if shared else kinematics.Motions(values, work, name=k, turning=turning)
        moved.outputs = 1  # the URDF products' results in turn in one buffer (the DH's is 0)
        urdf = kinematics.poses_columns(plan, values, _EYE, moved)
        position, orientation = _distances(urdf, dh, work, k)
        out.append((position.copy(), orientation.copy()) if fresh else (position, orientation))
    return out


def _values(chain, q) -> np.ndarray:
    """Every chain joint's values from the independent ones: q itself where they are the same."""
    return q if _plain(chain) else chain.expand(q)


def _plain(chain) -> bool:
    """Whether the chain's joints are its variables (no mimic joint), in the same order."""
    return tuple(j.name for j in chain.joints) == chain.variables


_EYE = np.eye(4)
# |R1 - R2|_F = 2 sqrt(2) sin(angle / 2) (as tf.rotation_angle); where sin(angle / 2) <= 2^-20,
# angle = 2 asin(f / (2 sqrt 2)) = f (1 + f²/48) / sqrt 2 to a relative 1e-25 (the next term
# is f⁵ / (640 · 2^(9/2))): no asin, which costs ~20 ns a value.
_SERIES_LIMIT = 8 * 2.0**-40  # f² below this
_C0, _C1 = 1 / math.sqrt(2), 1 / (48 * math.sqrt(2))


def _distances(urdf: np.ndarray, dh: np.ndarray, work: kinematics.Work | None = None, key=0):
    """Position and orientation distances of two stacks of poses in columns (4, 3, count)."""
    work = kinematics.Work() if work is None else work
    count = urdf.shape[-1]
    step = work.get("step", (4, 3, count))
    np.subtract(urdf, dh, out=step)
    position = work.get(("position", key), (count,))
    np.einsum("rn,rn->n", step[3], step[3], out=position)
    np.sqrt(position, out=position)
    square = work.get("square", (count,))  # f², then the series' factor
    np.einsum("krn,krn->n", step[:3], step[:3], out=square)
    orientation = work.get(("orientation", key), (count,))
    np.sqrt(square, out=orientation)
    if count and float(square.max()) <= _SERIES_LIMIT:  # the usual: errors near rounding
        np.multiply(square, _C1, out=square)
        np.add(square, _C0, out=square)
        np.multiply(orientation, square, out=orientation)
    else:
        np.divide(orientation, 2.0 * np.sqrt(2.0), out=orientation)
        np.clip(orientation, 0.0, 1.0, out=orientation)
        np.arcsin(orientation, out=orientation)
        np.multiply(orientation, 2.0, out=orientation)
    return position, orientation


# Configurations per block: big enough to keep numpy's loops long, small enough that the
# arrays of one block (a few (4, 3, BLOCK) stacks of poses) stay within a few MB.
BLOCK = 8192


def check(
    chain,
    model,
    samples: int = DEFAULT_SAMPLES,
    seed: int = 0,
    tolerance: float = DEFAULT_TOLERANCE,
    tolerance_orientation: float | None = None,
) -> Report:
    """Compare both forward kinematics at the zero pose and ``samples`` random configurations."""
    return check_each([chain], model, samples, seed, tolerance, tolerance_orientation)[0]


def check_each(
    chains,
    model,
    samples: int = DEFAULT_SAMPLES,
    seed: int = 0,
    tolerance: float = DEFAULT_TOLERANCE,
    tolerance_orientation: float | None = None,
) -> list[Report]:
    """``[check(chain, model, ...) for chain in chains]`` in one pass: the configurations are
    drawn (from the first chain's ranges), the DH model's poses computed, once.

    The idealisation's distance (the table against the URDF as written) is measured this way
    beside the verification (against the idealised chain): same joints, same limits, so the
    same configurations ``check`` would draw for each (a chain whose ranges differ is checked
    on its own).
    """
    chains = list(chains)
    first = sample_ranges(chains[0])
    if not all(np.array_equal(sample_ranges(c), first) for c in chains[1:]):
        return [check(c, model, samples, seed, tolerance, tolerance_orientation) for c in chains]
    bounds = _sampling(chains[0], samples, seed)
    dh_plan = kinematics.dh_plan(model)
    plans = [kinematics.chain_plan(c) for c in chains]
    # |q| of the turning joints <= this (a margin for the rounding of lo + span · u), where
    # the joints are the variables; else the values are looked at
    turning = [i for i, j in enumerate(chains[0].joints) if j.type != "prismatic"]
    bound = None
    if _plain(chains[0]):
        bound = float(np.abs(bounds[turning]).max()) * (1 + 1e-12) if turning else 0.0
    total = samples + 1
    work = kinematics.Work(pooled=total > BLOCK)  # many blocks: buffers on huge pages
    worst = np.zeros((len(chains), 2))  # errors are >= 0 (or NaN, which np.maximum keeps)
    sums = np.zeros((len(chains), 2))
    for _, q in _draws(bounds, samples, seed, work):  # block by block, never all at once
        found = _errors(chains, model, q, dh_plan, plans, work, bound)
        for k, (position, orientation) in enumerate(found):  # in block order: the same sums
            worst[k] = np.maximum(worst[k], (float(position.max()), float(orientation.max())))
            sums[k] += position.sum(), orientation.sum()
    reports = []
    for k in range(len(chains)):
        reports.append(
            Report(
                samples=samples,
                seed=seed,
                max_position=float(worst[k, 0]),
                mean_position=float(sums[k, 0] / total),
                max_orientation=float(worst[k, 1]),
                mean_orientation=float(sums[k, 1] / total),
                tolerance_position=tolerance,
                tolerance_orientation=tolerance if tolerance_orientation is None else tolerance_orientation,
            )
        )
    return reports


class Checked(Protocol):
    """A verification's outcome: ``Report`` here, ``dynamics.DynamicsReport``."""

    @property
    def passed(self) -> bool: ...

    @property
    def failure(self) -> str: ...

    @property
    def remedy(self) -> str: ...


# Consecutive axes closer than this (rad) but not parallel put the common normal far away:
# the usual cause of a failed verification (the solver's rounding grows with that distance).
NEARLY_PARALLEL = 1e-3


def nearly_parallel(chain) -> tuple[str, str, float] | None:
    """The consecutive moving joints whose axes are closest to parallel without being so:
    (first, second, angle in rad) at the zero pose, or None when no pair is within NEARLY_PARALLEL."""
    if chain is None or len(chain.joints) < 2:
        return None
    frames = kinematics.chain_frames(chain, np.zeros(len(chain.joints)))
    axes = [f[:3, :3] @ j.axis for f, j in zip(frames[:-1], chain.joints, strict=True)]
    best = None
    for i in range(len(axes) - 1):
        cross = float(tf.norm(tf.cross(axes[i], axes[i + 1])))
        angle = math.atan2(cross, abs(float(np.dot(axes[i], axes[i + 1]))))
        if 0.0 < angle < NEARLY_PARALLEL and (best is None or angle < best[2]):
            best = (chain.joints[i].name, chain.joints[i + 1].name, angle)
    return best


def require(report: Checked, label: str = "", chain=None) -> None:
    """Raise VerificationError (exit 3) when a report (kinematics or dynamics) is above its
    tolerance.

    The message gives each error beside its tolerance in the same unit, the nearly parallel
    joint pair (``chain`` given) that usually causes it, and the options that go on.
    """
    if report.passed:
        return
    where = f"{label}: " if label else ""
    pair = nearly_parallel(chain)
    cause = (
        f"; joints '{pair[0]}' and '{pair[1]}' are nearly parallel ({pair[2] * 1e3:.3g} mrad apart), "
        f"which puts their common normal far away"
        if pair
        else ""
    )
    raise VerificationError(f"{where}{report.failure}{cause}; nothing written ({report.remedy})")


def _suggest(report: Report) -> str:
    """A tolerance (m and rad) just above both errors: 1, 2 or 5 times a power of ten."""
    worst = max(report.max_position, report.max_orientation)
    if not math.isfinite(worst) or worst <= 0:
        return "TOL"
    exponent = math.floor(math.log10(worst))
    for step in (1, 2, 5, 10):
        value = step * 10.0**exponent
        if value >= worst:
            return f"{value:.0e}".replace("e-0", "e-").replace("e+0", "e")
    return f"{worst:.1e}"

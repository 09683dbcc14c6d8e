"""Rounded angles recognised by the digits they are written with: π/2 written 1.5708 is π/2.

An angle of a joint's <origin rpy> is a rounded multiple of π/2 (not 0) when that multiple lies
within ``MARGIN`` units of the last digit the value is written with, and the value has at least
``MIN_DIGITS`` significant digits: ``1.5708``, ``1.570796325``, ``1.57079632679``, ``3.14159`` and
``1.57`` are π/2 and π at the precision written; ``1.570574628716651`` and
``-1.548008713043976e-05``, written to 16 digits, are deliberate (a calibration) and kept, as is
every value that is not near a right angle. Such an angle is replaced by the exact multiple (cos
and sin exactly 0 or ±1): axes meant perpendicular or parallel become so, and the DH table loses
the kilometre-long common normals that a miss of 1e-6 rad makes. ``--exact`` (``exact=True`` in
the API) keeps the file as written.

The digits come from the URDF text as parsed (``urdfcheck.written``): a xacro expression such as
``${pi/2}`` is written out in full precision by the expansion and is exact anyway. Values within
``NOISE`` of a multiple of π/2 (or of 0) are float noise of such arithmetic: made exact without a
notice; values within ``FLOOR`` of a right angle are one whatever their digits (no calibration
resolves 1e-9 rad). A URDF object built without text (no written digits) has only that noise cleaned.

The margin comes from measurement (docs/solver.md, "Rounded angles"): over the rpy values of the
descriptions rtb-data and pybullet_data ship that lie near a right angle, rounding leaves up to
half a unit, cutting (1.57079, 3.141592) up to one, and π/2 computed from a cut π
(1.570796325 = 3.14159265 / 2) 1.79; the next value is 4.63 units away (minitaur's 1.57075).
``MARGIN`` = 2 lies in that gap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from decimal import Decimal, InvalidOperation

import numpy as np

from baxter_dh_cli.model import transforms as tf

MARGIN = 2.0  # units of the last written digit: the ideal value this close is what was meant
MIN_DIGITS = 3  # significant digits: 1, 2, 3 or 1.6 are angles someone chose, 1.57 is pi/2 rounded
# rad: closer than this to a multiple of pi/2 (or 0) is float noise (cos(pi/2) = 6e-17, a xacro
# expression's last bit): made exact, and no move this small is worth a notice.
NOISE = 1e-12
# rad: closer than this to a right angle is taken as one whatever the digits. No measurement
# resolves an angle to 1e-9 rad (trackers: 1e-5 .. 1e-6; the calibrations UR writes: 1e-6 ..
# 2e-4), and an exact table of axes that close to parallel needs d of r / 1e-9 m, beyond the
# 1e6 m a description may hold. ur_description writes pi/2 as 1.570796326589793 (2.05e-10 off).
FLOOR = 1e-9
_QUARTER = math.pi / 2
# (cos, sin) of k * pi/2, exactly.
_EXACT_TRIG = ((1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0))


def digits(text: str) -> tuple[int, float] | None:
    """(significant digits, unit of the last digit) of a number as written, or None if not a
    decimal: ``"1.5708"`` -> (5, 1e-4), ``"-1.5e-05"`` -> (2, 1e-6), ``"0"`` -> (0, 1)."""
    try:
        sign, mantissa, exponent = Decimal(text.strip()).as_tuple()
    except (InvalidOperation, ValueError):
        return None
    if not isinstance(exponent, int):  # NaN or infinity (refused by the URDF check anyway)
        return None
    significant = len(mantissa)
    for digit in mantissa:  # leading zeros are not significant ("0.0012" has 2)
        if digit != 0:
            break
        significant -= 1
    return significant, 10.0**exponent


def quarter_turns(text: str, value: float | None = None) -> int | None:
    """k where the number written ``text`` is k·π/2 at the precision written (or float noise
    of it), else None. ``value`` is the float read from it (default: float(text))."""
    value = float(text) if value is None else value
    k = round(value / _QUARTER)
    miss = abs(value - k * _QUARTER)
    if miss <= NOISE or (k != 0 and miss <= FLOOR):
        return k
    if k == 0:  # a small angle written with a significant digit is never 0 at its precision
        return None
    found = digits(text)
    if found is None:
        return None
    significant, unit = found
    if significant >= MIN_DIGITS and miss <= MARGIN * unit:
        return k
    return None


def _rotation(angles: list[float], turns: list[int | None]) -> np.ndarray:
    """URDF rpy, Rz(yaw) Ry(pitch) Rx(roll), with cos and sin exact where an angle is k·π/2."""
    (cr, sr), (cp, sp), (cy, sy) = (
        _EXACT_TRIG[k % 4] if k is not None else (math.cos(a), math.sin(a))
        for a, k in zip(angles, turns, strict=True)
    )
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return rz @ ry @ rx


@dataclass
class Rounding:
    """Collects what was idealised while a chain is extracted (``chain.extract(ideal=...)``).

    ``written``: joint -> its <origin rpy> as written (``urdfcheck.written``); a joint missing
    from it (a URDF built without text) has only float noise cleaned.
    """

    written: dict[str, str | None] | None = None
    angles: dict[str, float] = field(default_factory=dict)  # joint -> rotation moved (rad)
    axes: dict[str, float] = field(default_factory=dict)  # joint -> axis turned (rad)
    values: dict[str, tuple[str, ...]] = field(default_factory=dict)  # joint -> the values idealised

    @property
    def changed(self) -> bool:
        return bool(self.angles or self.axes)

    @property
    def total(self) -> float:
        """Sum of every angle moved (rad): bounds the orientation change of the chain."""
        return sum(self.angles.values()) + sum(self.axes.values())

    def origin(self, joint) -> np.ndarray:
        """The joint's <origin> with its rounded rpy angles made exact."""
        from baxter_dh_cli.model.chain import urdf_origin

        t = urdf_origin(joint)
        written = "" if self.written is None else self.written.get(joint.name, "")
        if written is None:  # no rpy attribute: exactly 0 0 0
            return t
        if written == "":  # no text known: float noise only
            r = snap_rotation(t[:3, :3])
            if r is None:
                return t
            chosen: tuple[str, ...] = ()
        else:
            texts = written.split()
            angles = [float(v) for v in texts]
            turns = [quarter_turns(s, v) for s, v in zip(texts, angles, strict=True)]
            if all(k is None for k in turns):
                return t
            r = _rotation(angles, turns)
            chosen = tuple(
                s for s, k, v in zip(texts, turns, angles, strict=True) if k is not None and v != k * _QUARTER
            )
        moved = float(tf.rotation_angle(t, _as4(r)))
        if moved > NOISE:
            self.angles[joint.name] = max(self.angles.get(joint.name, 0.0), moved)
            self.values[joint.name] = chosen
        t = t.copy()
        t[:3, :3] = r
        return t

    def axis(self, joint, axis: np.ndarray) -> np.ndarray:
        """The joint's unit axis with components of float noise set to 0 (a written component is
        never 0 at its precision: only a value below NOISE, such as cos(pi/2), is cleaned)."""
        small = (np.abs(axis) <= NOISE) & (axis != 0)
        if not small.any() or small.all():
            return axis
        snapped = np.where(small, 0.0, axis)
        return snapped / tf.norm(snapped)


def _as4(r: np.ndarray) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = r
    return t


# snap_rotation's answers by (rotation, tol): a pure function, met again and again (the same
# rpy on many links, both arms, every chain of a file and every file of a batch).
_SNAPPED: dict[tuple[bytes, float], np.ndarray | None] = {}
_SNAPPED_KEPT = 4096


def snap_rotation(r: np.ndarray, tol: float = NOISE) -> np.ndarray | None:
    """The nearest rotation whose entries within ``tol`` of 0 are exactly 0, or None (nothing to do).

    Alternating projections (zero the pattern, nearest rotation by SVD) converge in a few steps;
    a pattern that no rotation near r has is left alone.
    """
    r = np.asarray(r, dtype=float)
    key = (r.tobytes(), tol)
    if key in _SNAPPED:
        found = _SNAPPED[key]
        return None if found is None else found.copy()
    out = _snap_rotation(r, tol)
    if len(_SNAPPED) >= _SNAPPED_KEPT:
        _SNAPPED.clear()
    _SNAPPED[key] = None if out is None else out.copy()
    return out


def _snap_rotation(r: np.ndarray, tol: float) -> np.ndarray | None:
    small = (np.abs(r) <= tol) & (r != 0)
    if not small.any():
        return None
    pattern = np.abs(r) <= tol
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
    if float(tf.rotation_angle(_as4(r), _as4(out))) > 3 * tol:
        return None
    return out


def extent(chain) -> float:
    """The chain's size (m): its joint offsets and tail, plus each prismatic joint's travel."""
    from baxter_dh_cli.model.verify import sample_ranges

    size = sum(float(tf.norm(j.origin[:3, 3])) for j in chain.joints)
    size += float(tf.norm(chain.tail[:3, 3]))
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
    """One line: the joints and the values written, by how much, the table's distance from the URDF."""
    if not rounding.angles:
        return []
    far = (
        f"the table is {distance.max_position_mm:.3g} mm, {distance.max_orientation_mrad:.3g} mrad "
        f"from the URDF as written; --exact keeps it"
    )
    shown = ", ".join(rounding.angles)
    values = list(dict.fromkeys(v for name in rounding.angles for v in rounding.values.get(name, ())))
    if values:
        shown += f" (written {', '.join(values)})"
    most = max(rounding.angles.values())
    return [
        f"rounded angles idealised: {shown} are right angles at the precision written, missed "
        f"by up to {most:.2g} rad; {far}"
    ]

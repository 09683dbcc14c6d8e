"""The DH solver: joint axes as lines in space -> DH rows, base and tool.

At the zero pose every moving joint's axis is a line L_i (its URDF origin and axis; for a
prismatic joint the line through its origin along its axis). The common normal of consecutive
lines gives x_i; standard DH puts frame i on L_{i+1}, modified DH on L_i. Frame 0 sits at
joint 1's URDF frame; the last frame is placed as close to the tip link's frame as DH allows.
Each row is then read off the transform between consecutive frames, so
``base · A1(q1) ··· An(qn) · tool`` is the URDF's forward kinematics, with the URDF's joint
order, sign (z_i runs along the URDF axis) and zero (differences in ``offset``).
docs/solver.md explains the choices and the exactness measured by the tests.

Tolerances (they choose conventions, never drop geometry):
- the common normal of two lines is computed in exact rational arithmetic from the
  floating-point axis lines (feet, B - A and u × v, each rounded once), so nearly
  intersecting axes keep a direction perpendicular to both and nearly parallel axes keep
  their (long) d exactly;
- two axes are parallel when |sin(angle)| <= PARALLEL_TOL. Up to NEAR_PARALLEL_TOL they are
  also treated as parallel where that costs less: the exact common normal may lie
  |offset| / sin away, and d of that length rounds by ROUNDING per metre, while treating the
  axes as parallel drops the angle over its lever (the chain's reach). The solver takes the
  smaller of the two errors; no other choice drops anything;
- a parallel normal goes through the current origin (d = 0 on the row), or, where that origin
  lies out on a far normal, level with the next joint;
- non-parallel axes closer than INTERSECT_TOL take x = z_{i-1} × z_i (the distance, if any,
  stays in a with its sign);
- parallel axes closer than COINCIDENT_TOL are coincident: x keeps the previous direction and
  the frame its origin (a = d = 0, no offset);
- standard DH puts z_n on the tip's z line (the tool is then Rz·Tz) unless that line meets
  the last axis's normal farther than the chain's reach from the tip (nearly parallel); then
  z_n runs along the last axis, the origin sits at the tip and the tool carries the small
  rotation exactly.

Changes after the first version, found by tests/test_solver.py and tests/test_properties.py:
- x of a common normal was the float difference of its feet, which loses digits where axes
  nearly meet (rpy written 1.5708: up to 2e-10 rad in the modified model); now exact.
- A tip z a hair off the last axis put frame n on a common normal |offset| / angle away (a
  wrist 2.65e-6 rad off gave a 1e5 m tool and 1e-11 m error); now the tool carries the angle.
- PARALLEL_TOL was 1e-9 for every pair; nearly parallel pairs now choose the cheaper of exact
  and parallel treatment (worst case 3e-8 -> 5e-9 m), and parallel normals out on a far
  normal come back along the axis (an error of 1e-5 m before).
- Rows were read off with d and a projected on the ideal DH axes; they are now decomposed along
  the frames' actual axes, so an angle dropped before a long d cancels on the way back (an
  error of 2e-5 m in the modified model before).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from baxter_dh_cli.errors import DHError
from baxter_dh_cli.model import kinematics
from baxter_dh_cli.model import transforms as tf
from baxter_dh_cli.model.chain import Chain, Mimic

CONVENTIONS = ("standard", "modified")
# Frame placement: "conventional" (frame 0 on the base link where axis 1 is its z axis, each x_i
# chosen so the joint offset is 0 where it can be: the manufacturers' tables) or "joint" (frame 0
# at joint 1's URDF frame, a >= 0 and alpha in [0, pi]: the tool's tables before 0.x).
PLACEMENTS = ("conventional", "joint")
# Axis 1 is the base link's z axis when it is this close to it (|sin| of the angle; metres).
BASE_AXIS_TOL = 1e-12
PARALLEL_TOL = 1e-12  # |sin| of the angle at or below which two axes are parallel
NEAR_PARALLEL_TOL = 1e-6  # up to this |sin|, axes are treated as parallel where that costs less
INTERSECT_TOL = 1e-9  # m: non-parallel axes this close meet (x = z_{i-1} × z_i)
COINCIDENT_TOL = 1e-12  # m: parallel axes this close are one line
# Rounding of a DH length, per metre, as the forward kinematics feels it (about one ulp, as measured).
ROUNDING = 2.5e-16
# Values this close to 0 (m, rad) or to a multiple of pi/2 (rad) are rounding noise of the
# frame arithmetic; snapping them changes the forward kinematics by less than 1e-14.
SNAP = 1e-14


@dataclass(frozen=True, slots=True)
class DHRow:
    """One link: theta, d, a, alpha (m, rad); the joint's variable adds to theta or d with offset."""

    joint: str
    type: str  # "revolute" (theta = q + offset) | "prismatic" (d = q + offset)
    theta: float
    d: float
    a: float
    alpha: float
    offset: float
    qlim: tuple[float, float] | None
    mimic: Mimic | None = None


@dataclass(frozen=True, slots=True)
class DHModel:
    """A DH model: FK = base · A1(q1) ··· An(qn) · tool."""

    robot: str
    convention: str
    base_link: str
    tip_link: str
    rows: tuple[DHRow, ...]
    base: np.ndarray
    tool: np.ndarray
    variables: tuple[str, ...]  # independent joints (rows without a chain master)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(r.joint for r in self.rows)


def solve(
    chain: Chain,
    convention: str = "standard",
    placement: str = "conventional",
    near: DHModel | None = None,
) -> DHModel:
    """Solve the DH table of a chain in the standard (Denavit-Hartenberg) or modified (Craig) form.

    ``placement``: "conventional" (the default: a manufacturer's frames, docs/solver.md) or
    "joint" (frame 0 at joint 1's URDF frame, a >= 0: the tables of earlier versions).
    ``near``: a table of the same chain whose frame directions the conventional placement keeps
    (the x axes whose thetas lie nearest to its thetas, not the smallest offsets): a calibrated
    chain's table then reads as its nominal table plus small corrections.
    """
    if convention not in CONVENTIONS:
        raise DHError(f"unknown convention '{convention}'; use one of {', '.join(CONVENTIONS)}")
    if placement not in PLACEMENTS:
        raise DHError(f"unknown placement '{placement}'; use one of {', '.join(PLACEMENTS)}")
    n = len(chain.joints)
    frames = kinematics.chain_frames(chain, np.zeros(n))
    if not all(np.isfinite(f).all() for f in frames):
        raise DHError(
            f"chain '{chain.base_link}' -> '{chain.tip_link}': joint origins too large to compute with"
        )
    points = [f[:3, 3].copy() for f in frames[:-1]]
    axes = [_unit(f[:3, :3] @ j.axis) for f, j in zip(frames[:-1], chain.joints, strict=True)]
    tip = frames[-1]

    x0 = _perpendicular(frames[0][:3, 0], axes[0], fallbacks=(frames[0][:3, 1], frames[0][:3, 2]))
    frame0 = _frame(points[0], axes[0], x0)

    # Common normals of consecutive axes: foot A on L_k, foot B on L_{k+1}, direction x_k.
    normals = []
    ref, x_prev = points[0], x0
    reach = _reach(points, tip)
    for k in range(n - 1):
        a_k, b_k, x_k = _common_normal(points[k], axes[k], points[k + 1], axes[k + 1], ref, x_prev, reach)
        normals.append((a_k, b_k, x_k))
        ref, x_prev = b_k, x_k

    if convention == "standard":
        inner = [_frame(b, axes[k + 1], x) for k, (_, b, x) in enumerate(normals)]
        last_origin = normals[-1][1] if normals else points[0]

        def last_for(target):
            return _last_standard(points[-1], axes[-1], last_origin, x_prev, target, reach)

        extract = _extract_standard
    else:
        inner = [_frame(a, axes[k], x) for k, (a, _, x) in enumerate(normals)]

        def last_for(target):
            return _last_modified(points[-1], axes[-1], x_prev, target)

        extract = _extract_modified
    if placement == "conventional":
        lines = [(points[0], axes[0]), (points[-1], axes[-1])]
        ref = None if near is None else [r.offset if r.type == "revolute" else r.theta for r in near.rows]
        dh_frames = _conventional_frames(chain, frames, [frame0, *inner], last_for, lines, extract, ref)
    else:
        dh_frames = [frame0, *inner, last_for(tip)]

    rows = []
    for i, joint in enumerate(chain.joints):
        theta, d, a, alpha = extract(tf.inverse(dh_frames[i]) @ dh_frames[i + 1])
        theta, alpha = _snap_angle(theta), _snap_angle(alpha)
        d, a = _snap(d), _snap(a)
        if joint.type == "revolute":
            rows.append(DHRow(joint.name, "revolute", 0.0, d, a, alpha, theta, joint.qlim, joint.mimic))
        else:
            rows.append(DHRow(joint.name, "prismatic", theta, 0.0, a, alpha, d, joint.qlim, joint.mimic))
    base = _clean(dh_frames[0])
    tool = _clean(tf.inverse(dh_frames[-1]) @ tip)
    return DHModel(
        chain.robot,
        convention,
        chain.base_link,
        chain.tip_link,
        tuple(rows),
        tf.frozen(base),
        tf.frozen(tool),
        chain.variables,
    )


# --- conventional placement -----------------------------------------------------------

_FLIP = tf.rotz(math.pi)  # x, y -> -x, -y: the other direction of a frame's x on the same z


def _conventional_frames(chain: Chain, frames, head, last_for, lines, extract, ref=None) -> list[np.ndarray]:
    """Frames 0 .. n of a manufacturer's table (docs/solver.md, "The last frame").

    Frame n is one of the links rigidly attached to the last joint's child where DH can put it
    there (the tool to it is the identity) at no more offset than a free frame n; of those the
    deepest (the flange over the wrist, tool0 over the flange; then by name). Otherwise frame n
    is free: x_n along x_{n-1} (no offset on row n), on the last axis level with the deepest of
    those links, and the tool carries the rest. The choice looks only at those links, never at
    which of them is the tip, so every tip on the last joint gives the same rows.
    """
    child = frames[-2]  # the last joint's frame at q = 0: its child link's frame
    attached = chain.tip_frames or ((chain.tip_link, 0, np.asarray(chain.tail)),)
    poses = [(name, depth, child @ pose) for name, depth, pose in attached]
    bases = chain.base_frames or ((chain.base_link, 0, np.eye(4)),)
    deepest = min(poses, key=lambda p: (-p[1], p[0]))[2]
    (p1, u1), axis_n = lines[0], lines[-1]
    options = _frame0_options(head, p1, u1, bases)
    inner = [[_theta(extract, o[i], o[i + 1]) for i in range(len(o) - 1)] for o in options]
    free, least = _conventional(options, None, deepest[:3, 3], extract, axis_n, inner, ref)
    # The deepest link (then the first by name) where a frame n sits at no more offset: looked
    # at in that order, so the first that qualifies is the one, and the rest are never solved.
    for _, _, pose in sorted(poses, key=lambda p: (-p[1], p[0])):
        last = last_for(pose)
        rel = tf.inverse(last) @ pose
        if not _near_identity(rel):
            last = last @ _FLIP
            if not _near_identity(tf.inverse(last) @ pose):
                continue  # no DH frame n sits on this link
        placed, cost = _conventional(options, last, None, extract, inner=inner, ref=ref)
        if cost <= least + 1e-12:
            return placed
    return free


_EYE4 = np.eye(4)
_ALLCLOSE_IDENTITY = 1e-9 + 1e-5 * _EYE4  # np.allclose(m, I, atol=1e-9)'s bound, entry by entry


def _near_identity(m: np.ndarray) -> bool:
    """``np.allclose(m, np.eye(4), atol=1e-9)`` (rtol 1e-5 on the diagonal), without its overhead."""
    return bool((np.abs(m - _EYE4) <= _ALLCLOSE_IDENTITY).all())


def _frame0_options(head: list[np.ndarray], p1, u1, bases) -> list[list[np.ndarray]]:
    """Frames 0 .. n-1 with each frame 0 the conventional placement may take, preferred first.

    Frame 0 moves onto the base link, or another link rigidly attached to it, wherever axis 1
    is that link's z axis (d1 is then the height, base the link's pose); on the base link also
    with joint 1's x kept (base Rz), for a URDF whose joint 1 origin has a yaw. Last, frame 0
    at joint 1's URDF frame (the joint placement's).
    """
    options = []
    for name, _, pose in bases:
        on = _base_frame0(p1, u1, pose)
        if on is None:
            continue
        options.append([on, *head[1:]])
        if name == bases[0][0]:  # the base link itself
            turned = head[0].copy()
            turned[:3, 3] = on[:3, 3]
            options.append([turned, *head[1:]])
    options.append(head)
    return options


def _conventional(
    options, last, level, extract, axis_n=None, inner=None, ref=None
) -> tuple[list[np.ndarray], float]:
    """Frames 0 .. n with the least offsets, and that sum, for frames 0 .. n-1 as ``options``
    (``_frame0_options``) and frame n ``last`` (None: free, level with ``level``).

    Each inner frame's x takes the direction along its common normal (or z × z) that makes the
    joint offsets smallest, a and alpha taking the sign. Flipping x_k adds pi to the offsets of
    rows k and k+1 only, so the smallest sum of |offset| is found exactly by a two-state walk
    along the chain (no search). Of equal sums the first option is taken. ``inner``: per option,
    the thetas of rows 1 .. n-1 (they do not depend on frame n). ``ref``: the thetas to stay
    near (``solve``'s ``near``), in place of 0.
    """
    inner = inner or [None] * len(options)
    results = [
        _least_offsets(option, last, level, extract, axis_n, rows, ref)
        for option, rows in zip(options, inner, strict=True)
    ]
    least = min(cost for _, cost in results)
    return next((flipped, cost) for flipped, cost in results if cost <= least + 1e-12)  # the first of equals


def _base_frame0(p1, u1, pose) -> np.ndarray | None:
    """A link's frame (``pose`` in the base link), made exact on axis 1, where axis 1 is (very
    nearly) its z axis."""
    z, o = pose[:3, 2], pose[:3, 3]
    if np.dot(u1, z) <= 0 or tf.norm(tf.cross(u1, z)) > BASE_AXIS_TOL:
        return None
    off = (o - p1) - np.dot(o - p1, u1) * u1  # from axis 1 to the link's origin
    if tf.norm(off) > BASE_AXIS_TOL * max(1.0, float(tf.norm(p1)), float(tf.norm(o))):
        return None
    return _frame(o - off, u1, pose[:3, 0])


def _theta(extract, a: np.ndarray, b: np.ndarray) -> float:
    """theta of the row from frame a to frame b (it depends on their rotations only)."""
    m = np.eye(4)
    m[:3, :3] = a[:3, :3].T @ b[:3, :3]
    return extract(m)[0]


def _least_offsets(
    frames: list[np.ndarray], last, level, extract, axis_n=None, inner=None, ref=None
) -> tuple[list[np.ndarray], float]:
    """Frames 0 .. n-1 (inner ones flipped, x -> -x) and frame n that minimise the sum of |theta|
    over the rows; ties keep x.

    ``last``: frame n, kept; None: frame n is free, with x along the final x_{n-1} (row n has no
    offset), on the last axis ``axis_n`` (point, direction) level with the point ``level``.
    ``inner``: the thetas of rows 1 .. n-1, where the caller has them.
    """
    n = len(frames)
    if inner is None:
        inner = [_theta(extract, frames[i], frames[i + 1]) for i in range(n - 1)]
    theta = [*inner, _theta(extract, frames[-1], last)] if last is not None else list(inner)

    def cost(i: int, changed: bool) -> float:
        if i >= len(theta):
            return 0.0  # row n with a free frame n: no offset
        t = theta[i] + (math.pi if changed else 0.0) - (ref[i] if ref is not None else 0.0)
        return abs(math.remainder(t, 2 * math.pi))

    # state = whether frame k is flipped; frame 0 keeps its x, and so does a kept frame n.
    best = {False: (0.0, [False])}
    for k in range(1, n):
        step = {}
        for flip in (False, True):
            options = [
                (c + cost(k - 1, prev != flip) + (1e-13 if flip else 0.0), path + [flip])
                for prev, (c, path) in best.items()
            ]
            step[flip] = min(options, key=lambda o: o[0])
        best = step
    total, path = min(
        ((c + cost(n - 1, prev), p) for prev, (c, p) in best.items()),
        key=lambda o: o[0],
    )
    placed = [f @ _FLIP if flip else f for f, flip in zip(frames, path, strict=True)]
    if last is not None:
        return [*placed, last], total
    o, z = axis_n
    return [*placed, _frame(o + np.dot(level - o, z) * z, z, placed[-1][:3, 0])], total


# --- geometry -------------------------------------------------------------------------


def _unit(v: np.ndarray) -> np.ndarray:
    return v / tf.norm(v)


def _perpendicular(x: np.ndarray, z: np.ndarray, fallbacks=()) -> np.ndarray:
    """x made perpendicular to unit z; the first fallback that is not parallel to z if x is."""
    for candidate in (x, *fallbacks):
        p = candidate - np.dot(candidate, z) * z
        norm = tf.norm(p)
        if norm > 1e-6:
            return p / norm
    raise DHError("internal: no direction perpendicular to the axis")  # unreachable for a frame


def _frame(origin: np.ndarray, z: np.ndarray, x: np.ndarray) -> np.ndarray:
    """A right-handed frame from its origin, z and (nearly perpendicular) x."""
    z = _unit(z)
    x = _unit(x - np.dot(x, z) * z)
    f = np.eye(4)
    f[:3, 0], f[:3, 1], f[:3, 2], f[:3, 3] = x, tf.cross(z, x), z, origin
    return f


def _feet(p, u, q, v) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Common normal of lines p + t u and q + r v, exact for the given floats.

    Returns the feet A, B and the vectors B - A and u × v, each computed exactly and rounded
    once. The 2x2 system is ill-conditioned for nearly parallel lines, and B - A of nearly
    intersecting lines is a difference of close numbers; exact arithmetic keeps the feet on
    the lines and the normal's direction perpendicular to both to the last bit.

    Exact in integers: every float is an integer over a power of two, so all twelve are
    integers over one common power of two ``D``, and each result is an integer quotient,
    which Python rounds correctly (the same values as rational arithmetic, ~10x faster).
    """
    ratios = [float(c).as_integer_ratio() for vec in (p, u, q, v) for c in vec]
    D = max(den for _, den in ratios)
    P, U, Q, V = ([num * (D // den) for num, den in ratios[i : i + 3]] for i in range(0, 12, 3))
    W = [pi - qi for pi, qi in zip(P, Q, strict=True)]
    dot = lambda s, t: s[0] * t[0] + s[1] * t[1] + s[2] * t[2]  # noqa: E731
    a, b, c, d, e = dot(U, U), dot(U, V), dot(V, V), dot(U, W), dot(V, W)  # each over D²
    den = a * c - b * b  # over D⁴, as are the numerators of t and r: they are plain ratios
    t, r = b * e - c * d, a * e - b * d  # t = t / den, r = r / den
    A = [pi * den + t * ui for pi, ui in zip(P, U, strict=True)]  # each over D·den
    B = [qi * den + r * vi for qi, vi in zip(Q, V, strict=True)]
    N = [U[1] * V[2] - U[2] * V[1], U[2] * V[0] - U[0] * V[2], U[0] * V[1] - U[1] * V[0]]  # over D²
    scale, D2 = D * den, D * D
    return (
        np.array([x / scale for x in A]),
        np.array([y / scale for y in B]),
        np.array([(y - x) / scale for x, y in zip(A, B, strict=True)]),
        np.array([n / D2 for n in N]),
    )


def _reach(points, tip) -> float:
    """Length of the chain at the zero pose (joint origins, then the tip), at least 1 m.

    It bounds how far a dropped angle at one axis moves the tip, to weigh that against the
    rounding of a far common normal, and how far from the tip frame n may be put.
    """
    path = [*points, tip[:3, 3]]
    return max(1.0, sum(float(tf.norm(q - p)) for p, q in zip(path, path[1:], strict=False)))


def _normal_direction(w, n, dist):
    """x of a common normal: along B - A, or along u × v where the lines (nearly) meet."""
    return w / dist if dist > INTERSECT_TOL else n / tf.norm(n)


def _common_normal(p, u, q, v, ref, x_prev, reach=1.0):
    """(A on L1, B on L2, x) for lines L1 = (p, u), L2 = (q, v); ref is L1's current origin."""
    s = tf.norm(tf.cross(u, v))
    # Where a parallel normal would go: through ref (d = 0 on the row), unless ref lies out
    # on a far normal, beyond the chain's reach of L2's joint: then level with that joint, so
    # the long way back runs along the exact axis and a dropped angle has a short lever.
    back = q - ref
    start = ref if tf.norm(back) <= reach else ref + np.dot(back, u) * u
    if s > PARALLEL_TOL:
        foot_a, foot_b, w, n = _feet(p, u, q, v)
        # Nearly parallel lines can meet their common normal very far away; the rows then
        # carry d of that size, whose rounding (ROUNDING per metre) may cost more than
        # treating the lines as parallel, which drops the angle s over its lever.
        far = max(tf.norm(foot_a - ref), tf.norm(foot_b - q))
        dropped = s * (reach + tf.norm(q - start)) + ROUNDING * tf.norm(start - ref)
        if s > NEAR_PARALLEL_TOL or far * ROUNDING <= dropped:
            return foot_a, foot_b, _normal_direction(w, n, tf.norm(w))
    # Parallel: the normal through start.
    w = (q - start) - np.dot(q - start, v) * v
    dist = tf.norm(w)
    x = w / dist if dist > COINCIDENT_TOL else _perpendicular(x_prev, v, fallbacks=(tf.cross(v, x_prev),))
    return start, start + w, x


def _last_standard(p, u, origin_prev, x_prev, tip, reach=1.0):
    """Frame n of standard DH: its z on the tip's z line where DH allows, x ⟂ the last axis."""
    P, X, Z = tip[:3, 3], tip[:3, 0], tip[:3, 2]
    if tf.norm(tf.cross(u, Z)) > PARALLEL_TOL:
        foot_a, foot_b, w, n = _feet(p, u, P, Z)
        # The tip's z line, unless it meets the last axis's normal farther than the chain's
        # reach from the tip (nearly parallel): then d and the tool would be that long.
        if tf.norm(foot_b - P) <= reach:
            dist = tf.norm(w)
            x = _normal_direction(w, n, dist)
            if dist <= INTERSECT_TOL and np.dot(x, X) < 0:
                x = -x  # intersecting: of the two normals, the one along the tip's x
            return _frame(foot_b, Z, x)
    # Tip z (nearly) parallel to the last axis: z_n along the axis (with the tip z's sign),
    # the tool carries the small angle exactly.
    z = u if np.dot(u, Z) > 0 else -u
    w = (P - origin_prev) - np.dot(P - origin_prev, u) * u
    dist = tf.norm(w)
    if dist > INTERSECT_TOL:
        return _frame(P, z, w / dist)  # origin at the tip, x along the normal from the axis
    # Tip on the axis: x along the tip's x; the off-axis residual (<= INTERSECT_TOL) stays
    # in the tool, so frame n sits on a normal of the axis exactly.
    x = _perpendicular(X, u, fallbacks=(tip[:3, 1], x_prev))
    return _frame(P - w + np.dot(w, x) * x, z, x)


def _last_modified(p, u, x_prev, tip):
    """Frame n of modified DH: on the last axis, level with the tip, x along the tip's x."""
    P, X, Y = tip[:3, 3], tip[:3, 0], tip[:3, 1]
    origin = p + np.dot(P - p, u) * u
    x = _perpendicular(X, u, fallbacks=(Y, x_prev))
    return _frame(origin, u, x)


def _along(p: np.ndarray, e: int, w: np.ndarray) -> tuple[float, float]:
    """(coefficient of axis e, coefficient of unit w) of p = k_e e + k_w w, least squares.

    Rows are read off along the frames' actual axes, not the ideal DH ones: where the frames
    carry a dropped angle (nearly parallel axes treated as parallel) a long d then runs along
    the axis it measures, and the way back along the next d cancels the angle's effect.
    """
    c = float(w[e])
    pw = float(np.dot(p, w))
    den = 1.0 - c * c
    return (float(p[e]) - c * pw) / den, (pw - c * float(p[e])) / den


def _extract_standard(m: np.ndarray) -> tuple[float, float, float, float]:
    """theta, d, a, alpha of m = Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    theta = math.atan2(m[1, 0], m[0, 0])
    alpha = math.atan2(m[2, 1], m[2, 2])
    d, a = _along(m[:3, 3], 2, m[:3, 0])
    return theta, d, a, alpha


def _extract_modified(m: np.ndarray) -> tuple[float, float, float, float]:
    """theta, d, a, alpha of m = Rx(alpha) Tx(a) Rz(theta) Tz(d)."""
    theta = math.atan2(-m[0, 1], m[0, 0])
    alpha = math.atan2(-m[1, 2], m[2, 2])
    a, d = _along(m[:3, 3], 0, m[:3, 2])
    return theta, d, a, alpha


def _snap(value: float) -> float:
    return 0.0 if abs(value) < SNAP else float(value)


def _snap_angle(angle: float) -> float:
    k = round(angle / (math.pi / 2))
    nearest = k * (math.pi / 2)
    if abs(angle - nearest) < SNAP:
        return math.pi if k in (2, -2) else float(nearest)
    return float(angle)


def _clean(t: np.ndarray) -> np.ndarray:
    t = np.array(t, dtype=float)
    t[np.abs(t) < SNAP] = 0.0
    t[3] = (0.0, 0.0, 0.0, 1.0)
    return t

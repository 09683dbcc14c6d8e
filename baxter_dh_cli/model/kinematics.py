"""Vectorised forward kinematics of a URDF chain and of a DH model.

Both take joint values of shape (..., n) and return (..., 4, 4) poses with one array
operation per joint, never a Python loop per configuration.
"""

from __future__ import annotations

import math

import numpy as np

from baxter_dh_cli.model import transforms as tf


def joint_motion(joint, q) -> np.ndarray:
    """The motion of one URDF joint by q: rotation about or translation along its axis."""
    if joint.type == "prismatic":
        return tf.axis_translation(joint.axis, q)
    return tf.axis_rotation(joint.axis, q)


def chain_frames(chain, q) -> list[np.ndarray]:
    """Poses of every moving joint's frame (before its motion) and of the tip, in the base.

    ``q`` holds the values of every chain joint (mimic joints included), shape (..., n).
    """
    q = np.asarray(q, dtype=float)
    pose = np.broadcast_to(np.eye(4), q.shape[:-1] + (4, 4))
    frames = []
    for i, joint in enumerate(chain.joints):
        pose = pose @ joint.origin
        frames.append(pose)
        pose = pose @ joint_motion(joint, q[..., i])
    frames.append(pose @ chain.tail)
    return frames


def link_frames(chain, q, before: list | None = None) -> list[np.ndarray]:
    """Each moving joint's child-link frame at q (after its motion), then the tip, in the base.

    ``before``: ``chain_frames(chain, q)`` where the caller has it already.
    """
    q = np.asarray(q, dtype=float)
    before = chain_frames(chain, q) if before is None else before
    moved = [
        f @ joint_motion(j, q[..., i]) for i, (f, j) in enumerate(zip(before[:-1], chain.joints, strict=True))
    ]
    return [*moved, before[-1]]


def dh_frames(model, q, start: np.ndarray | None = None) -> list[np.ndarray]:
    """DH frames 0..n for row values q (..., n), in the base link (``start`` · base if given)."""
    q = np.asarray(q, dtype=float)
    pose = model.base if start is None else start @ model.base
    frames = [np.broadcast_to(pose, q.shape[:-1] + (4, 4))]
    for a in dh_links(model, q):
        frames.append(frames[-1] @ a)
    return frames


def chain_fk(chain, q) -> np.ndarray:
    """Pose of the tip link in the base link's frame; q of every chain joint."""
    return _product(_chain_steps(chain), q, np.eye(4))


def dh_links(model, q) -> list[np.ndarray]:
    """The link transforms A_i(q_i) of a DH model; q of every row, shape (..., n)."""
    q = np.asarray(q, dtype=float)
    link = tf.dh_standard if model.convention == "standard" else tf.dh_modified
    out = []
    for i, row in enumerate(model.rows):
        qi = q[..., i]
        if row.type == "revolute":
            out.append(link(row.theta + qi + row.offset, row.d, row.a, row.alpha))
        else:
            out.append(link(row.theta, row.d + qi + row.offset, row.a, row.alpha))
    return out


def dh_fk(model, q) -> np.ndarray:
    """base · A1(q1) ··· An(qn) · tool; q of every row (mimic rows included)."""
    return _product(_dh_steps(model), q, model.base)


# --- the fast product ------------------------------------------------------------------
#
# Every joint moves about (or along) the z axis of a frame fixed to its parent: a URDF joint
# about its axis u is Q · Rz(q) · Qᵀ with Q a constant rotation taking z to u; a DH joint is
# Rz(θ) or Tz(d) between constant factors. So a chain is M_1 · Z_1(q_1) · M_2 · Z_2(q_2) ···
# M_end with constant 4x4 matrices M. Over all configurations at once each step is one large
# matrix product (pose · M, one BLAS call) and, for the motion, a rotation of two columns of the
# pose (revolute) or a shift of its translation column (prismatic): a few vector operations,
# never a stack of small 4x4 products, which numpy would multiply one by one.


def _z_to(u) -> np.ndarray:
    """A rotation (4x4) taking z to the unit vector u."""
    u = np.asarray(u, dtype=float)
    helper = np.array([1.0, 0.0, 0.0]) if abs(u[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = tf.cross(helper, u)
    x /= tf.norm(x)
    y = tf.cross(u, x)
    q = np.eye(4)
    q[:3, 0], q[:3, 1], q[:3, 2] = x, y, u
    return q


def _chain_steps(chain) -> tuple[list, np.ndarray]:
    """[(M_i, prismatic, shift)], M_end for the URDF chain (shift: added to q; 0 here)."""
    steps = []
    undo = np.eye(4)  # Qᵀ of the previous joint
    for j in chain.joints:
        q = _z_to(j.axis)
        steps.append((undo @ j.origin @ q, j.type == "prismatic", 0.0))
        undo = q.T
    return steps, undo @ np.asarray(chain.tail)


def _dh_steps(model) -> tuple[list, np.ndarray]:
    """[(M_i, prismatic, shift)], M_end for a DH model (revolute: θ = q + shift about z)."""
    steps = []
    after = np.eye(4)  # the constant factor of the previous link, after its motion
    for row in model.rows:
        if model.convention == "standard":  # Rz(theta) Tz(d) Tx(a) Rx(alpha)
            tail = tf.translation(0, 0, row.d) @ tf.translation(row.a, 0, 0) @ tf.rotx(row.alpha)
            if row.type == "revolute":
                steps.append((after, False, row.theta + row.offset))
            else:  # Rz(theta) Tz(q + offset) Tx(a) Rx(alpha), d = 0 in the row
                steps.append((after @ tf.rotz(row.theta), True, row.offset))
        else:  # Rx(alpha) Tx(a) Rz(theta) Tz(d)
            before = after @ tf.rotx(row.alpha) @ tf.translation(row.a, 0, 0)
            tail = tf.translation(0, 0, row.d)
            if row.type == "revolute":
                steps.append((before, False, row.theta + row.offset))
            else:
                steps.append((before @ tf.rotz(row.theta), True, row.offset))
        after = tail
    return steps, after @ np.asarray(model.tool)


def _product(plan, q, start) -> np.ndarray:
    """start · M_1 · Z_1(q_1) ··· M_end over configurations q (..., n), as (..., 4, 4)."""
    q = np.asarray(q, dtype=float)
    top = _poses_3x4(plan, q.reshape(-1, q.shape[-1]), start)
    result = np.zeros((top.shape[0], 4, 4))
    result[:, :3, :] = top
    result[:, 3, 3] = 1.0
    return result.reshape(q.shape[:-1] + (4, 4))


def _poses_3x4(plan, q, start, trig=None) -> np.ndarray:
    """The top three rows of the product, (count, 3, 4), for configurations q (count, n)."""
    return poses_columns(plan, q, start, trig).transpose(2, 1, 0)


def poses_columns(plan, q, start, trig=None) -> np.ndarray:
    """The top three rows of the product, as columns: (4, 3, count), ``[k, r, i]`` being row r,
    column k of configuration i's pose, for configurations q (count, n).

    ``plan``: a ``Program`` (``chain_plan``, ``dh_plan``) or the (steps, end) it is made from.
    ``trig``: what the caller shares between the products over the same q: a ``Motions`` (the
    cosines and sines of q, in the shape the product takes them, and the buffers to reuse; the
    result is then one of its buffers, valid until the next block) or (cos q, sin q).
    """
    program = plan if isinstance(plan, Program) else Program(plan)
    if isinstance(trig, Motions):
        motions = trig
    else:  # a one-off product: libm's cosines and sines
        motions = Motions(q, Work(), trig=trig, fast=False)
    return program.run(motions, np.asarray(start, dtype=float))


# --- trigonometry of many angles -------------------------------------------------------------
#
# np.cos and np.sin take ~15-25 ns a value here (libm, one value at a time): they were a
# quarter of a verification. Here an angle x is split into k·2^-8 + r, |r| <= 2^-9, exactly (a
# multiple of a power of two); cos and sin of k·2^-8 come from a table made by np.cos and
# np.sin once, those of r from their series, which four terms make exact to 1e-19 at such r:
#   sin x = S + (S·(cos r - 1) + C·sin r),  cos x = C + (C·(cos r - 1) - S·sin r).
# Within one unit in the last place of libm's values, in a fifth of its time.

_STEP = 2.0**-8  # rad between the table's angles
_REACH = 1611  # the table spans ±_REACH steps: past ±2π by more than half a step
_ANGLES = np.arange(-_REACH, _REACH + 1) * _STEP  # exact
_TABLE = np.cos(_ANGLES) + 1j * np.sin(_ANGLES)
_SPAN = (_REACH - 1) * _STEP  # |x| up to this indexes the table directly
_MAGIC = 1.5 * 2.0**52  # t + _MAGIC rounds t to an integer, held in the low bits
_BIAS = int(np.array(_MAGIC).view(np.int64)) - _REACH  # those bits - this = table index
# 2π in two parts, the first with 25 significant bits (m · _TWO_PI_HI is exact for |m| < 2^28)
_TWO_PI_HI = 6.283185243606567
_TWO_PI_LO = 6.357301909411278e-08
_WIDE = 2.0**19  # rad: beyond this (or not finite) libm reduces the angles


def sincos(x: np.ndarray, out: np.ndarray, work: Work, bound: float | None = None) -> None:
    """cos x + i sin x of an array of angles (rad) into ``out`` (complex, same shape).

    ``bound``: a bound on |x| where the caller knows one (else it is looked for).
    """
    if x.size == 0:
        return
    if bound is None:
        bound = max(-float(x.min()), float(x.max()))
    if not bound <= _WIDE:  # huge or NaN: libm
        np.cos(x, out=out.real)
        np.sin(x, out=out.imag)
        return
    shape = x.shape
    t, k, v = (work.get(("sincos", i), shape) for i in range(3))
    low = None
    if bound > _SPAN:  # x - m·2π as u + low: m · _TWO_PI_HI is exact, so is x minus it
        u, low = work.get(("sincos", "u"), shape), work.get(("sincos", "low"), shape)
        np.multiply(x, 1 / (2 * np.pi), out=t)
        np.rint(t, out=t)
        np.multiply(t, _TWO_PI_HI, out=k)
        np.subtract(x, k, out=k)
        np.multiply(t, _TWO_PI_LO, out=v)
        np.subtract(k, v, out=u)
        np.subtract(k, u, out=low)  # what the rounding of u left out
        np.subtract(low, v, out=low)
        x = u
    # t = 256 x exactly; k its nearest integer; r = (t - k) / 256 exactly
    np.multiply(x, 1 / _STEP, out=t)
    np.add(t, _MAGIC, out=v)
    np.subtract(v, _MAGIC, out=k)
    index = v.view(np.int64)
    np.subtract(index, _BIAS, out=index)
    table = work.get(("sincos", "table"), shape, complex)
    np.take(_TABLE, index, out=table, mode="clip")
    r = t
    np.subtract(t, k, out=r)
    np.multiply(r, _STEP, out=r)
    if low is not None:
        np.add(r, low, out=r)
    z = k
    np.multiply(r, r, out=z)
    np.multiply(z, 1 / 120, out=v)  # sin r = r + r·z·(-1/6 + z/120)
    np.subtract(v, 1 / 6, out=v)
    np.multiply(v, z, out=v)
    np.multiply(v, r, out=v)
    np.add(v, r, out=out.imag)
    np.multiply(z, 1 / 24, out=v)  # cos r - 1 = z·(-1/2 + z/24)
    np.subtract(v, 0.5, out=v)
    np.multiply(v, z, out=out.real)
    # e^(ix) = T + T·((cos r - 1) + i sin r), T the table's e^(i k/256)
    np.multiply(out, table, out=out)
    np.add(out, table, out=out)


class Work:
    """Arrays reused from one block of configurations to the next, by name: a fresh array for
    every operation costs a page fault per page, more than the arithmetic on it.

    ``pooled``: the arrays are cut from chunks of at least ``CHUNK`` bytes, which numpy asks the
    kernel to back with huge pages (as it does for every array of 4 MiB or more): the ~10 MB of
    buffers a verification of many blocks works through then cost a few faults instead of
    thousands, and stay within the TLB's reach (~9% of 100,000 configurations here). Left off
    for a single block, whose few small pages cost less than clearing one huge page.
    """

    CHUNK = 8 << 20

    def __init__(self, pooled: bool = False) -> None:
        self._arrays: dict = {}
        self._pooled = pooled
        self._chunk: np.ndarray | None = None
        self._top = 0

    def get(self, key, shape, dtype=float) -> np.ndarray:
        size = math.prod(shape)
        have = self._arrays.get(key)
        if have is None or have.size < size or have.dtype != np.dtype(dtype):
            have = self._new(size, np.dtype(dtype))
            self._arrays[key] = have
        return have[:size].reshape(shape)

    def _new(self, size: int, dtype: np.dtype) -> np.ndarray:
        if not self._pooled:
            return np.empty(size, dtype)
        nbytes = size * dtype.itemsize
        start = self._aligned(self._top)
        if self._chunk is None or start + nbytes > self._chunk.size:
            self._chunk = np.empty(max(self.CHUNK, nbytes) + 64, np.uint8)
            self._top = 0
            start = self._aligned(0)
        self._top = start + nbytes
        return self._chunk[start : start + nbytes].view(dtype)

    def _aligned(self, offset: int) -> int:
        """The first offset at or after ``offset`` whose address is a multiple of 64 bytes (as
        numpy aligns its own arrays, for its SIMD loops)."""
        if self._chunk is None:
            return offset
        return offset + (-(self._chunk.ctypes.data + offset) % 64)


class Motions:
    """Joint values of one block of configurations, with what every product over them shares:
    their cosines and sines.

    ``q`` (count, n); ``trig`` (cos q, sin q) where the caller has them; else the table's
    (``sincos``), or libm's where ``fast`` is False. ``turning``: the joints whose cosines
    and sines are wanted (None: all); ``bound`` on their |q|, where the caller knows one.
    ``name`` keeps the buffers of two Motions over the same block apart.
    """

    def __init__(
        self,
        q,
        work: Work,
        trig=None,
        name=0,
        fast: bool | None = None,
        bound: float | None = None,
        turning: list[int] | None = None,
    ) -> None:
        q = np.asarray(q, dtype=float)
        self.count = q.shape[0]
        self.work = work
        self.name = name
        self.rows = np.ascontiguousarray(q.T)  # (n, count): every joint's values contiguous
        self.outputs = 0
        self._fast = fast
        self._bound = bound
        self._turning = list(range(self.rows.shape[0])) if turning is None else list(turning)
        self._where: dict[int, int] = {}
        self._trig: tuple[np.ndarray, np.ndarray] | None = None
        if trig is not None:
            w = np.ascontiguousarray(np.asarray(trig[0]).T) + 1j * np.ascontiguousarray(np.asarray(trig[1]).T)
            self._trig = (w.real, w.imag)
            self._where = {j: j for j in range(self.rows.shape[0])}
        self._split: tuple[np.ndarray, np.ndarray] | None = None
        self._values: dict = {}

    def _compute(self) -> None:
        turning = self._turning
        x = self.rows if len(turning) == self.rows.shape[0] else self.rows[turning]
        w = self.work.get(("trig", self.name), x.shape, complex)
        if self._fast is False:
            np.cos(x, out=w.real)
            np.sin(x, out=w.imag)
        else:
            sincos(x, w, self.work, self._bound)
        self._trig = (w.real, w.imag)
        self._where = {j: i for i, j in enumerate(turning)}

    def trig(self, joint: int, shift: float) -> tuple[np.ndarray, np.ndarray]:
        """cos and sin of q_joint + shift, (count,) each."""
        if self._trig is None:
            self._compute()
        assert self._trig is not None
        i = self._where.get(joint)
        if i is None:  # not among the turning joints: libm, for this one
            key: tuple = ("other", joint)
            got = self._values.get(key)
            if got is None:
                got = self._values[key] = (np.cos(self.rows[joint]), np.sin(self.rows[joint]))
            c, s = got
        else:
            c, s = self._trig[0][i], self._trig[1][i]
        if shift:
            key = ("shifted", joint, shift)
            got = self._values.get(key)
            if got is None:
                cs, ss = np.cos(shift), np.sin(shift)
                got = (c * cs - s * ss, s * cs + c * ss)
                self._values[key] = got
            c, s = got
        return c, s

    def turn(self, joint: int, shift: float) -> tuple[np.ndarray, np.ndarray]:
        """cos and sin of q_joint + shift, (count,) each, contiguous: what the products
        multiply whole columns by (broadcast over the three rows; a (3, count) copy of each
        would cost more memory traffic than it saves)."""
        key = ("turn", joint, shift)
        got = self._values.get(key)
        if got is None:
            if self._trig is None:
                self._compute()
            assert self._trig is not None
            i = self._where.get(joint)
            if shift or i is None:
                c, s = self.trig(joint, shift)
                got = (np.ascontiguousarray(c), np.ascontiguousarray(s))
            else:
                if self._split is None:  # every joint's at once
                    shape = self._trig[0].shape
                    cos, sin = (self.work.get(("split", self.name, i), shape) for i in range(2))
                    np.copyto(cos, self._trig[0])
                    np.copyto(sin, self._trig[1])
                    self._split = (cos, sin)
                got = (self._split[0][i], self._split[1][i])
            self._values[key] = got
        return got

    def value(self, joint: int, shift: float) -> np.ndarray:
        """q_joint + shift, (count,)."""
        if not shift:
            return self.rows[joint]
        key = ("value", joint, shift)
        got = self._values.get(key)
        if got is None:
            got = self._values[key] = self.rows[joint] + shift
        return got

    def output(self) -> np.ndarray:
        """A (4, 3, count) array for the next product's result."""
        out = self.work.get(("out", self.name, self.outputs), (4, 3, self.count))
        self.outputs += 1
        return out


# --- the product as a program ----------------------------------------------------------------
#
# The pose is kept as three columns of rotation and the translation, each (3, count): rows x
# configurations. A constant factor M mixes columns: each new column is a combination of the
# old ones with M's entries, and M's zeros and ±1 are common (frames at right angles: URDF's
# rpy of ±π/2, DH's alpha of ±π/2 and 0). So the program does only the arithmetic they leave:
# a column that M merely moves (or flips) is renamed, not copied (a sign kept beside it), a
# zero is skipped, a 1 costs no multiplication. The motion Rz(q) turns two columns (4
# multiplications, 2 additions over (3, count)); Tz(q) shifts the translation.

_MUL, _ADD, _SUB, _COPY, _NEG, _ZERO, _TURN, _SLIDE = range(8)
# An entry of a constant below this (the product of two cosines of a rounded π/2 is 2.4e-23)
# moves no entry of the pose by more than 5e-20 (rad, or m per m of translation), a thousandth
# of the rounding of the products' other terms: it is left out. cos(±π/2) = 6.1e-17 is kept.
_NEGLIGIBLE = 2.0**-64
_TRANSLATION = 3  # its register: out[3] throughout; registers 0-2 are out[0:3], 4- the pool


# Compiled programs by their constants (bytes) and start: the same chain, converted again (a
# batch of one robot's files, say), is not compiled again.
_COMPILED: dict = {}
_COMPILED_MAX = 256


class Program:
    """The arithmetic of one product start · M_1 · Z_1(q_1) ··· M_end over a block of
    configurations, compiled once from its plan (the constants' zeros and ones found once)."""

    def __init__(self, plan) -> None:
        steps, end = plan
        self.steps = [(np.asarray(m, dtype=float), bool(p), float(s)) for m, p, s in steps]
        self.end = np.asarray(end, dtype=float)
        parts = [m.tobytes() + np.array([p, s], dtype=float).tobytes() for m, p, s in self.steps]
        self._key = b"".join(parts) + self.end.tobytes()

    def run(self, motions: Motions, start: np.ndarray) -> np.ndarray:
        key = (self._key, start.tobytes())
        compiled = _COMPILED.get(key)
        if compiled is None:
            if len(_COMPILED) >= _COMPILED_MAX:
                _COMPILED.clear()
            compiled = _COMPILED[key] = _Compiler(self, start).result()
        first, ops, registers = compiled
        count = motions.count
        out = motions.output()
        work = motions.work
        regs = [out[0], out[1], out[2], out[3]]
        regs += [work.get(("register", r), (3, count)) for r in range(4, registers)]
        _first_step(first, regs, motions)
        multiply, add, subtract, turn = np.multiply, np.add, np.subtract, motions.turn
        for op in ops:
            code = op[0]
            if code == _MUL:
                multiply(regs[op[2]], op[3], out=regs[op[1]])
            elif code == _ADD:
                add(regs[op[2]], regs[op[3]], out=regs[op[1]])
            elif code == _SUB:
                subtract(regs[op[2]], regs[op[3]], out=regs[op[1]])
            elif code == _TURN:  # x' = c x + s y, y' = c y - s x; op: x, y, same sign, joint, shift, t1, t2
                _, x, y, same, joint, shift, t1, t2 = op
                c, s = turn(joint, shift)
                big_x, big_y, sx, sy = regs[x], regs[y], regs[t1], regs[t2]
                multiply(big_x, s, out=sx)
                multiply(big_y, s, out=sy)
                multiply(big_x, c, out=big_x)
                multiply(big_y, c, out=big_y)
                (add if same else subtract)(big_x, sy, out=big_x)
                (subtract if same else add)(big_y, sx, out=big_y)
            elif code == _SLIDE:  # translation += sign · (q + shift) · z; op: z, sign, joint, shift, tmp
                _, z, sign, joint, shift, tmp = op
                multiply(regs[z], motions.value(joint, shift), out=regs[tmp])
                (add if sign > 0 else subtract)(regs[3], regs[tmp], out=regs[3])
            elif code == _COPY:
                np.copyto(regs[op[1]], regs[op[2]])
            elif code == _NEG:
                np.negative(regs[op[2]], out=regs[op[1]])
            else:  # _ZERO
                regs[op[1]][...] = 0.0
        return out


def _first_step(first, regs, motions: Motions) -> None:
    """The pose after the first joint: the constant start · M_1 moved by q_1, row by row (most
    of its entries are 0, or ±1 times cos q_1 or sin q_1, or constant)."""
    columns, motion = first
    for reg, column in columns:
        np.copyto(regs[reg], column[:, None])
    if motion is None:
        return
    kind, joint, shift, rows = motion
    if kind == _TURN:  # regs[reg][r] = a cos + b sin
        c, s = motions.trig(joint, shift)
        for reg, r, a, b in rows:
            _row(regs[reg][r], a, c, b, s)
    else:  # the translation's row r = a + b (q + shift)
        value = motions.value(joint, shift)
        for r, a, b in rows:
            target = regs[_TRANSLATION][r]
            np.multiply(value, b, out=target)
            target += a


def _row(target, a: float, u, b: float, v) -> None:
    """target = a·u + b·v."""
    if a == 0:
        a, u, b, v = b, v, 0.0, u
    if a == 0:
        target[...] = 0.0
    elif a == 1:
        np.copyto(target, u)
    elif a == -1:
        np.negative(u, out=target)
    else:
        np.multiply(u, a, out=target)
    if b:
        target += v * b


# Which fields of each operation are registers.
_FIELDS = {_MUL: (1, 2), _ADD: (1, 2, 3), _SUB: (1, 2, 3), _COPY: (1, 2), _NEG: (1, 2), _ZERO: (1,)}
_FIELDS |= {_TURN: (1, 2, 6, 7), _SLIDE: (1, 5)}


def _starts(op, r: int) -> bool:
    """Whether op writes register r without reading it (where r's value starts)."""
    code = op[0]
    if code == _TURN:
        return r in (op[6], op[7])
    if code == _SLIDE:
        return r == op[5]
    return op[1] == r and r not in op[2 : len(_FIELDS[code]) + 1]


def _renamed(op, old: int, new: int) -> tuple:
    if old not in op[1:]:
        return op
    fields = _FIELDS[op[0]]
    return tuple(new if i in fields and v == old else v for i, v in enumerate(op))


class _Compiler:
    """Registers and operations of a Program, for a given start."""

    def __init__(self, program: Program, start: np.ndarray) -> None:
        self.ops: list[tuple] = []
        self.free: list[int] = []
        self.registers = 4
        steps = program.steps
        if not steps:  # no joint: start · end, constant
            k = start @ program.end
            self.first = ([(r, k[:3, r].copy()) for r in range(4)], None)
            return
        self.first, cols = self._first(start @ steps[0][0], steps[0])
        for i, (m, prismatic, shift) in enumerate(steps[1:], start=1):
            cols = self._constant(m, cols, final=False)
            self._motion(i, prismatic, shift, cols)
        self._constant(program.end, cols, final=True)
        self._rename_results()

    def _rename_results(self) -> None:
        """A result the end merely copies into out[k] is computed there instead: its register
        is renamed k from the operation that starts its value on."""
        ops = self.ops
        for i in range(len(ops) - 1, -1, -1):
            op = ops[i]
            if op[0] != _COPY or op[1] > 2 or op[2] < 4:
                continue
            k, r = op[1], op[2]
            start = i - 1
            while start >= 0 and not _starts(ops[start], r):
                start -= 1
            for j in range(max(start, 0), len(ops)):
                ops[j] = _renamed(ops[j], r, k)
            if start < 0:  # its value starts in the first step
                columns, motion = self.first
                columns = [(k if reg == r else reg, c) for reg, c in columns]
                if motion is not None and motion[0] == _TURN:
                    rows = [(k if reg == r else reg, *rest) for reg, *rest in motion[3]]
                    motion = (*motion[:3], rows)
                self.first = (columns, motion)
            del ops[i]

    def result(self):
        return self.first, self.ops, self.registers

    def take(self) -> int:
        if self.free:
            return self.free.pop()
        self.registers += 1
        return self.registers - 1

    def _first(self, k: np.ndarray, step):
        """The constant first pose k and the first joint's motion, row by row."""
        _, prismatic, shift = step
        x, y, z = self.take(), self.take(), self.take()
        cols = [(x, 1.0), (y, 1.0), (z, 1.0)]
        if prismatic:
            columns = [(x, k[:3, 0].copy()), (y, k[:3, 1].copy()), (z, k[:3, 2].copy())]
            slides = [(r, float(k[r, 3]), float(k[r, 2])) for r in range(3)]
            return (columns, (_SLIDE, 0, shift, slides)), cols
        columns = [(z, k[:3, 2].copy()), (_TRANSLATION, k[:3, 3].copy())]
        rows: list[tuple] = []
        for r in range(3):  # x' = c x + s y, y' = c y - s x
            rows.append((x, r, float(k[r, 0]), float(k[r, 1])))
            rows.append((y, r, float(k[r, 1]), -float(k[r, 0])))
        return (columns, (_TURN, 0, shift, rows)), cols

    def _motion(self, joint: int, prismatic: bool, shift: float, cols) -> None:
        (x, sx), (y, sy), (z, sz) = cols
        t1, t2 = self.take(), self.take()
        if prismatic:
            self.ops.append((_SLIDE, z, sz, joint, shift, t1))
        else:
            self.ops.append((_TURN, x, y, sx == sy, joint, shift, t1, t2))
        self.free += [t1, t2]

    def _constant(self, m: np.ndarray, cols, final: bool):
        """cols · M: the translation gains R · m[:3, 3], each column is a combination of the
        old ones. ``final``: the result in registers 0-2, signs +1."""
        rows = m.tolist()
        for j in range(3):
            t = rows[j][3]
            if abs(t) > _NEGLIGIBLE:
                reg, sign = cols[j]
                self._accumulate(_TRANSLATION, reg, sign * t)
        new = []
        renamed: set[int] = set()
        for k in range(3):
            entries = [(reg, sign * rows[j][k]) for j, (reg, sign) in enumerate(cols)]
            terms = [(reg, a) for reg, a in entries if abs(a) > _NEGLIGIBLE]
            if not final and len(terms) == 1 and abs(terms[0][1]) == 1 and terms[0][0] not in renamed:
                renamed.add(terms[0][0])
                new.append(terms[0])
                continue
            dst = k if final else self.take()
            new.append((dst, self._combine(dst, terms, positive=final)))
        kept = renamed | {reg for reg, _ in new}
        self.free += [reg for reg, _ in cols if reg not in kept]
        return new

    def _accumulate(self, dst: int, reg: int, a: float) -> None:
        """regs[dst] += a · regs[reg]."""
        if a == 1:
            self.ops.append((_ADD, dst, dst, reg))
        elif a == -1:
            self.ops.append((_SUB, dst, dst, reg))
        else:
            tmp = self.take()
            self.ops.append((_MUL, tmp, reg, a))
            self.ops.append((_ADD, dst, dst, tmp))
            self.free.append(tmp)

    def _combine(self, dst: int, terms, positive: bool) -> float:
        """regs[dst] = sign · Σ a·regs[reg]; returns the sign (+1 where ``positive``)."""
        if not terms:
            self.ops.append((_ZERO, dst))
            return 1.0
        units = [t for t in terms if abs(t[1]) == 1]
        others = [t for t in terms if abs(t[1]) != 1]
        sign = 1.0
        if others:  # a multiplication first, then the others added to it
            reg, a = others.pop(0)
            self.ops.append((_MUL, dst, reg, a))
        else:
            reg, a = units.pop(0)
            if a < 0 and not positive:  # -(x ± ...): keep the sign beside it
                sign, units = -1.0, [(r, -b) for r, b in units]
                a = 1.0
            if not units:
                self.ops.append((_COPY, dst, reg) if a > 0 else (_NEG, dst, reg))
            elif a > 0:
                reg2, b = units.pop(0)
                self.ops.append((_ADD if b > 0 else _SUB, dst, reg, reg2))
            else:
                self.ops.append((_NEG, dst, reg))
        for reg, a in units + others:
            self._accumulate(dst, reg, a)
        return sign


def chain_plan(chain) -> Program:
    """The product of a URDF chain's constant factors and motions (``poses_columns``'s plan)."""
    return Program(_chain_steps(chain))


def dh_plan(model) -> Program:
    """The product of a DH model's constant factors and motions, base not included."""
    return Program(_dh_steps(model))


def chain_poses_3x4(chain, q, trig=None) -> np.ndarray:
    """Top three rows of the tip pose (count, 3, 4) for q (count, n): the fast path of verify."""
    return _poses_3x4(_chain_steps(chain), np.asarray(q, dtype=float), np.eye(4), trig)


def dh_poses_3x4(model, q, trig=None) -> np.ndarray:
    """Top three rows of the DH model's pose (count, 3, 4) for q (count, n)."""
    return _poses_3x4(_dh_steps(model), np.asarray(q, dtype=float), model.base, trig)

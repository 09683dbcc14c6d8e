"""Sample configurations with the URDF's poses, for the self-checks inside exported scripts."""

from __future__ import annotations

import numpy as np

from baxter_dh_cli.defaults import SELF_CHECK_MODES
from baxter_dh_cli.model import dynamics, kinematics, verify

SELF_CHECK_SAMPLES = 3  # random configurations besides the zero pose
SELF_CHECK_TOLERANCE = 1e-9
SELF_CHECK_SEED = 20260


class SelfCheck(str):
    """What an exported script checks when it runs: ``all`` (poses, and torques where the model
    has mass), ``poses`` (forward kinematics only: RTB 9.10's ``rne`` cannot run in Octave, and
    a pose check still guards the export) or ``none``.

    A str, true unless ``none``: ``if self_check:`` asks whether the pose check is written.
    """

    __slots__ = ()

    def __new__(cls, value: str | bool = "all") -> SelfCheck:
        if value is True or value is False:  # the former --self-check/--no-self-check flag
            value = "all" if value else "none"
        if not isinstance(value, str) or value not in SELF_CHECK_MODES:
            raise ValueError(f"self-check {value!r}: use {', '.join(SELF_CHECK_MODES)}")
        return super().__new__(cls, value)

    def __bool__(self) -> bool:
        return str(self) != "none"

    @property
    def torques(self) -> bool:
        """Torques are checked too (where the model has mass to move)."""
        return str(self) == "all"


def self_check(conv, samples: int = SELF_CHECK_SAMPLES) -> tuple[np.ndarray, np.ndarray]:
    """(q, poses): q of the model's independent variables, (k, n_vars); URDF poses (k, 4, 4).

    The poses come from the URDF chain's own forward kinematics, not from the DH model, so a
    script that reproduces them proves the toolbox's model equals the URDF.
    """
    q = verify.configurations(conv.chain, samples, seed=SELF_CHECK_SEED)
    poses = kinematics.chain_fk(conv.chain, conv.chain.expand(q))
    return q, poses


def base_gravity(conv) -> np.ndarray:
    """Gravity in the chain's base link frame: what the conversion used (``--gravity``, carried
    through the fixed joints above the base), or the URDF root's default (0, 0, -9.81)."""
    dyn = getattr(conv, "dynamics", None)
    if dyn is not None and dyn.gravity is not None:
        return np.asarray(dyn.gravity, dtype=float)
    from baxter_dh_cli.source import load

    urdf = load.parse(conv.source.urdf, conv.source.label)
    return dynamics.gravity_in_base(urdf, conv.chain, dynamics.GRAVITY)


def torque_self_check(conv, gravity) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(q, qd, qdd, tau) for the scripts' torque self-checks.

    q are the pose self-check's configurations (independent variables, (k, n_vars)); qd, qdd
    random in ±2 per second (squared); tau (k, n rows) the URDF chain's own inverse dynamics
    (URDF joint frames and link inertials, not the DH table), with ``gravity`` in the base frame.
    """
    q, _ = self_check(conv)
    rng = np.random.default_rng(SELF_CHECK_SEED + 1)
    qd = rng.uniform(-2.0, 2.0, size=q.shape)
    qdd = rng.uniform(-2.0, 2.0, size=q.shape)
    chain = conv.chain
    rows = (chain.expand(q), chain.expand_rates(qd), chain.expand_rates(qdd))
    tau = dynamics.urdf_torques(chain, conv.dynamics.bodies, *rows, gravity)
    return q, qd, qdd, tau


def has_torque_check(conv, self_check: str | bool) -> bool:
    """Torques are checked where the self-check is ``all`` and there are mass properties and
    some mass to move (a toolbox's rne refuses a robot without any)."""
    dyn = conv.dynamics
    return SelfCheck(self_check).torques and dyn is not None and any(b.m != 0 for b in dyn.inertials)

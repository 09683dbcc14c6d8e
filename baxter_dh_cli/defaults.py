"""Default values the library and the command line share, numpy-free so the CLI can show them
in its options without importing numpy at start-up."""

from __future__ import annotations

SAMPLES = 1000  # random configurations to verify (and compare) on, besides the zero pose
TOLERANCE = 1e-9  # m and rad: the largest accepted FK error
DYNAMICS_TOLERANCE = 1e-9  # N·m (N for prismatic joints): the largest accepted torque error
GRAVITY = (0.0, 0.0, -9.81)  # m/s², in the URDF root frame
# What an exported script checks when it runs (--self-check): the first is the default.
SELF_CHECK_MODES = ("all", "poses", "none")


def gravity_text(gravity: tuple[float, float, float] = GRAVITY) -> str:
    """Gravity as ``--gravity`` takes it: ``0,0,-9.81``."""
    return ",".join(f"{g:g}" for g in gravity)

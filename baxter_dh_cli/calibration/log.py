"""The measured log a calibration reads: joint values and measured poses or points, checked.

The CSV is the one ``compare --measured`` reads (``analysis.trajectory``); without orientation
columns it holds points (a laser tracker's or a probe's). This module checks what the reader
cannot: the units against the chain.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from baxter_dh_cli.errors import CalibrationError


@dataclass(frozen=True, slots=True)
class Log:
    """``q``: chain variables (N, n_vars), rad and m; ``poses``: (N, 4, 4) measured, in the
    measurement frame (points: the rotation is the identity and means nothing)."""

    path: str
    q: np.ndarray
    poses: np.ndarray
    points: bool
    lines: tuple[int, ...]

    @property
    def count(self) -> int:
        return len(self.q)


def from_measured(path: str, measured) -> Log:
    """A Log from ``trajectory.read_measured`` (its ``orientation`` False: points)."""
    return Log(str(path), measured.q, measured.poses, not measured.orientation, measured.lines)


def check_joint_units(log: Log, chain) -> None:
    """Revolute joint values beyond two turns are degrees read as radians."""
    revolute = [i for i, name in enumerate(chain.variables) if _joint(chain, name).type == "revolute"]
    if not revolute:
        return
    big = np.abs(log.q[:, revolute]).max(axis=0)
    worst = int(np.argmax(big))
    if big[worst] > 4 * np.pi:
        name = chain.variables[revolute[worst]]
        raise CalibrationError(
            f"{log.path}: joint {name} reaches {big[worst]:.4g} rad, more than two turns: degrees read as "
            f"radians? name the column {name}_deg"
        )


def check_position_units(log: Log, nominal: np.ndarray) -> None:
    """The measured positions spread about as the chain's nominal ones do (any frame, any marker
    of a size near the arm's): a thousandfold apart is millimetres read as metres (or back)."""
    spread_measured = _spread(log.poses[:, :3, 3])
    spread_nominal = _spread(nominal[:, :3, 3])
    if spread_nominal <= 0 or log.count < 3:
        return
    ratio = spread_measured / spread_nominal
    if ratio > 30:
        raise CalibrationError(
            f"{log.path}: the measured positions spread {spread_measured:.4g} m, the chain's reach "
            f"{spread_nominal:.3g} m: millimetres read as metres? name the columns x_mm, y_mm, z_mm"
        )
    if ratio < 1 / 30:
        raise CalibrationError(
            f"{log.path}: the measured positions spread {spread_measured:.4g} m, the chain's reach "
            f"{spread_nominal:.3g} m: metres read as millimetres? name the columns x, y, z (metres)"
        )


def _spread(points: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum((points - points.mean(axis=0)) ** 2, axis=1))))


def _joint(chain, name: str):
    return next(j for j in chain.joints if j.name == name)

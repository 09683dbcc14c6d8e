"""Robots to calibrate in the tests, and their simulated measurements (fixtures/calibration/make_log.py).

Each case: a description, its chain, and 100 poses of its perturbed twin (origins 0.5 mm and
1 mrad, encoder zeros 2 mrad) computed by yourdfpy and seen by a tracker with noise (0.02 mm,
0.05 mrad per axis): the first 60 are calibrated from, the last 40 held out.
"""

from __future__ import annotations

import functools
import importlib.util
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from paths import FIXTURES

_spec = importlib.util.spec_from_file_location("make_log", FIXTURES / "calibration" / "make_log.py")
make_log = importlib.util.module_from_spec(_spec)
sys.modules["make_log"] = make_log
_spec.loader.exec_module(make_log)

try:
    import pybullet_data

    PANDA = Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"
except ImportError:  # a test dependency: the Panda case says so
    PANDA = Path("pybullet_data-is-not-installed/panda.urdf")

FIT = 60
# Noise per axis: the RMS of a pose's error vector is sqrt(3) times that.
NOISE_MM = make_log.NOISE_MM * np.sqrt(3)
NOISE_MRAD = make_log.NOISE_MRAD * np.sqrt(3)


@dataclass(frozen=True)
class Case:
    name: str
    path: Path | None  # None: the bundled Baxter
    base: str
    tip: str

    @property
    def argv(self) -> list[str]:
        where = [] if self.path is None else [str(self.path)]
        return [*where, "--base", self.base, "--tip", self.tip]

    def text(self) -> str:
        if self.path is None:
            from baxter_dh_cli.source import load

            return load.load(None).urdf
        return self.path.read_text(encoding="utf-8")


CASES = (
    Case("baxter", None, "left_arm_mount", "left_gripper"),
    Case("ur5", FIXTURES / "datasheets" / "ur5.urdf", "base_link", "tool0"),
    Case("panda", PANDA, "panda_link0", "panda_link8"),
    Case("gantry", FIXTURES / "chains" / "gantry_prismatic.urdf", "world", "tool"),  # 3 prismatic joints
)


@functools.cache
def simulation(case: Case, seed: int = 7):
    return make_log.simulate(case.text(), case.base, case.tip, 100, seed)


def errors(predicted: np.ndarray, measured: np.ndarray) -> tuple[float, float]:
    """RMS position (mm) and orientation (mrad) error between two pose stacks."""
    dp = np.linalg.norm(predicted[:, :3, 3] - measured[:, :3, 3], axis=1) * 1e3
    d = np.linalg.norm(predicted[:, :3, :3] - measured[:, :3, :3], axis=(1, 2))
    angle = 2 * np.arcsin(np.clip(d / (2 * np.sqrt(2)), 0, 1)) * 1e3
    return float(np.sqrt(np.mean(dp**2))), float(np.sqrt(np.mean(angle**2)))

"""Speed of ``baxter-dh calibrate`` beyond start-up (issue 19, item 5).

    python benchmarks/calibrate.py            # 5 rounds, medians
    python benchmarks/calibrate.py --rounds 7 --report-only

A fit's cost is the calibrate command's wall time minus that of ``convert`` of the same chain
(start-up, loading, verification and export: what both do), alternated, medians over the rounds.
Targets: 60 poses of a 7-joint arm within 1 s, 1,000 poses within 5 s (Baxter's left arm, the
log of fixtures/calibration/make_log.py, k-fold validation included). Prints each figure
beside its target; exits 1 on a miss (0 with --report-only).
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PY = sys.executable
TOOL = [PY, "-m", "baxter_dh_cli"]
TARGETS = {60: 1.0, 1000: 5.0}  # poses: seconds beyond convert


def _make_log():
    spec = importlib.util.spec_from_file_location(
        "make_log", REPO / "fixtures" / "calibration" / "make_log.py"
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules["make_log"] = module  # its dataclass looks its module up
    spec.loader.exec_module(module)
    return module


def _wall(cmd: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return time.perf_counter() - start


def measure(rounds: int = 5) -> list[tuple]:
    """[(label, seconds beyond convert, target, detail)] for each log size."""
    make_log = _make_log()
    from baxter_dh_cli.source import load

    text = load.load(None).urdf
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for poses, target in TARGETS.items():
            sim = make_log.simulate(text, "left_arm_mount", "left_gripper", poses, seed=5)
            log = folder / f"log{poses}.csv"
            log.write_text(make_log.csv_text(sim))
            cmds = {
                "calibrate": TOOL
                + ["calibrate", "--chain", "left", "-m", str(log), "-o", str(folder / "c.json")],
                "convert": TOOL + ["convert", "--chain", "left", "-o", str(folder / "v.json")],
            }
            times: dict[str, list[float]] = {name: [] for name in cmds}
            for cmd in cmds.values():
                _wall(cmd)  # warm-up
            for _ in range(rounds):
                for name, cmd in cmds.items():
                    times[name].append(_wall(cmd))
            median = {name: statistics.median(v) for name, v in times.items()}
            beyond = median["calibrate"] - median["convert"]
            out.append((f"calibrate {poses} poses (7 joints), s beyond convert", beyond, target, median))
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5, help="runs of each command (median)")
    parser.add_argument("--report-only", action="store_true", help="exit 0 on a missed target")
    args = parser.parse_args(argv)
    missed = 0
    for label, seconds, target, detail in measure(max(1, args.rounds)):
        ok = seconds <= target
        missed += not ok
        shown = ", ".join(f"{k} {v:.3f} s" for k, v in detail.items())
        print(f"{'ok  ' if ok else 'MISS'} {seconds:6.3f} s (target <= {target} s)  {label}  [{shown}]")
    return 1 if missed and not args.report_only else 0


if __name__ == "__main__":
    sys.exit(main())

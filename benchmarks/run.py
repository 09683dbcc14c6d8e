"""Speed and memory of baxter-dh, as ratios to its dependencies, measured side by side.

    python benchmarks/run.py            # every benchmark, 7 rounds each
    python benchmarks/run.py --rounds 5 --only convert help

Every figure is a ratio of whole processes measured in the same run on this machine,
alternating the two commands of a pair, medians over the rounds. Prints each ratio beside its
target and exits 1 where one is missed (0 with --report-only). Needs pinocchio (pip install pin)
for the FK benchmark.
Not part of the test suite: timings belong here, not in tests.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _bytecode import compile_package

PY = sys.executable
TOOL = [PY, "-m", "baxter_dh_cli"]
_RSS = (
    "import resource, subprocess, sys;"
    "subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, check=True);"
    "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)"
)


def wall(cmd: list[str], cwd=None) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True, cwd=cwd)
    return time.perf_counter() - start


def peak_rss_kb(cmd: list[str]) -> int:
    out = subprocess.run([PY, "-c", _RSS, *cmd], capture_output=True, text=True, check=True)
    return int(out.stdout.strip())


def alternate(cmds: dict[str, list[str]], rounds: int) -> dict[str, float]:
    """Median wall time of each command, the commands run in turn, one warm-up round first."""
    times: dict[str, list[float]] = {name: [] for name in cmds}
    for cmd in cmds.values():
        wall(cmd)  # warm the file cache and the bytecode
    for _ in range(rounds):
        for name, cmd in cmds.items():
            times[name].append(wall(cmd))
    return {name: statistics.median(values) for name, values in times.items()}


def baxter_urdf(folder: Path, copies: int) -> list[Path]:
    """``copies`` plain-URDF files of the bundled Baxter (expanded once)."""
    from baxter_dh_cli.source import load

    text = load.load().urdf
    paths = []
    for i in range(copies):
        path = folder / f"baxter_{i:02d}.urdf"
        path.write_text(text)
        paths.append(path)
    return paths


PINOCCHIO_LOOP = """
import sys, time
import numpy as np
import pinocchio as pin
from baxter_dh_cli.model import chain, verify
from baxter_dh_cli.source import load
source = load.load()
model = pin.buildModelFromXML(source.urdf)
data = model.createData()
urdf = load.parse(source.urdf)
the_chain = chain.extract(urdf, "left_arm_mount", "left_gripper")
q = verify.configurations(the_chain, int(sys.argv[1]), 0)
idx = [model.joints[model.getJointId(j.name)].idx_q for j in the_chain.joints]
cfgs = np.tile(pin.neutral(model), (len(q), 1))
cfgs[:, idx] = q
start = time.perf_counter()
for cfg in cfgs:
    pin.forwardKinematics(model, data, cfg)
print(time.perf_counter() - start)
"""


def bench_convert(rounds: int) -> list[tuple]:
    t = alternate(
        {
            "convert": TOOL + ["convert", "-f", "json"],  # summary on stderr, as a user sees it
            "imports": [PY, "-c", "import yourdfpy, xacro, typer, rich, numpy"],
        },
        rounds,
    )
    return [
        (
            "convert (bundled Baxter, JSON, 1000 samples) / import of dependencies",
            t["convert"] / t["imports"],
            1.15,
            t,
        )
    ]


def bench_help(rounds: int) -> list[tuple]:
    t = alternate(
        {
            "help": TOOL + ["--help"],
            "version": TOOL + ["--version"],
            "typer": [PY, "-c", "import typer"],
        },
        rounds,
    )
    return [
        ("baxter-dh --help / import typer", t["help"] / t["typer"], 1.5, t),
        ("baxter-dh --version / import typer", t["version"] / t["typer"], 1.5, t),
    ]


def bench_batch(rounds: int) -> list[tuple]:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        many, one, out_many, out_one = tmp / "many", tmp / "one", tmp / "out_many", tmp / "out_one"
        for folder in (many, one, out_many, out_one):
            folder.mkdir()
        baxter_urdf(many, 50)
        shutil.copy(many / "baxter_00.urdf", one / "baxter.urdf")
        t = alternate(
            {
                "50 files": TOOL + ["convert", str(many), "--out-dir", str(out_many), "-q"],
                "1 file": TOOL + ["convert", str(one), "--out-dir", str(out_one), "-q"],
            },
            rounds,
        )
    return [("50 Baxter URDFs in one --out-dir call / one file", t["50 files"] / t["1 file"], 2.0, t)]


def bench_verify(rounds: int) -> list[tuple]:
    t = alternate(
        {
            "100000 samples": TOOL + ["convert", "-f", "json", "-q", "--samples", "100000"],
            "10 samples": TOOL + ["convert", "-f", "json", "-q", "--samples", "10"],
        },
        rounds,
    )
    loops = []
    for _ in range(rounds):
        out = subprocess.run([PY, "-c", PINOCCHIO_LOOP, "100000"], capture_output=True, text=True, check=True)
        loops.append(float(out.stdout.strip()))
    pin_loop = statistics.median(loops)
    t["pinocchio loop"] = pin_loop
    ours = t["100000 samples"] - t["10 samples"]
    rss_big = statistics.median(
        peak_rss_kb(TOOL + ["convert", "-f", "json", "-q", "--samples", "100000"]) for _ in range(3)
    )
    rss_small = statistics.median(
        peak_rss_kb(TOOL + ["convert", "-f", "json", "-q", "--samples", "10"]) for _ in range(3)
    )
    mem = {"100000 samples (KB)": rss_big, "10 samples (KB)": rss_small}
    return [
        (
            "verification of 100,000 configurations / pinocchio forwardKinematics loop",
            ours / pin_loop,
            1.0,
            t,
        ),
        ("peak memory, 100,000 samples / 10 samples", rss_big / rss_small, 2.0, mem),
    ]


def bench_calibrate(rounds: int) -> list[tuple]:
    """benchmarks/calibrate.py's figures: seconds beyond convert, not ratios."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import calibrate

    return calibrate.measure(rounds)


BENCHMARKS = {"convert": bench_convert, "help": bench_help, "batch": bench_batch, "verify": bench_verify}
BENCHMARKS["calibrate"] = bench_calibrate


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, {platform.system()}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7, help="runs of each command (median; at least 5)")
    parser.add_argument("--only", nargs="*", choices=list(BENCHMARKS), help="run only these")
    parser.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    parser.add_argument(
        "--report-only", action="store_true", help="exit 0 on a missed target (non-zero: a crash)"
    )
    args = parser.parse_args(argv)
    rounds = max(5, args.rounds)
    package = compile_package()
    print(f"machine: {machine()}; {rounds} rounds, medians; measuring {package} (bytecode compiled)")
    results, missed = [], 0
    for name in args.only or list(BENCHMARKS):
        for label, ratio, target, detail in BENCHMARKS[name](rounds):
            ok = ratio <= target
            missed += not ok
            shown = ", ".join(
                f"{k} {v:.3f}" if isinstance(v, float) else f"{k} {v}" for k, v in detail.items()
            )
            print(f"{'ok  ' if ok else 'MISS'} {ratio:6.3f} (target <= {target})  {label}  [{shown}]")
            results.append({"benchmark": label, "ratio": ratio, "target": target, "ok": ok, "detail": detail})
    if args.json:
        Path(args.json).write_text(
            json.dumps({"machine": machine(), "rounds": rounds, "results": results}, indent=2)
        )
    return 1 if missed and not args.report_only else 0


if __name__ == "__main__":
    sys.exit(main())

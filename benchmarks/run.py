"""Speed and memory of baxter-dh, as ratios to its dependencies, measured side by side.

    python benchmarks/run.py            # every benchmark, 7 rounds each
    python benchmarks/run.py --rounds 5 --only convert help

Every figure compares whole processes measured in the same run on this machine, the two
commands of a pair run one after the other in each round: the median over the rounds of their
ratio (the verification: of the seconds its samples add, by the tool's own clock, over
pinocchio's loop). Prints each figure beside its target and exits 1 where one is missed (0 with
--report-only). Needs pinocchio (pip install pin)
for the FK benchmark.
Not part of the test suite: timings belong here, not in tests.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from _bytecode import compile_package

PY = sys.executable
TOOL = [PY, "-m", "baxter_dh_cli"]
_RSS = (
    "import resource, subprocess, sys;"
    "subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, check=True);"
    "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)"
)


# "wall": elapsed time, what a user waits (the default, and what the targets mean on a quiet
# machine); "cpu": the process's user + system time, children included (steadier where other
# work shares the cores; it leaves out what the tool waits on, so use it to compare, not to
# publish).
CLOCK = {"mode": "wall"}


def wall(cmd: list[str], cwd=None) -> float:
    """The command's time, by CLOCK: elapsed or CPU seconds."""
    if CLOCK["mode"] == "cpu":
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True, cwd=cwd)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    start = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True, cwd=cwd)
    return time.perf_counter() - start


def peak_rss_kb(cmd: list[str]) -> int:
    out = subprocess.run([PY, "-c", _RSS, *cmd], capture_output=True, text=True, check=True)
    return int(out.stdout.strip())


def alternate(cmds: dict[str, list[str]], rounds: int) -> dict[str, list[float]]:
    """Each command's time in every round, the commands run in turn, one warm-up round first."""
    times: dict[str, list[float]] = {name: [] for name in cmds}
    for cmd in cmds.values():
        wall(cmd)  # warm the file cache and the bytecode
    for _ in range(rounds):
        for name, cmd in cmds.items():
            times[name].append(wall(cmd))
    return times


def medians(times: dict[str, list[float]]) -> dict[str, float]:
    """The median of each command's times: what the details show."""
    return {name: statistics.median(values) for name, values in times.items()}


# A figure compares two commands run one after the other in each round: the median of the
# rounds' ratios (or differences), not the ratio of two medians. This machine's speed drifts
# by tens of percent over seconds (a neighbour's load, the host); two runs a second apart
# share its state, so each round's ratio cancels most of it, and the median drops the rounds
# that straddle a change.
def paired_ratio(times: dict[str, list[float]], top: str, bottom: str) -> float:
    """The median over the rounds of ``top``'s time / ``bottom``'s."""
    return statistics.median(a / b for a, b in zip(times[top], times[bottom], strict=True))


def paired_difference(times: dict[str, list[float]], top: str, bottom: str) -> float:
    """The median over the rounds of ``top``'s time - ``bottom``'s (seconds)."""
    return statistics.median(a - b for a, b in zip(times[top], times[bottom], strict=True))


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
start = time.perf_counter()  # wall-clock, as the tool's --report times
for cfg in cfgs:
    pin.forwardKinematics(model, data, cfg)
print(time.perf_counter() - start)
"""


@dataclass(frozen=True)
class Target:
    """What one figure must stay within: a ratio of two measurements (unit "") or seconds."""

    label: str
    limit: float
    unit: str = ""  # "" for a ratio, "s" for seconds

    def shown(self) -> str:
        return f"<= {self.limit:g}{' ' + self.unit if self.unit else ''}"


# Every figure the benchmark prints, beside its target; docs/performance.md's table lists the
# same keys and targets (tests/test_performance_page.py). A new job adds its targets here and a
# function to BENCHMARKS below (``@job``): a few lines, as bench_check shows.
TARGETS = {
    "convert": Target("convert (bundled Baxter, JSON, 1000 samples) / import of dependencies", 1.15),
    "help": Target("baxter-dh --help / import typer", 1.5),
    "version": Target("baxter-dh --version / import typer", 1.5),
    "batch": Target("50 Baxter URDFs in one --out-dir call / one file", 1.6),
    "check": Target("--check of the 50-file folder / the batch that wrote it", 1.0),
    "verify": Target("verification of 100,000 configurations / pinocchio forwardKinematics loop", 0.5),
    "memory": Target("peak memory, 100,000 samples / 10 samples", 2.0),
    "config": Target("convert --config of the 50-file folder / the batch of the same folder", 1.1),
    "calibrate-60": Target("calibrate, 60 poses of a 7-joint arm: seconds beyond convert", 1.0, "s"),
    "calibrate-1000": Target("calibrate, 1,000 poses of a 7-joint arm: seconds beyond convert", 5.0, "s"),
}

BENCHMARKS: dict = {}


def job(name: str):
    """Register a benchmark: a function of the rounds that returns [(target key, figure, detail)]."""

    def register(fn):
        BENCHMARKS[name] = fn
        return fn

    return register


class Folders:
    """Inputs shared by the jobs of one run, made once: e.g. the 50-file folder that the batch,
    --check and (after the merge) convert --config jobs all convert."""

    def __init__(self):
        self._tmp = tempfile.TemporaryDirectory(prefix="baxter-dh-bench-")
        self.root = Path(self._tmp.name)
        self._made: dict[str, Path] = {}

    def baxters(self, count: int) -> Path:
        """A folder of ``count`` plain-URDF copies of the bundled Baxter."""
        key = f"baxters-{count}"
        if key not in self._made:
            folder = self.root / key
            folder.mkdir()
            baxter_urdf(folder, count)
            self._made[key] = folder
        return self._made[key]

    def empty(self, name: str) -> Path:
        """A new empty folder (an --out-dir)."""
        folder = self.root / name
        shutil.rmtree(folder, ignore_errors=True)
        folder.mkdir()
        return folder

    def cleanup(self) -> None:
        self._tmp.cleanup()


FOLDERS: Folders | None = None


def folders() -> Folders:
    global FOLDERS
    if FOLDERS is None:
        FOLDERS = Folders()
    return FOLDERS


def batch_command(folder: Path, out: Path, *extra: str) -> list[str]:
    return TOOL + ["convert", str(folder), "--out-dir", str(out), "-q", *extra]


@job("convert")
def bench_convert(rounds: int) -> list[tuple]:
    t = alternate(
        {
            "convert": TOOL + ["convert", "-f", "json"],  # summary on stderr, as a user sees it
            "imports": [PY, "-c", "import yourdfpy, xacro, typer, rich, numpy"],
        },
        rounds,
    )
    return [("convert", paired_ratio(t, "convert", "imports"), medians(t))]


@job("help")
def bench_help(rounds: int) -> list[tuple]:
    t = alternate(
        {
            "help": TOOL + ["--help"],
            "version": TOOL + ["--version"],
            "typer": [PY, "-c", "import typer"],
        },
        rounds,
    )
    shown = medians(t)
    return [
        ("help", paired_ratio(t, "help", "typer"), shown),
        ("version", paired_ratio(t, "version", "typer"), shown),
    ]


@job("batch")
def bench_batch(rounds: int) -> list[tuple]:
    f = folders()
    many, one = f.baxters(50), f.baxters(1)
    t = alternate(
        {
            "50 files": batch_command(many, f.empty("out_many")),
            "1 file": batch_command(one, f.empty("out_one")),
        },
        rounds,
    )
    shown: dict = medians(t)
    # What each file costs once the process has started (the "≤ 8 ms a file").
    shown["per file after start-up (ms)"] = paired_difference(t, "50 files", "1 file") / 49 * 1e3
    return [("batch", paired_ratio(t, "50 files", "1 file"), shown)]


@job("check")
def bench_check(rounds: int) -> list[tuple]:
    f = folders()
    many, out = f.baxters(50), f.empty("out_checked")
    subprocess.run(batch_command(many, out), check=True, stdout=subprocess.DEVNULL)
    t = alternate(
        {
            "--check (50 files)": batch_command(many, out, "--check"),
            "write (50 files)": batch_command(many, f.empty("out_written")),
        },
        rounds,
    )
    return [("check", paired_ratio(t, "--check (50 files)", "write (50 files)"), medians(t))]


def chain_seconds(report: Path) -> float:
    """The seconds the tool spent on its one chain once the file was read and parsed (solve,
    verification, mass properties, export), from its --report: reading it includes the first
    import of yourdfpy, ~0.8 s varying by ±0.05 s, and does not depend on the samples."""
    (record,) = json.loads(report.read_text())["records"]
    t = record["timings"]
    return float(t["total"] - t["load"] - t["parse"])


@job("verify")
def bench_verify(rounds: int) -> list[tuple]:
    """The seconds that 100,000 configurations add to a conversion, over pinocchio's loop.

    Each round runs the conversion of one Baxter file with 100,000 and with 10 samples, as
    whole processes, and pinocchio's loop over the same 100,000 configurations. The tool's own
    clock around the chain's conversion once read and parsed (``chain_seconds``) gives the
    difference, as pinocchio's clock around its loop gives its time: a 60 ms signal, which two
    process times (~1.2 s each, varying by ±0.05 s from one start to the next) would bury. The
    processes' medians are shown beside it. Both clocks are wall-clock, with ``--cpu`` too (the
    tool's report times the wall): the processes' times follow ``--cpu``.
    """
    f = folders()
    one = f.baxters(1)
    reports = {n: f.root / f"verify-{n}.json" for n in (100_000, 10)}
    cmds = {
        f"{n} samples": batch_command(
            one, f.empty(f"out_verify_{n}"), "--samples", str(n), "--report", str(path)
        )
        for n, path in reports.items()
    }
    loop = [PY, "-c", PINOCCHIO_LOOP, "100000"]
    for cmd in cmds.values():
        wall(cmd)  # warm the file cache and the bytecode
    times: dict[str, list[float]] = {name: [] for name in cmds}
    inside: dict[int, list[float]] = {n: [] for n in reports}
    loops, ratios = [], []
    for _ in range(rounds):
        for (name, cmd), (n, path) in zip(cmds.items(), reports.items(), strict=True):
            times[name].append(wall(cmd))
            inside[n].append(chain_seconds(path))
        out = subprocess.run(loop, capture_output=True, text=True, check=True)
        loops.append(float(out.stdout.strip()))
        ratios.append((inside[100_000][-1] - inside[10][-1]) / loops[-1])
    shown: dict = medians(times)
    shown["chain, 100000 samples (tool's clock)"] = statistics.median(inside[100_000])
    shown["chain, 10 samples (tool's clock)"] = statistics.median(inside[10])
    shown["pinocchio loop"] = statistics.median(loops)
    rss_big = statistics.median(
        peak_rss_kb(TOOL + ["convert", "-f", "json", "-q", "--samples", "100000"]) for _ in range(3)
    )
    rss_small = statistics.median(
        peak_rss_kb(TOOL + ["convert", "-f", "json", "-q", "--samples", "10"]) for _ in range(3)
    )
    mem = {"100000 samples (KB)": rss_big, "10 samples (KB)": rss_small}
    return [("verify", statistics.median(ratios), shown), ("memory", rss_big / rss_small, mem)]


@job("config")
def bench_config(rounds: int) -> list[tuple]:
    f = folders()
    many = f.baxters(50)
    config = f.root / "models.toml"
    config.write_text(f'out_dir = "out_config"\nformats = ["json"]\n\n[[robot]]\ninput = "{many.name}"\n')
    t = alternate(
        {
            "--config (50 files)": TOOL + ["convert", "--config", str(config), "-q"],
            "batch (50 files)": batch_command(many, f.empty("out_batch_config")),
        },
        rounds,
    )
    return [("config", paired_ratio(t, "--config (50 files)", "batch (50 files)"), medians(t))]


@job("calibrate")
def bench_calibrate(rounds: int) -> list[tuple]:
    """benchmarks/calibrate.py's figures: seconds beyond a convert of the same chain."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import calibrate

    found = calibrate.measure(rounds)
    return [
        (f"calibrate-{poses}", beyond, detail)
        for poses, (_, beyond, _, detail) in zip(calibrate.TARGETS, found, strict=True)
    ]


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
    parser.add_argument(
        "--cpu",
        action="store_true",
        help="time CPU (user + system) instead of wall-clock: for a busy machine",
    )
    args = parser.parse_args(argv)
    rounds = max(5, args.rounds)
    CLOCK["mode"] = "cpu" if args.cpu else "wall"
    package = compile_package()
    clock = "CPU time" if args.cpu else "wall-clock"
    print(
        f"machine: {machine()}; {rounds} rounds, medians of {clock}; measuring {package} (bytecode compiled)"
    )
    results, missed = [], 0
    try:
        for name in args.only or list(BENCHMARKS):
            for key, ratio, detail in BENCHMARKS[name](rounds):
                target = TARGETS[key]
                ok = ratio <= target.limit  # every figure has its target: a miss exits 1
                missed += not ok
                shown = ", ".join(
                    f"{k} {v:.3f}" if isinstance(v, float) else f"{k} {v}" for k, v in detail.items()
                )
                verdict = "ok  " if ok else "MISS"
                print(f"{verdict} {ratio:6.3f} (target {target.shown()})  {target.label}  [{shown}]")
                results.append(
                    {
                        "key": key,
                        "benchmark": target.label,
                        "ratio": ratio,
                        "target": target.limit,
                        "unit": target.unit,
                        "ok": ok,
                        "detail": detail,
                    }
                )
    finally:
        if FOLDERS is not None:
            FOLDERS.cleanup()
    if args.json:
        Path(args.json).write_text(
            json.dumps(
                {"machine": machine(), "rounds": rounds, "commit": commit(), "results": results}, indent=2
            )
        )
    if missed:
        print(f"{missed} target(s) missed" + (" (--report-only: exit 0)" if args.report_only else ""))
    print(f"measured {commit()} on {time.strftime('%Y-%m-%d')}: docs/performance.md quotes the runs by both")
    return 1 if missed and not args.report_only else 0


def commit() -> str:
    """The measured checkout's commit (short hash, "+changes" if the tree differs from it)."""
    here = Path(__file__).resolve().parents[1]
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=here, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"], cwd=here, capture_output=True, text=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown commit"
    return head + ("+changes" if dirty else "")


if __name__ == "__main__":
    sys.exit(main())

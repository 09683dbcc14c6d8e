"""Where the time of one ``baxter-dh convert`` goes: imports, xacro, parsing, solving,
verification, dynamics, rendering, writing.

    python benchmarks/profile.py                 # this checkout, median of 7 fresh processes
    python benchmarks/profile.py --tree OTHER    # another checkout (e.g. an older commit)

Each round runs in a fresh interpreter (so imports are measured cold, as the CLI meets them)
with the stages timed by perf_counter. Prints milliseconds per stage, and the tool's share of
the dependencies' import time beside its target (under a sixth); exits 1 where it is missed
(0 with --report-only).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

from _bytecode import compile_package

STAGES = r"""
import gc, json, sys, time, io, os, tempfile
gc.set_threshold(20_000, 50, 100)  # as cli.main() sets it
t = time.perf_counter
marks = {}
s = t(); import numpy; marks["import numpy"] = t() - s
s = t(); import typer, rich; marks["import typer, rich"] = t() - s
# typer coerces option values through pydantic: a dependency's import, counted as one
s = t(); import pydantic; marks["import pydantic (typer's coercion)"] = t() - s
s = t(); import xacro; marks["import xacro"] = t() - s
s = t(); import yourdfpy; marks["import yourdfpy (trimesh)"] = t() - s
s = t()
from baxter_dh_cli import api, export
from baxter_dh_cli.model import chain as chain_mod, dh, verify
from baxter_dh_cli.source import load
from baxter_dh_cli import cli  # the CLI module itself, as the console script imports it
marks["import baxter_dh_cli"] = t() - s
s = t()
import typer.main
group = typer.main.get_command(cli.app)
parent = group.make_context("baxter-dh", ["convert"], resilient_parsing=True)
group.commands["convert"].make_context("convert", ["-f", "json"], parent=parent)
marks["options (typer)"] = t() - s
s = t(); source = load.load(); marks["read + xacro expansion"] = t() - s
s = t(); urdf = load.parse(source.urdf, source.label); marks["URDF check + yourdfpy parse"] = t() - s
s = t()
name, base, tip = api.select_chain(urdf)
# As convert does it: rounded angles made exact (the chain solved), the table as written
written, chain, rounding = api.solve_chain(urdf, base, tip)
from baxter_dh_cli.model import numbers
model = numbers.written(dh.solve(chain, "standard"))
marks["chain + DH solve"] = t() - s
s = t()
if rounding is None:
    report = verify.check(chain, model, samples=1000)
elif hasattr(verify, "check_each"):  # the distance from the URDF as written in the same pass
    report = verify.check_each([chain, written], model, samples=1000)[0]
else:  # (an older tree: a second pass for the distance)
    verify.check(written, model, samples=1000)
    report = verify.check(chain, model, samples=1000)
marks["verification (1000 + 1)"] = t() - s
s = t(); dyn = api.dynamics_of(urdf, chain, model); marks["mass properties"] = t() - s
conv = api.Conversion(source, chain, name, model, report, dyn)
s = t(); text = export.render(conv, "json"); marks["render JSON"] = t() - s
s = t()
from baxter_dh_cli.export import to_table as table
sys.stderr, stderr = io.StringIO(), sys.stderr
try:
    from baxter_dh_cli import messages
except ImportError:  # a tree from before messages.py: the summary went through rich
    from rich.console import Console
    console = Console(stderr=True, width=100)
    for item in table.renderables(conv):
        console.print(item)
else:
    messages.Stderr().lines(table.lines(conv))  # as into a pipe or a log: plain lines
sys.stderr = stderr
marks["summary (into a pipe)"] = t() - s
s = t()
from baxter_dh_cli import output
with tempfile.TemporaryDirectory() as tmp:
    output.write_atomic(os.path.join(tmp, "m.json"), text)
marks["write (atomic)"] = t() - s
print(json.dumps(marks))
"""


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tree", type=Path, default=Path(__file__).resolve().parents[1])
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument(
        "--report-only", action="store_true", help="exit 0 on a missed target (non-zero: a crash)"
    )
    args = parser.parse_args(argv)
    compile_package(cwd=args.tree)
    runs = []
    for _ in range(args.rounds):
        out = subprocess.run(
            [sys.executable, "-c", STAGES], capture_output=True, text=True, check=True, cwd=args.tree
        )
        runs.append(json.loads(out.stdout))
    print(f"tree: {args.tree}; median of {args.rounds} fresh processes, ms")
    total_deps = total_ours = 0.0
    for stage in runs[0]:
        ms = statistics.median(r[stage] for r in runs) * 1e3
        if stage.startswith("import") and "baxter" not in stage:
            total_deps += ms
        else:
            total_ours += ms
        print(f"  {stage:34s} {ms:8.1f}")
    print(f"  {'dependencies, imported':34s} {total_deps:8.1f}")
    share = total_ours / total_deps
    ok = share < 1 / 6  # issue 6: the tool's own work costs less than a sixth of its imports
    print(
        f"{'ok  ' if ok else 'MISS'} {'the tool, imports and work':33s} {total_ours:8.1f}  "
        f"({share:.2f} of the dependencies; target < 1/6)"
    )
    return 0 if ok or args.report_only else 1


if __name__ == "__main__":
    sys.exit(main())

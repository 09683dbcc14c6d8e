"""Regenerate every quoted output of the tool in docs/*.md, from the tool itself.

    python docs/make_docs.py          # rewrite the quoted blocks that changed
    python docs/make_docs.py --check  # exit 1, naming the stale blocks, when a quote is out of date

A quoted block sits between two markers, fences included:

    <!-- output:NAME (python docs/make_docs.py) -->
    ...
    <!-- /output -->

NAME is one of QUOTES below: each runs the CLI (in a temporary folder, so the command lines in
the files' headers are the ones shown), the exported scripts (the Robotics Toolbox for Python,
GNU Octave) and cuts the excerpt shown. tests/test_docs.py runs this into memory and fails when
a page differs. Needs the test extras (pip install '.[test]') and octave-cli.

A quote is current when it says what the tool prints, numbers aside only where they are float
noise (``same_but_noise``): Octave, numpy and the BLAS may print a residual of 1.59872e-11 on
one machine and 1.59801e-11 on another. A page is rewritten only when it is stale by that rule.
"""

from __future__ import annotations

import argparse
import functools
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

DOCS = Path(__file__).resolve().parent
REPO = DOCS.parent
BEGIN = re.compile(r"<!-- output:([\w.-]+) \(python docs/make_docs\.py\) -->\n")
END = "<!-- /output -->"
GAP = "..."


class Workspace:
    """A temporary folder where the worked examples' commands run, each once."""

    def __init__(self, folder: Path):
        self.folder = folder

    @functools.cache  # noqa: B019 - one workspace per run
    def run(self, *argv: str) -> subprocess.CompletedProcess:
        """``baxter-dh ARGV`` here; stdout and stderr as text, exit 0 required."""
        env = dict(os.environ, COLUMNS="100", NO_COLOR="1")
        env.pop("FORCE_COLOR", None)
        done = subprocess.run(
            [sys.executable, "-m", "baxter_dh_cli", *argv],
            cwd=self.folder,
            capture_output=True,
            text=True,
            env=env,
            timeout=600,
        )
        if done.returncode != 0:
            raise SystemExit(f"baxter-dh {' '.join(argv)} failed ({done.returncode}): {done.stderr}")
        return done

    def file(self, name: str) -> str:
        return (self.folder / name).read_text(encoding="utf-8")

    def command(self, argv: list[str], *, timeout=600) -> str:
        """Another program's stdout (the exported script run by its interpreter)."""
        done = subprocess.run(argv, cwd=self.folder, capture_output=True, text=True, timeout=timeout)
        if done.returncode != 0:
            raise SystemExit(f"{' '.join(argv)} failed ({done.returncode}): {done.stderr}")
        return done.stdout


def excerpt(text: str, ranges) -> str:
    """Lines of ``text`` cut by ``ranges``, joined by "...": each range is a start pattern and
    the patterns to pass in turn to its last line (none: the start line alone). Each range is
    looked for after the one before it; a pattern that is not found is an error (stale recipe)."""
    lines = text.splitlines()
    parts, at = [], 0
    for start, *ends in ranges:
        i = _find(lines, start, at)
        j = i
        for end in ends:
            j = _find(lines, end, j + 1)
        parts.append("\n".join(lines[i : j + 1]).rstrip())
        at = j + 1
    return f"\n{GAP}\n".join(parts)


def _find(lines: list[str], pattern: str, at: int) -> int:
    rx = re.compile(pattern)
    for k in range(at, len(lines)):
        if rx.search(lines[k]):
            return k
    raise SystemExit(f"make_docs: no line matches {pattern!r} after line {at}: update the recipe")


def fence(lang: str, body: str) -> str:
    return f"```{lang}\n{body.rstrip()}\n```\n"


def console(*steps: tuple[str, str]) -> str:
    """A console transcript: ``$ command`` and what it printed."""
    out = []
    for command, printed in steps:
        out.append(f"$ {command}")
        if printed.strip():
            out.append(printed.rstrip("\n"))
    return fence("console", "\n".join(out))


# --- docs/rtb-python.md -----------------------------------------------------------------------

RTB_PY = ("convert", "-f", "rtb-python", "--chain", "left", "-o", "baxter_left.py")


def rtb_python_convert(ws: Workspace) -> str:
    done = ws.run(*RTB_PY)
    return console(("pip install roboticstoolbox-python", ""), ("baxter-dh " + " ".join(RTB_PY), done.stderr))


def rtb_python_file(ws: Workspace) -> str:
    ws.run(*RTB_PY)
    text = ws.file("baxter_left.py")
    body = excerpt(
        text,
        [
            (r'^r"""', r"^verification: "),
            (r'^"""$', r"^left_s1 = RevoluteDH\(", r"^\)$"),
            (r"^base = SE3\(", r"^\)$"),
            (r"^# Gravity in the base link", r"^robot = DHRobot\(", r"^\)$"),
            (r"^self_check\(\)$",),
        ],
    )
    return fence("python", body)


def rtb_python_run(ws: Workspace) -> str:
    ws.run(*RTB_PY)
    printed = ws.command([sys.executable, "baxter_left.py"])
    return console(("python baxter_left.py", printed))


# --- docs/matlab.md ---------------------------------------------------------------------------

MATLAB = ("convert", "-f", "matlab", "--chain", "left", "-o", "baxter_left_fkine.m")
UNTUCK = "[-0.08 -1.0 -1.19 1.94 0.67 1.03 -0.50]"


def matlab_convert(ws: Workspace) -> str:
    done = ws.run(*MATLAB)
    return console(("baxter-dh " + " ".join(MATLAB), done.stderr))


def matlab_file(ws: Workspace) -> str:
    ws.run(*MATLAB)
    text = ws.file("baxter_left_fkine.m")
    body = excerpt(
        text,
        [
            (r"^function out = ", r"^%   verification: "),
            (r"^%   Mass properties", r"^$"),  # through the mass notes
            (r"^function \[dh, base, tool\] = model\(\)", r"^end$"),
            (r"^function \[m, r, I, g0\] = inertials\(\)", r"^m = \["),
        ],
    )
    return fence("matlab", body)


def octave() -> str:
    exe = shutil.which("octave-cli") or shutil.which("octave")
    if exe is None:
        raise SystemExit("make_docs: docs/matlab.md quotes GNU Octave: install octave-cli")
    return exe


def matlab_octave(ws: Workspace) -> str:
    ws.run(*MATLAB)
    steps = []
    for code in (
        f"q = {UNTUCK}; disp(baxter_left_fkine('rne', q, zeros(1, 7), zeros(1, 7)))",
        "baxter_left_fkine('selfcheck')",
    ):
        printed = ws.command([octave(), "--no-gui", "--norc", "--quiet", "--eval", code])
        steps.append((f'octave-cli --quiet --eval "{code}"', printed))
    return console(*steps)


# --- the other toolbox pages: the conversion as it prints, the LaTeX table -------------------


def transcript(*argv: str):
    """A quote of ``baxter-dh ARGV`` and what it prints (the summary, then ``wrote ...``)."""

    def make(ws: Workspace) -> str:
        return console(("baxter-dh " + " ".join(argv), ws.run(*argv).stderr))

    return make


RTB_M = ("convert", "--chain", "left", "-f", "rtb-matlab", "-o", "baxter_left.m")
RST = ("convert", "--chain", "left", "-f", "rst-matlab", "-o", "baxter_left_rst.m")
LATEX = ("convert", "--chain", "left", "-f", "latex", "-o", "baxter_left.tex")


def latex_file(ws: Workspace) -> str:
    ws.run(*LATEX)
    return fence("latex", excerpt(ws.file("baxter_left.tex"), [(r"^% standard DH", r"^\\end\{tabular\}")]))


# --- docs/calibration.md: from the example log to a calibrated .m file ------------------------

CAL_LOGS = ("baxter_left.csv", "baxter_left_held_out.csv")
CALIBRATE = (
    "calibrate", "--chain", "left", "--measured", "baxter_left.csv",
    "-o", "baxter_left_calibrated.m", "--urdf-out", "baxter_calibrated.urdf",
)  # fmt: skip
CALIBRATE_JSON = (
    "calibrate",
    "--chain",
    "left",
    "-m",
    "baxter_left.csv",
    "-q",
    "-o",
    "baxter_left_calibrated.json",
)
COMPARE_HELD_OUT = (
    "compare", "--chain", "left", "--dh", "baxter_left_calibrated.json",
    "--measured", "baxter_left_held_out.csv",
)  # fmt: skip


def _calibration_logs(ws: Workspace) -> None:
    for name in CAL_LOGS:
        shutil.copyfile(REPO / "fixtures" / "calibration" / name, ws.folder / name)


def calibrate_run(ws: Workspace) -> str:
    _calibration_logs(ws)
    printed = ws.run(*CALIBRATE).stderr
    # The verification's 1e-9 mm are the last bits of the fit's arithmetic: left out.
    shown = excerpt(printed, [(r"^calibrated from", r"^        0 "), (r"^dynamics: ", r"^wrote .*\.m ")])
    return console(("baxter-dh " + " ".join(CALIBRATE), shown))


def calibrate_json(ws: Workspace) -> str:
    import json

    _calibration_logs(ws)
    ws.run(*CALIBRATE_JSON)
    block = json.loads(ws.file("baxter_left_calibrated.json"))["calibration"]
    shown = _rounded(dict(block))  # 6 digits: the last ones are the arithmetic's
    shown["parameters"] = shown["parameters"][:3] + ["..."]
    shown["unidentifiable"] = shown["unidentifiable"][:2] + ["..."]
    from baxter_dh_cli.export.to_json import dumps

    text = dumps({"calibration": shown}).replace('"..."', "...")
    return fence("json", text)


def _rounded(value):
    if isinstance(value, float):
        return float(f"{value:.6g}")
    if isinstance(value, list):
        return [_rounded(v) for v in value]
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    return value


def calibrate_compare(ws: Workspace) -> str:
    _calibration_logs(ws)
    ws.run(*CALIBRATE_JSON)
    return console(("baxter-dh " + " ".join(COMPARE_HELD_OUT), ws.run(*COMPARE_HELD_OUT).stderr))


QUOTES = {
    "calibrate-run": ("calibration.md", calibrate_run),
    "calibrate-json": ("calibration.md", calibrate_json),
    "calibrate-compare": ("calibration.md", calibrate_compare),
    "rtb-matlab-convert": ("rtb-matlab.md", transcript(*RTB_M)),
    "rst-matlab-convert": ("rst-matlab.md", transcript(*RST)),
    "latex-convert": ("latex.md", transcript(*LATEX)),
    "latex-file": ("latex.md", latex_file),
    "rtb-python-convert": ("rtb-python.md", rtb_python_convert),
    "rtb-python-file": ("rtb-python.md", rtb_python_file),
    "rtb-python-run": ("rtb-python.md", rtb_python_run),
    "matlab-convert": ("matlab.md", matlab_convert),
    "matlab-file": ("matlab.md", matlab_file),
    "matlab-octave": ("matlab.md", matlab_octave),
}


# --- when a quote is current ------------------------------------------------------------------

_NUMBER = re.compile(r"(?<![\w.])([-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?)(?![\w.])")
RESIDUAL = 1e-9  # a residual below this, in its own unit (mm, mrad, m, rad, N m), is float noise
RELATIVE = 1e-12  # two numbers agreeing to 12 significant digits differ in float noise only


def same_number(a: str, b: str) -> bool:
    """Two printed numbers that differ only in float noise: equal, or both residuals below
    RESIDUAL (a verification's 4.61e-13 mm, a self-check's 1.59872e-11), or equal to RELATIVE
    (0.30000000000000004 and 0.3)."""
    x, y = float(a), float(b)
    if x == y or (abs(x) < RESIDUAL and abs(y) < RESIDUAL):
        return True
    return abs(x - y) <= RELATIVE * max(abs(x), abs(y))


def same_but_noise(old: str, new: str) -> bool:
    """Whether ``old`` and ``new`` say the same: the text between numbers exactly (white space
    too), the numbers by same_number."""
    a, b = _NUMBER.split(old), _NUMBER.split(new)
    if len(a) != len(b):
        return False
    # re.split with one group alternates text (even places) and numbers (odd places)
    return all(x == y if i % 2 == 0 else same_number(x, y) for i, (x, y) in enumerate(zip(a, b, strict=True)))


def stale(pages: dict[Path, tuple[str, str]]) -> list[Path]:
    """The pages whose quotes say something else than the tool prints today."""
    return [path for path, (text, updated) in pages.items() if not same_but_noise(text, updated)]


def splice(text: str, blocks: dict[str, str], page: str) -> str:
    """``text`` with every marked block replaced by its generated content."""
    out, at = [], 0
    for match in BEGIN.finditer(text):
        name = match.group(1)
        if name not in blocks:
            raise SystemExit(f"{page}: unknown quote {name!r} (make_docs.QUOTES)")
        end = text.index(END, match.end())
        out += [text[at : match.end()], blocks[name]]
        at = end
    out.append(text[at:])
    return "".join(out)


def render_all() -> dict[Path, tuple[str, str]]:
    """{page: (current text, regenerated text)} for every page with quotes."""
    with tempfile.TemporaryDirectory(prefix="baxter-dh-docs-") as tmp:
        ws = Workspace(Path(tmp))
        blocks = {name: make(ws) for name, (_, make) in QUOTES.items()}
    pages = {}
    for page in sorted({page for page, _ in QUOTES.values()}):
        path = DOCS / page
        text = path.read_text(encoding="utf-8")
        mine = {name: blocks[name] for name, (p, _) in QUOTES.items() if p == page}
        found = set(BEGIN.findall(text))
        if found != set(mine):
            raise SystemExit(
                f"{page}: quotes {sorted(found)} in the page, {sorted(mine)} in make_docs.QUOTES"
            )
        pages[path] = (text, splice(text, mine, page))
    return pages


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only compare; exit 1 if a page is stale")
    opts = parser.parse_args(argv)
    pages = render_all()
    out_of_date = stale(pages)
    for path in out_of_date:
        if opts.check:
            print(f"{path.relative_to(REPO)}: quoted output is stale; run python docs/make_docs.py")
        else:
            path.write_text(pages[path][1], encoding="utf-8")
            print(f"updated {path.relative_to(REPO)}")
    return 1 if (opts.check and out_of_date) else 0


if __name__ == "__main__":
    raise SystemExit(main())

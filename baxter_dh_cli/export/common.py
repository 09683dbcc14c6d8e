"""Number and angle formatting shared by the exporters, and the provenance they print."""

from __future__ import annotations

import math
import shlex
import sys

from baxter_dh_cli import __version__
from baxter_dh_cli.errors import DHError

# One DH link as the exporters' comments spell it.
FORMULA = {
    "standard": "Rz(theta) Tz(d) Tx(a) Rx(alpha)",
    "modified": "Rx(alpha) Tx(a) Rz(theta) Tz(d)",
}


def exact(value: float) -> str:
    """Shortest text that reads back to the same float."""
    value = float(value)
    return "0" if value == 0 else repr(value)


# Multiples of pi a script spells exactly: k*pi/m evaluates to the same double as Python's
# k * math.pi / m (the same IEEE operations in the same order), so the text stays exact.
PI_FRACTIONS = [(k, m) for m in (1, 2, 3, 4, 6, 12) for k in range(-12, 13) if k and math.gcd(k, m) == 1]


def with_pi(value: float, pi: str = "pi") -> str:
    """Script text that evaluates to exactly ``value``: 'pi/2', '-pi', '0.27035' (``pi``: its name)."""
    value = float(value)
    for k, m in PI_FRACTIONS:
        if value == k * math.pi / m:
            head = {1: pi, -1: f"-{pi}"}.get(k, f"{k}*{pi}")
            return head if m == 1 else f"{head}/{m}"
    return exact(value)


def short_number(value: float) -> str:
    """A short number for messages and comments: 1e-9, not 1e-09."""
    return f"{value:g}".replace("e-0", "e-").replace("e+0", "e+")


def length(value: float, digits: int = 9) -> str:
    """A length in metres rounded for display (tables, Markdown, LaTeX): to the nanometre by
    default; the exact values are in the JSON, CSV and scripts."""
    value = round(float(value), digits)
    if value == 0:
        return "0"
    return f"{value:.{digits}f}".rstrip("0").rstrip(".")


def degrees(angle: float) -> str:
    """An angle in degrees for display: 90°, -90°, 12.3456°."""
    deg = math.degrees(angle)
    rounded = round(deg, 6)
    if rounded == 0:
        return "0°"
    text = f"{rounded:.6f}".rstrip("0").rstrip(".")
    return f"{text}°"


def masters(model) -> dict[str, int]:
    """joint -> its row number (1-based): the q a mimic row follows is its master's."""
    return {row.joint: i for i, row in enumerate(model.rows, start=1)}


def driven(row, index: int, rows: dict[str, int] | None = None) -> tuple[str, float]:
    """(the variable's text, the constant added to it) of a row: ('q2', offset), or for a
    mimic row its master's q with the coupling ('q7', 0.869 + offset; '-0.5*q7', ...)."""
    if row.mimic is None or rows is None or row.mimic.joint not in rows:
        return f"q{index}", row.offset
    q, m = f"q{rows[row.mimic.joint]}", row.mimic.multiplier
    text = q if m == 1 else f"-{q}" if m == -1 else f"{m:g}*{q}"
    return text, row.mimic.offset + row.offset


def variable(row, index: int, rows: dict[str, int] | None = None) -> tuple[str, str]:
    """(theta, d) as shown in a DH table: 'q2 + 90°' for the joint's variable; a mimic row
    shows its master's: 'q7 + 49.8°' (``rows``: ``masters(model)``)."""
    q, constant = driven(row, index, rows)
    shown = degrees(abs(constant)) if row.type == "revolute" else length(abs(constant))
    if shown not in ("0°", "0"):
        sign = "-" if constant < 0 else "+"
        q = f"{q} {sign} {shown}"
    if row.type == "revolute":
        return q, length(row.d)
    return degrees(row.theta), q


def qlim(row) -> str:
    if row.qlim is None:
        return "none"
    lo, hi = row.qlim
    return f"[{length(lo, 6)}, {length(hi, 6)}]"


def command_line() -> str:
    """The command that made this output, as typed (best effort)."""
    argv = ["baxter-dh", *sys.argv[1:]] if sys.argv else ["baxter-dh"]
    return " ".join(shlex.quote(a) for a in argv)


# The keys of the header block every script and LaTeX file carries, in its order (provenance());
# --check (analysis/drift.py) recognises the block by them, at its place: those in
# HEADER_PROVENANCE record how the file was made, the others (robot, chain, ...) its model.
HEADER_KEYS = (
    "generator",
    "source",
    "sha256",
    "xacro args",
    "robot",
    "chain",
    "convention",
    "units",
    "command",
    "verification",
)
HEADER_PROVENANCE = ("generator", "source", "sha256", "xacro args", "command", "verification")


def provenance(conv, command: str | None = None) -> list[tuple[str, str]]:
    """(key, value) lines every script header carries, keys as in HEADER_KEYS."""
    src = conv.source
    args = " ".join(f"{k}:={v}" for k, v in sorted(src.args.items())) or "(none)"
    rep = conv.report
    if rep is None:
        verdict = "not verified"
    else:
        verdict = (
            f"{'passed' if rep.passed else 'FAILED'}: max {rep.max_position_mm:.3g} mm, "
            f"{rep.max_orientation_mrad:.3g} mrad over {rep.samples} random configurations "
            f"and the zero pose (seed {rep.seed})"
        )
    return [
        ("generator", f"baxter-dh {__version__}"),
        ("source", src.label),
        ("sha256", src.sha256),
        ("xacro args", args),
        ("robot", conv.model.robot),
        (
            "chain",
            f"{conv.model.base_link} -> {conv.model.tip_link}"
            + (f" ({conv.chain_name})" if conv.chain_name else ""),
        ),
        ("convention", conv.model.convention),
        ("units", "metres, radians"),
        ("command", command or command_line()),
        ("verification", verdict),
    ]


def matrix_rows(t, digits: int = 6) -> list[str]:
    """Rows of a 4x4 matrix as aligned text, lengths rounded for display."""
    cells = [[length(v, digits) for v in row] for row in t]
    width = max(len(c) for row in cells for c in row)
    return ["  ".join(c.rjust(width) for c in row) for row in cells]


def refuse_mimic(model, fmt: str) -> None:
    """One-line DHError for a mimic row: the MATLAB toolboxes give every joint its own variable."""
    for row in model.rows:
        if row.mimic is not None:
            raise DHError(
                f"{fmt}: joint '{row.joint}' mimics '{row.mimic.joint}' "
                f"(q = {row.mimic.multiplier:g}*q[{row.mimic.joint}] + {row.mimic.offset:g}), a coupling "
                f"the toolbox cannot express; export a chain without it (--base/--tip) or use -f matlab/json"
            )

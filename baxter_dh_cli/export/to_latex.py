"""LaTeX: the DH table as a caption-free booktabs ``tabular``, ready for ``\\input``.

Angles that are multiples of pi/12 (within ANGLE_TOL) are written as fractions of \\pi, other
angles in radians to ~6 significant digits; lengths in metres, rounded for display (exact
values are in the JSON, CSV and scripts). Needs ``\\usepackage{booktabs}``.
"""

from __future__ import annotations

import math
from fractions import Fraction

from baxter_dh_cli.export import common
from baxter_dh_cli.export.escape import latex_comment, latex_text

# An angle this close to a multiple of pi/12 is shown as that multiple. The DH solver keeps
# the file's numbers (1.57079632679 is 2e-12 from pi/2), so display must not show the gap.
ANGLE_TOL = 1e-9
HEADER = (
    r"$i$",
    "joint",
    r"$\theta_i$ (rad)",
    r"$d_i$ (m)",
    r"$a_i$ (m)",
    r"$\alpha_i$ (rad)",
    r"$q_i$ range",
)


def escape(text: str) -> str:
    """Text that prints literally in text mode (escape.latex_text)."""
    return latex_text(text)


def angle(value: float) -> str:
    """Math-mode text of an angle: '0', '\\pi/2', '-2\\pi/3', '0.785398'."""
    twelfths = round(value / (math.pi / 12))
    if abs(value - twelfths * math.pi / 12) <= ANGLE_TOL:
        if twelfths == 0:
            return "0"
        f = Fraction(twelfths, 12)
        sign = "-" if f < 0 else ""
        num = "" if abs(f.numerator) == 1 else str(abs(f.numerator))
        return f"{sign}{num}\\pi" + ("" if f.denominator == 1 else f"/{f.denominator}")
    return f"{value:.6g}"


def length(value: float) -> str:
    return common.length(value)


def _with_variable(i: int, offset: str, scale: float = 1.0) -> str:
    """'q_2', 'q_2 + \\pi/2', 'q_3 - 0.1', 'q_{12}', '-0.5\\,q_7' (``scale``: a mimic's multiplier)."""
    q = f"q_{i}" if i < 10 else f"q_{{{i}}}"
    if scale != 1:
        q = f"-{q}" if scale == -1 else f"{scale:g}\\,{q}"
    if offset == "0":
        return q
    if offset.startswith("-"):
        return f"{q} - {offset[1:]}"
    return f"{q} + {offset}"


def cells(row, i: int, rows: dict[str, int] | None = None) -> tuple[str, ...]:
    """One table row's cells (math mode where needed); a mimic row shows its master's q
    (``rows``: common.masters)."""
    q, scale, constant = i, 1.0, row.offset
    if row.mimic is not None and rows is not None and row.mimic.joint in rows:
        q, scale, constant = rows[row.mimic.joint], row.mimic.multiplier, row.mimic.offset + row.offset
    if row.type == "revolute":
        theta = angle(row.theta + constant)
        theta, d = _with_variable(q, theta, scale), length(row.d)
    else:
        theta, d = angle(row.theta), _with_variable(q, length(row.d + constant), scale)
    joint = escape(row.joint)
    if row.mimic is not None:
        joint += f" (mimic {escape(row.mimic.joint)})"
    if row.qlim is None:
        qlim = "none"
    else:
        qlim = f"$[{angle(row.qlim[0]) if row.type == 'revolute' else length(row.qlim[0])},\\ "
        qlim += f"{angle(row.qlim[1]) if row.type == 'revolute' else length(row.qlim[1])}]$"
    return (
        str(i),
        joint,
        f"${theta}$",
        f"${d}$",
        f"${length(row.a)}$",
        f"${angle(row.alpha)}$",
        qlim,
    )


def render(conv, command: str | None = None) -> str:
    model = conv.model
    lines = [f"% {key}: {latex_comment(value)}" for key, value in common.provenance(conv, command)]
    lines += [
        f"% note: {latex_comment(n)}" for n in getattr(conv, "notices", ())
    ]  # rounded angles made exact
    link = common.FORMULA[model.convention]
    lines += [
        f"% {model.convention} DH, link i = {link}; FK = base * A_1(q_1) ... A_n(q_n) * tool",
        "% needs \\usepackage{booktabs}",
        r"\begin{tabular}{rlccccc}",
        r"\toprule",
        " & ".join(HEADER) + r" \\",
        r"\midrule",
    ]
    numbers = common.masters(model)
    lines += [" & ".join(cells(row, i, numbers)) + r" \\" for i, row in enumerate(model.rows, start=1)]
    lines += [r"\bottomrule", r"\end{tabular}"]
    return "\n".join(lines) + "\n"

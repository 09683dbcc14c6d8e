"""The DH table as a person at a terminal reads it (also the stderr summary of ``convert``).

Laid out here as aligned text with box-drawing lines and a few styled spans, printed through
rich: a rich ``Table`` would look the same but costs ~50 ms per run to lay out, more than the
whole conversion.
"""

from __future__ import annotations

from baxter_dh_cli.export import common
from baxter_dh_cli.export.escape import one_line
from baxter_dh_cli.export.to_markdown import HEADER, table_rows

RIGHT = (0, 3, 4)  # i, d and a are right-aligned


def title(model, chain_name=None) -> str:
    name = f"{model.robot} {chain_name}" if chain_name else model.robot
    chain = f"{one_line(model.base_link)} -> {one_line(model.tip_link)}"
    return f"{one_line(name)}: {chain} ({model.convention} DH)"


# Where a table is wider than the terminal, these columns wrap inside their cells, in this order
# (qlim at its comma, then the joint names, then theta), never narrower than these widths.
WRAP = ((6, 9), (1, 8), (2, 6))


def _pieces(text: str, width: int) -> list[str]:
    """A cell's text in lines of at most ``width``: at spaces where it can, else cut."""
    import textwrap

    return textwrap.wrap(text, width, break_on_hyphens=False) or [""]


def _fit(header, rows, width: int | None) -> list[int]:
    widths = [max(len(str(c)) for c in column) for column in zip(header, *rows, strict=True)]
    if width is None:
        return widths
    excess = sum(widths) + 3 * len(widths) + 1 - width
    for column, least in WRAP:
        while excess > 0 and column < len(widths):
            words = [w for c in (header[column], *(r[column] for r in rows)) for w in str(c).split()]
            floor = max(least, len(str(header[column])), *(len(w) for w in words if column == 6))
            if widths[column] <= floor:
                break
            widths[column] -= 1
            excess -= 1
    return widths


def grid(header, rows, right=(), width: int | None = None) -> list[str]:
    """A boxed text table: the header line, a rule, the rows (each cell padded to its column).

    ``width``: the terminal's; a wider table wraps its qlim, joint and theta cells (``WRAP``)
    over several lines, so no line is longer than the terminal (where that can be done).
    """
    widths = _fit(header, rows, width)

    def line(cells):
        split = [_pieces(str(c), w) for c, w in zip(cells, widths, strict=True)]
        out = []
        for k in range(max(len(p) for p in split)):
            padded = [
                (p[k] if k < len(p) else "").rjust(w) if i in right else (p[k] if k < len(p) else "").ljust(w)
                for i, (p, w) in enumerate(zip(split, widths, strict=True))
            ]
            out.append("│ " + " │ ".join(padded) + " │")
        return out

    def rule(left, mid, end):
        return left + mid.join("─" * (w + 2) for w in widths) + end

    return (
        [rule("┌", "┬", "┐"), *line(header), rule("├", "┼", "┤")]
        + [s for r in rows for s in line(r)]
        + [rule("└", "┴", "┘")]
    )


def side_by_side(left: list[str], right: list[str], gap: int = 3, width: int | None = None) -> list[str]:
    """Two blocks of lines next to each other, or one above the other where ``width`` is short."""
    wide = max(len(s) for s in left)
    if width is not None and wide + gap + max(len(s) for s in right) > width:
        return [*left, *right]
    return [a.ljust(wide + gap) + b for a, b in zip(left, right, strict=True)]


def lines(conv, verbose: bool = False, width: int | None = None) -> list[tuple[str, str | None]]:
    """(text, style) lines of the summary: title, table, base and tool, verification, notes.

    The joints off the chain whose links are merged into a body are one line, each of them
    one line with ``verbose``. ``width``: the terminal's, which the table and matrices fit
    (the text lines are wrapped at words by the console)."""
    model = conv.model
    out: list[tuple[str, str | None]] = [(title(model, conv.chain_name), "bold")]
    table = grid(HEADER, table_rows(model), RIGHT, width)
    head = table.index(next(s for s in table if s.startswith("├")))
    out += [(table[0], None)] + [(s, "bold") for s in table[1:head]] + [(s, None) for s in table[head:]]
    heads = [
        f"base ({one_line(model.base_link)} -> frame 0)",
        f"tool (frame {len(model.rows)} -> {one_line(model.tip_link)})",
    ]
    if getattr(conv, "calibration", None) is not None:  # calibrate: tracker -> ... -> marker
        heads = ["base (measurement frame -> frame 0)", f"tool (frame {len(model.rows)} -> measured frame)"]
    base, tool = common.matrix_rows(model.base), common.matrix_rows(model.tool)
    wide = max(len(heads[0]), *(len(s) for s in base))
    out += [(s, None) for s in side_by_side([heads[0].ljust(wide)] + base, [heads[1]] + tool, width=width)]
    rep = conv.report
    if rep is not None:
        verdict, style = ("verified", "green") if rep.passed else ("FAILED", "bold red")
        out.append(
            (
                f"{verdict} on the zero pose + {rep.samples} random configurations: "
                f"position max {rep.max_position_mm:.3g} mm, mean {rep.mean_position_mm:.3g} mm; "
                f"orientation max {rep.max_orientation_mrad:.3g} mrad, "
                f"mean {rep.mean_orientation_mrad:.3g} mrad",
                style,
            )
        )
    for notice in getattr(conv, "notices", ()):  # rounded angles made exact (the JSON's idealisation)
        out.append((notice, None))
    dyn = getattr(conv, "dynamics", None)
    if dyn is not None:
        if dyn.bodies.massless:
            out.append(
                ("massless (no <inertial>): " + ", ".join(one_line(n) for n in dyn.bodies.massless), None)
            )
        merged = [n for n in dyn.bodies.notes if "is not on the chain" in n]
        if merged and not verbose:
            out.append(
                (
                    f"dynamics: {len(merged)} moving joints off the chain are held still, the links below "
                    f"them merged into the bodies they hang from (--verbose lists them)",
                    None,
                )
            )
        for note in dyn.bodies.notes:
            if verbose or note not in merged:
                out.append((f"dynamics: {one_line(note)}", None))
        if dyn.report is not None:
            r = dyn.report
            verdict, style = ("dynamics verified", "green") if r.passed else ("dynamics FAILED", "bold red")
            gravity = ", ".join(f"{v:g}" for v in r.gravity)
            out.append(
                (
                    f"{verdict} on {r.samples} + 1 states (q, qd, qdd): torques max {r.max_torque:.3g} N·m, "
                    f"mean {r.mean_torque:.3g} N·m (gravity {gravity} in the base)",
                    style,
                )
            )
    return out


def renderables(conv, width: int | None = None):
    """The summary as rich Text objects (styled on a terminal, plain elsewhere), the table
    fitted to ``width``."""
    from rich.text import Text

    return [Text(text, style=style or "") for text, style in lines(conv, width=width)]


def render(conv, command: str | None = None) -> str:
    """Plain text of the same table (for -f table into a pipe or file), read at a terminal:
    every line through the terminal escaping."""
    from baxter_dh_cli.messages import printable

    return "\n".join(printable(text) for text, _ in lines(conv)) + "\n"

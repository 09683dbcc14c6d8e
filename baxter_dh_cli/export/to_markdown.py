"""Markdown: the DH table as roboticists read it, plus base and tool."""

from __future__ import annotations

from baxter_dh_cli.export import common
from baxter_dh_cli.export.escape import markdown_text, one_line


def table_rows(model, text=one_line) -> list[tuple[str, ...]]:
    """(i, joint, θ, d, a, α, qlim) strings for each row; ``text`` writes the names (for the
    destination: markdown_text here, one_line on a terminal or in a text file)."""
    rows, numbers = [], common.masters(model)
    for i, row in enumerate(model.rows, start=1):
        theta, d = common.variable(row, i, numbers)
        joint = text(row.joint) + (f" (mimic {text(row.mimic.joint)})" if row.mimic else "")
        rows.append(
            (str(i), joint, theta, d, common.length(row.a), common.degrees(row.alpha), common.qlim(row))
        )
    return rows


HEADER = ("i", "joint", "θ", "d (m)", "a (m)", "α", "qlim (rad)")


def matrix_lines(t) -> list[str]:
    return common.matrix_rows(t, 9)


def render(conv, command: str | None = None) -> str:
    model = conv.model
    lines = [
        f"# {markdown_text(model.robot)}: {markdown_text(model.base_link)} -> "
        f"{markdown_text(model.tip_link)} ({model.convention} DH)",
        "",
        "| " + " | ".join(HEADER) + " |",
        "|" + "|".join("---" for _ in HEADER) + "|",
    ]
    lines += ["| " + " | ".join(r) + " |" for r in table_rows(model, markdown_text)]
    link = "Rz(θ)·Tz(d)·Tx(a)·Rx(α)" if model.convention == "standard" else "Rx(α)·Tx(a)·Rz(θ)·Tz(d)"
    lines += ["", f"Link i = {link}; FK = base · A1(q1) ··· An(qn) · tool.", ""]
    for name, t in (("base", model.base), ("tool", model.tool)):
        lines += [
            f"{name} ({markdown_text(model.base_link)} -> frame 0)"
            if name == "base"
            else f"{name} (frame {len(model.rows)} -> {markdown_text(model.tip_link)})",
            "",
            "```",
        ]
        lines += matrix_lines(t)
        lines += ["```", ""]
    rep = conv.report
    if rep is not None:
        lines.append(
            f"Verified against the URDF on the zero pose and {rep.samples} random configurations: "
            f"max {rep.max_position_mm:.3g} mm, {rep.max_orientation_mrad:.3g} mrad "
            f"(mean {rep.mean_position_mm:.3g} mm, {rep.mean_orientation_mrad:.3g} mrad)."
        )
        lines.append("")
    for notice in getattr(conv, "notices", ()):  # rounded angles made exact: said where it is read
        lines += [f"Note: {markdown_text(notice)}.", ""]
    return "\n".join(lines)

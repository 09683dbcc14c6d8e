"""Reproduce docs/paper.md: its figures (docs/figures/*.png) and its numbers.

    python docs/make_figures.py          # write the figures and the numbers block of docs/paper.md
    python docs/make_figures.py --check  # recompute the numbers only; exit 1 if paper.md differs

Everything is computed with the library on the bundled Baxter description (default xacro args:
electric grippers, left extended_narrow, right standard_narrow), with the same defaults as
``baxter-dh compare`` (1000 random configurations, seed 0; tuck-untuck with 50 steps a segment).
Needs matplotlib for the figures (pip install '.[plot]').
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from pathlib import Path

import numpy as np

from baxter_dh_cli.analysis import compare, plot, trajectory
from baxter_dh_cli.model import kinematics
from baxter_dh_cli.tables import references

DOCS = Path(__file__).resolve().parent
FIGURES = DOCS / "figures"
PAPER_MD = DOCS / "paper.md"
BEGIN, END = "<!-- numbers:begin (docs/make_figures.py) -->", "<!-- numbers:end -->"
SIDES = ("left", "right")
SAMPLES, SEED, STEPS = 1000, 0, 50
# Hand -> gripper z of the gripper variants (reference README); d7 = 0.115975 + 0.11355 + this.
VARIANTS = (
    ("no gripper (null_gripper, kinetic-devel `*_electric_gripper:=false`)", 0.0),
    ("committed `baxter.urdf` (deprecated)", 0.025),
    ("pneumatic gripper macro", 0.08),
    ("electric, standard_narrow fingers (bundled right arm)", 0.025 + 0.095),
    ("electric, extended_narrow fingers (bundled left arm)", 0.025 + 0.1327),
)


def fmt(values, digits=2) -> str:
    return "[" + ", ".join(f"{v:.{digits}f}".replace("-0.00", "0.00") for v in values) + "]"


def setups():
    return {side: compare.setup(chain=side) for side in SIDES}


def with_d7(model, d7):
    rows = list(model.rows)
    rows[-1] = dataclasses.replace(rows[-1], d=d7)
    return dataclasses.replace(model, rows=tuple(rows))


def _m(value: float) -> str:
    return f"{round(value, 9) + 0.0:g}"


def _mm(value: float) -> str:
    return "0" if abs(value) < 1e-9 else f"{value * 1e3:+.3f}"


def table_1(s) -> list[str]:
    paper = {side: references.get("paper", side) for side in SIDES}
    derived = {side: s[side].derived for side in SIDES}
    out = [
        "| i | θ | paper d (m) | URDF d (m) | d: paper − URDF (mm) | paper a (m) | URDF a (m) | α |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for i, (p, u) in enumerate(zip(paper["left"].rows, derived["left"].rows, strict=True)):
        theta = f"q{i + 1}" + (" + π/2" if abs(u.offset) > 1e-9 else "")
        alpha = {-1: "−π/2", 1: "π/2", 0: "0"}[round(u.alpha / (math.pi / 2))]
        # The URDF's π/2 is 1.57079632679, so some zeros come out as 5e-13 m: shown to 1e-9 m.
        ud, ua, diff = _m(u.d), _m(u.a), _mm(p.d - u.d)
        pd = f"{p.d:g}"
        if i == 6:
            right_p, right_u = paper["right"].rows[6].d, derived["right"].rows[6].d
            pd += f" (right {right_p:g})"
            ud += f" (right {_m(right_u)})"
            diff += f" (right {_mm(right_p - right_u)})"
        out.append(f"| {i + 1} | {theta} | {pd} | {ud} | {diff} | {p.a:g} | {ua} | {alpha} |")
    b = derived["left"].base[:3, 3]
    out.append("")
    out.append("Frame 0 (the base of each reading, compared with the URDF's frame 0):")
    out.append("")
    out.append(
        f"- `paper`: Tx(0.056)·Tz(0.011) in the arm mount; the URDF has "
        f"T({b[0]:g}, {b[1]:g}, {b[2]:g}) there: {np.linalg.norm(b - (0.056, 0, 0.011)) * 1e3:.3f} mm apart."
    )
    for name in ("paper-literal", "rtb"):
        for side in SIDES:
            ref = references.get(name, side)
            urdf0 = (
                compare.fixed_transform(s[side].urdf, "base", s[side].chain.base_link) @ derived[side].base
            )
            delta = (ref.base[:3, 3] - urdf0[:3, 3]) * 1e3
            out.append(
                f"- `{name}` {side}: frame 0 in `base` at {fmt(ref.base[:3, 3] * 1e3, 3)} mm, the URDF's at "
                f"{fmt(urdf0[:3, 3] * 1e3, 3)} mm: Δ = {fmt(delta, 3)} mm, "
                f"{np.linalg.norm(delta):.3f} mm apart."
            )
    return out


def compare_rows(s) -> tuple[list[str], dict]:
    out = [
        "| `--dh` | arm | configurations | max \\|Δ\\| [x y z mm, roll pitch yaw mrad] "
        "| mean Δ [same] | largest distance (mm) |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    results = {}
    for name in ("paper", "paper-literal", "rtb"):
        for side in SIDES:
            for kind in ("random", "tuck-untuck"):
                q, info = compare.configurations(s[side], kind, SAMPLES, SEED, STEPS)
                r = compare.run(s[side], name, q=q, configurations_info=info, frame="base")
                results[name, side, kind] = r
                d = r.document()
                where = f"{SAMPLES} random" if kind == "random" else f"tuck-untuck ({r.samples})"
                out.append(
                    f"| {name} | {side} | {where} | {fmt(d['max'])} | {fmt(d['mean'])} | "
                    f"{d['max_position_mm']:.2f} |"
                )
    return out, results


def rounding_rows(s) -> list[str]:
    out = [
        "| arm | configurations | max \\|Δ\\| [x y z mm, roll pitch yaw mrad] | mean Δ [same] "
        "| largest distance (mm) |",
        "| --- | --- | --- | --- | --- |",
    ]
    for side in SIDES:
        table = with_d7(references.get("paper", side), s[side].derived.rows[-1].d)
        for kind in ("random", "tuck-untuck"):
            q, info = compare.configurations(s[side], kind, SAMPLES, SEED, STEPS)
            d = compare.run(s[side], table, q=q, configurations_info=info, frame="base").document()
            where = f"{SAMPLES} random" if kind == "random" else f"tuck-untuck ({len(q)})"
            out.append(
                f"| {side} | {where} | {fmt(d['max'])} | {fmt(d['mean'])} | {d['max_position_mm']:.2f} |"
            )
    return out


def variant_rows(s) -> list[str]:
    """The paper's table against each gripper variant's exact table (a pure +z tool: same FK as its URDF)."""
    out = [
        "| gripper variant | hand → gripper z (m) | URDF d7 (m) | paper − URDF d7, left / right (mm) "
        "| largest distance, left / right (mm) |",
        "| --- | --- | --- | --- | --- |",
    ]
    for label, z in VARIANTS:
        d7 = 0.115975 + 0.11355 + z
        cells = []
        for side in SIDES:
            q = trajectory.random(s[side].chain, SAMPLES, SEED)
            exact = with_d7(s[side].derived, d7)
            paper = references.get("paper", side)
            reference = kinematics.dh_fk(exact, q)
            model = kinematics.dh_fk(paper, q)
            cells.append(
                (
                    (paper.rows[-1].d - d7) * 1e3,
                    np.linalg.norm(model[:, :3, 3] - reference[:, :3, 3], axis=-1).max() * 1e3,
                )
            )
        (dl, ml), (dr, mr) = cells
        out.append(f"| {label} | {z:.4f} | {d7:.6f} | {dl:+.3f} / {dr:+.3f} | {ml:.2f} / {mr:.2f} |")
    return out


def numbers(s) -> tuple[str, dict]:
    compared, results = compare_rows(s)
    parts = [
        BEGIN,
        "",
        "### Table 1 beside the table derived from the URDF (left arm; the right differs in d7 only)",
        "",
        *table_1(s),
        "",
        "### `compare` against the URDF (poses of `<arm>_gripper` in `base`, formula (5): table − URDF)",
        "",
        *compared,
        "",
        "### The paper's rounding alone (Table 1 with the URDF's d7)",
        "",
        *rounding_rows(s),
        "",
        "### The paper's d7 against the gripper variants",
        "",
        *variant_rows(s),
        "",
        END,
    ]
    return "\n".join(parts) + "\n", results


def splice(text: str, block: str) -> str:
    if BEGIN not in text or END not in text:
        raise SystemExit(f"{PAPER_MD}: the markers {BEGIN} ... {END} are missing")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return head + block.rstrip("\n") + tail


def figures(s, results) -> list[Path]:
    FIGURES.mkdir(exist_ok=True)
    written = []
    left = s["left"]
    for name, model, label in (
        ("pose_left_untuck.png", left.derived, "standard DH (derived)"),
        ("pose_left_untuck_paper.png", references.get("paper", "left"), "paper Table 1"),
    ):
        q = trajectory.baxter_pose("untuck", left.chain.variables, "left")
        placement = compare.fixed_transform(left.urdf, left.chain.base_link, model.base_link)
        path = FIGURES / name
        plot.pose(
            left.chain,
            model,
            left.chain.expand(q),
            path,
            title=f"baxter left: left_arm_mount → left_gripper, {label} vs URDF, q = untuck",
            placement=placement,
            model_label=label,
        )
        written.append(path)
    # Both arms in one figure, from base, seen from the front left (plot --chain left --chain right)
    both = []
    for side in SIDES:
        chain = s[side].chain
        q = trajectory.baxter_pose("untuck", chain.variables, side)
        base = compare.fixed_transform(s[side].urdf, "base", chain.base_link)
        both.append(
            plot.Drawing(chain, s[side].derived, chain.expand(q), model_label="standard DH", base=base)
        )
    path = FIGURES / "pose_arms_untuck.png"
    plot.poses(
        both,
        path,
        title="baxter left + right: 2 chains from base, standard DH vs URDF, q = untuck",
        view=(20, -130),
    )
    written.append(path)
    for name, side in (("paper", "left"), ("paper", "right"), ("rtb", "left")):
        path = FIGURES / f"trajectory_{side}_{name}.png"
        plot.trajectory(results[name, side, "tuck-untuck"], path)
        written.append(path)
    return written


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only check the numbers block of docs/paper.md")
    opts = parser.parse_args(argv)
    s = setups()
    block, results = numbers(s)
    text = PAPER_MD.read_text(encoding="utf-8")
    updated = splice(text, block)
    if opts.check:
        if updated != text:
            print(
                f"{PAPER_MD}: the numbers differ from what the code computes; run python docs/make_figures.py"
            )
            return 1
        print(f"{PAPER_MD}: numbers up to date")
        return 0
    sys.stdout.write(block)
    if updated != text:
        PAPER_MD.write_text(updated, encoding="utf-8")
        print(f"updated {PAPER_MD}")
    for path in figures(s, results):
        print(f"wrote {path.relative_to(DOCS.parent)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""Rounded angles recognised: pi/2 written 1.5708, 1.570796325 or -1.5707963, pi as 3.141592653.

The default table is the idealised one (the geometry the author meant), said in one line per
kind naming the joints; ``--exact`` keeps the file as written (today's table: joint placement,
exact). Over every chain of the real descriptions test_real_robots.py reads, no default table
has |d| or |a| above 10x the chain's extent, and each verifies, its distance from the URDF as
written within idealise.bound.
"""

from __future__ import annotations

import functools

import pytest
from hypothesis import given
from hypothesis import strategies as st
from paths import FIXTURES
from test_real_robots import RTB_PACKAGES, chains_of, shipped

from baxter_dh_cli import api
from baxter_dh_cli.errors import ConversionError
from baxter_dh_cli.model import chain as chain_mod
from baxter_dh_cli.model import conditioning, dh, idealise, numbers, verify
from baxter_dh_cli.source import load, urdfcheck

ROUNDED = sorted((FIXTURES / "rounded").glob("*.urdf"))
THREE_LINK = FIXTURES / "three_link.urdf"


@pytest.mark.parametrize("path", [*ROUNDED, THREE_LINK], ids=lambda p: p.stem)
def test_idealised_table_is_the_robots_size_and_says_so(path):
    conv = api.convert(str(path), samples=200, tip=None if path != THREE_LINK else "tool0")
    assert conv.idealisation is not None and conv.report.passed
    size = idealise.extent(conv.idealisation.written_chain)
    assert max(max(abs(r.d), abs(r.a)) for r in conv.model.rows) <= size
    assert len(conv.notices) == 1 and "\n" not in conv.notices[0]
    for joint in conv.idealisation.rounding.angles:
        assert joint in conv.notices[0]
    # The distance from the URDF as written, measured like the verification, within the bound.
    metres, radians = conv.idealisation.bound
    assert conv.idealisation.distance.max_position <= metres
    assert conv.idealisation.distance.max_orientation <= radians


def test_rounded_arm_gives_the_meant_table():
    # arm5: d2 = d4 = 0 as meant, whatever way pi/2 is written.
    for path in ROUNDED:
        rows = api.convert(str(path), samples=0).model.rows
        assert rows[1].d == 0 and rows[3].d == 0 and rows[1].a == 0.105 and rows[2].a == 0.098, path


@pytest.mark.parametrize("path", [*ROUNDED, THREE_LINK], ids=lambda p: p.stem)
def test_exact_reproduces_todays_table(path):
    tip = "tool0" if path == THREE_LINK else None
    conv = api.convert(str(path), samples=100, tip=tip, exact=True, placement="joint")
    assert conv.idealisation is None
    assert [n for n in conv.notices if not n.startswith("ill-conditioned rows")] == []
    urdf = load.parse(path.read_text(), str(path))
    today = dh.solve(chain_mod.extract(urdf, None, tip), "standard", "joint")
    for got, then in zip(conv.model.rows, today.rows, strict=True):
        for key in ("d", "a", "alpha", "offset", "theta"):
            assert abs(getattr(got, key) - getattr(then, key)) <= numbers.BOUND, (key, got, then)
    if path == THREE_LINK:  # the kilometre-long common normal of the file as written, said
        assert max(abs(r.d) for r in conv.model.rows) > 1000
        assert [c.rows for c in conv.conditioning] == [(1, 2)]


def test_exact_refuses_a_table_longer_than_a_description_may_be(tmp_path):
    import urdfgen
    from test_properties import NEAR_PARALLEL_EXAMPLE

    path = tmp_path / "near.urdf"
    path.write_text(urdfgen.serial(NEAR_PARALLEL_EXAMPLE))
    with pytest.raises(ConversionError, match="beyond the 1e\\+06 m"):
        api.convert(str(path), exact=True)
    conv = api.convert(str(path))
    assert max(max(abs(r.d), abs(r.a)) for r in conv.model.rows) <= 0.1


def test_cli_prints_one_notice_line(tmp_path):
    from typer.testing import CliRunner

    from baxter_dh_cli.cli import app

    r = CliRunner().invoke(app, ["convert", str(ROUNDED[0]), "-f", "json", "-n", "20"])
    assert r.exit_code == 0
    notices = [line for line in r.stderr.splitlines() if line.startswith("rounded angles idealised")]
    assert len(notices) == 1 and "shoulder" in notices[0] and "mm" in notices[0]
    import json

    doc = json.loads(r.stdout)
    assert doc["placement"] == "conventional" and set(doc["idealisation"]["angles"]) >= {"shoulder"}


def test_quiet_silences_the_notice_and_the_json_still_records_it():
    from typer.testing import CliRunner

    from baxter_dh_cli.cli import app

    r = CliRunner().invoke(app, ["convert", str(ROUNDED[0]), "-q", "-f", "json", "-n", "20"])
    assert r.exit_code == 0 and r.stderr == ""
    import json

    assert set(json.loads(r.stdout)["idealisation"]["angles"]) >= {"shoulder"}


@functools.cache
def real_chains():
    out = []
    for label, path in shipped().items():
        try:
            urdf = load.parse(load.load(path, package_paths=RTB_PACKAGES).urdf, label)
        except ConversionError:
            continue
        for base, tip in chains_of(chain_mod.Tree(urdf)):
            try:
                out.append((label, *api.solve_chain(urdf, base, tip)))
            except ConversionError:
                continue
    return out


def test_every_real_chain_is_its_size_and_verifies():
    chains = real_chains()
    assert len(chains) >= 300
    idealised = 0
    for label, written, solved, rounding in chains:
        size = max(idealise.extent(written), 1e-3)
        for convention in dh.CONVENTIONS:
            model = numbers.written(dh.solve(solved, convention))
            far = max(max(abs(r.d), abs(r.a)) for r in model.rows)
            # Longer only where the axes are nearly parallel as written (minitaur's 1.57075,
            # 4.6 units of its last digit from pi/2), and then said (conditioning).
            ill = conditioning.ill_conditioned(solved, model)
            flagged = {j for c in ill for j in c.joints}
            long = {r.joint for r in model.rows if max(abs(r.d), abs(r.a)) > 10 * size}
            assert long <= flagged, f"{label}: {written.tip_link}: {far:.3g} m, chain {size:.3g} m"
            report = verify.check(solved, model, samples=20, seed=1)
            assert report.passed, f"{label}: {written.tip_link}: {report.max_position:.3g}"
            if rounding is not None:
                idealised += 1
                distance = verify.check(written, model, samples=20, seed=1)
                metres, radians = idealise.bound(rounding, written)
                assert distance.max_position <= metres and distance.max_orientation <= radians, label
    assert idealised > 0


# Bands of the distance from the nearest right angle, in units of the last written digit, for the
# margin's measurement (docs/solver.md, "Rounded angles").
BANDS = [(0, 0.5), (0.5, 1), (1, 2), (2, 4), (4, 10), (10, 1e3), (1e3, 1e18)]


@functools.cache
def misses():
    """(units, |miss| rad, written, file) of every <origin rpy> value of the real descriptions
    within 0.06 rad of a nonzero multiple of pi/2 (and not on it), with 3 significant digits or more."""
    import math

    found = []
    for label, path in shipped().items():
        try:
            urdf = load.parse(load.load(path, package_paths=RTB_PACKAGES).urdf, label)
        except ConversionError:
            continue
        for text in (urdfcheck.written(urdf) or {}).values():
            for value in (text or "").split():
                v = float(value)
                k = round(v / (math.pi / 2))
                miss = abs(v - k * math.pi / 2)
                significant, unit = idealise.digits(value)
                if k and 0 < miss <= 0.06 and significant >= idealise.MIN_DIGITS:
                    found.append((miss / unit, miss, value, label.split("/")[-1]))
    return found


def measurement_table() -> str:
    lines = ["| units of the last digit | count | values (first four) | files (first three) |"]
    lines.append("| --- | --- | --- | --- |")
    for lo, hi in BANDS:
        band = sorted(m for m in misses() if lo < m[0] <= hi)
        values = ", ".join(
            f"{v} ({u:.2g})" for u, _, v in sorted({(m[0], m[1], m[2].lstrip("-")) for m in band})[:4]
        )
        files = ", ".join(sorted({m[3] for m in band})[:3])
        lines.append(f"| {lo:g} .. {hi:g} | {len(band)} | {values} | {files} |")
    return "\n".join(lines)


def test_the_margin_lies_in_the_measured_gap():
    """No rpy value of a real description lies between MARGIN and twice MARGIN units of its last
    digit from a right angle: the rounded and cut ones (up to 1.79) lie below, the rest above."""
    print("\n" + measurement_table())
    assert [m for m in misses() if idealise.MARGIN < m[0] <= 2 * idealise.MARGIN] == []
    assert any(1 < m[0] <= idealise.MARGIN for m in misses())  # cut values that are idealised
    assert measurement_table() in (FIXTURES.parent / "docs" / "solver.md").read_text()


# Pages that quote the golden output of `convert --chain left` (fixtures/expected) in a code block.
QUOTING = {
    "rtb-matlab.md": ("matlab", "baxter_left_standard_rtb_matlab.m"),
    "rtb-python.md": ("python", "baxter_left_standard_rtb_python.py"),
    "matlab.md": ("matlab", "baxter_left_standard_matlab.m"),
    "rst-matlab.md": ("matlab", "baxter_left_standard_rst_matlab.m"),
}


def quoted_lines(page: str, language: str) -> list[str]:
    """Lines of the page's ``language`` code blocks that quote the model (name a Baxter joint or
    the base), without prompts; '[...]' stands for an elided list, a trailing ' ...' for the rest."""
    import re

    text = (FIXTURES.parent / "docs" / page).read_text()
    out = []
    for block in re.findall(rf"```{language}\n(.*?)```", text, re.S):
        for line in block.splitlines():
            if line.startswith((">>", "$")) or not re.search(r"left_(s|e|w)[0-2]\b|base = ", line):
                continue
            out.append(line)
    return out


@pytest.mark.parametrize("page", sorted(QUOTING))
def test_quoted_output_in_the_docs_is_current(page):
    import re

    language, golden = QUOTING[page]
    current = (FIXTURES / "expected" / golden).read_text().splitlines()
    lines = quoted_lines(page, language)
    assert lines, page
    for line in lines:
        pattern = re.escape(line).replace(re.escape("[...]"), r"\[.*\]")
        assert any(re.fullmatch(pattern, c) for c in current), f"{page}: stale: {line}"


# --- numbers as written -----------------------------------------------------------------------


def test_numbers_as_a_person_writes_them():
    import math

    assert numbers.shortest(0.36441999999999997) == 0.36442
    assert numbers.shortest(0.06900000000000003) == 0.069
    assert numbers.shortest(-4.994520637349681e-13) == 0.0
    assert numbers.angle(1.57079632679 + 4.9e-12) == math.pi / 2
    assert numbers.angle(-3.141592653589793) == math.pi  # pi, never -pi
    assert numbers.angle(4.8965888601467475e-12) == 5e-12  # beyond the bound: shortened, kept
    assert numbers.angle(0.7854) == 0.7854  # a real angle keeps its digits


@given(st.floats(-1e3, 1e3, allow_nan=False))
def test_shortest_is_within_the_bound_and_never_longer(value):
    written = numbers.shortest(value)
    assert abs(written - value) <= numbers.BOUND
    assert len(repr(written).lstrip("-")) <= max(len(repr(value).lstrip("-")), 3)


def test_compare_says_when_it_compares_with_the_idealised_urdf(tmp_path):
    from typer.testing import CliRunner

    from baxter_dh_cli.cli import app

    table = tmp_path / "written.json"
    r = CliRunner().invoke(app, ["convert", str(ROUNDED[0]), "--exact", "-q", "-n", "20", "-o", str(table)])
    assert r.exit_code == 0, r.stderr
    ideal = CliRunner().invoke(app, ["compare", str(ROUNDED[0]), "--dh", str(table), "-n", "20"])
    assert ideal.exit_code == 0, ideal.stderr
    notices = [line for line in ideal.stderr.splitlines() if line.startswith("rounded angles idealised")]
    assert len(notices) == 1 and "shoulder" in notices[0]
    exact = CliRunner().invoke(app, ["compare", str(ROUNDED[0]), "--dh", str(table), "-n", "20", "--exact"])
    assert exact.exit_code == 0 and "idealised" not in exact.stderr

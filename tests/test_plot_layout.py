"""Figures for a report (issue 20, item 5): the camera (--view), several chains in one figure,
labels that never overlap, and DH frame arrows that can be read.

The figure's structure is checked, not its pixels: the axes' view angles, the label artists'
bounding boxes in the rendered figure, the arrows' lengths and opacity.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from typer.testing import CliRunner

from baxter_dh_cli.analysis import compare, plot, trajectory
from baxter_dh_cli.cli import app

runner = CliRunner()


@pytest.fixture(autouse=True)
def closed_figures():
    yield
    plot.pyplot().close("all")


@pytest.fixture(scope="module")
def arms():
    return {side: compare.setup(chain=side) for side in ("left", "right")}


def drawing(s, pose="untuck", base=None):
    q = trajectory.parse_q(pose, s.chain.variables, s.side)
    return plot.Drawing(s.chain, s.derived, s.chain.expand(q), base=base)


def both(arms, pose="untuck"):
    root = "base"
    return [drawing(s, pose, compare.fixed_transform(s.urdf, root, s.chain.base_link)) for s in arms.values()]


def labels(fig):
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    (ax,) = fig.axes
    found = [t for t in ax.texts if (t.get_gid() or "").startswith("label-")]
    return [(t.get_text(), t.get_window_extent(renderer)) for t in found]


def overlapping(fig):
    boxes = labels(fig)
    return [(a, b) for (a, ba), (b, bb) in itertools.combinations(boxes, 2) if ba.overlaps(bb)]


def test_view_sets_the_camera(arms):
    fig = plot.pose_figure([drawing(arms["left"])], title="t", view=(20.0, -120.0))
    (ax,) = fig.axes
    assert (ax.elev, ax.azim) == (20.0, -120.0)
    fig = plot.pose_figure([drawing(arms["left"])], title="t")
    (ax,) = fig.axes
    assert (ax.elev, ax.azim) == (30.0, -60.0)  # matplotlib's default, as before


@pytest.mark.parametrize("view", [None, (20, -120), (60, 30), (0, -90), (90, 0)])
@pytest.mark.parametrize("pose", ["untuck", "tuck", "zero"])
def test_labels_of_one_arm_never_overlap(arms, view, pose):
    """Today's figure put '3, 4' on left_e1; every label is now clear of every other."""
    fig = plot.pose_figure([drawing(arms["left"], pose)], title="t", view=view)
    texts = [t for t, _ in labels(fig)]
    assert "3, 4" in texts and "left_e1" in texts and "base: left_arm_mount" in texts
    assert overlapping(fig) == []


@pytest.mark.parametrize("view", [None, (20, -120), (10, 180)])
def test_two_arms_in_one_figure_with_no_label_overlapping(arms, view):
    """right_w2 once ran into 'base: right_arm_mount'."""
    fig = plot.pose_figure(both(arms), title="t", view=view)
    texts = [t for t, _ in labels(fig)]
    for side in ("left", "right"):
        assert f"base: {side}_arm_mount" in texts and f"tool: {side}_gripper" in texts
        assert f"{side}_w2" in texts
    assert overlapping(fig) == []
    (ax,) = fig.axes
    assert len([c for c in ax.collections if c.get_gid() == "dh-frame"]) == 2 * 8 * 3  # frames 0..7, x y z


def test_two_arms_are_drawn_where_the_urdf_puts_them(arms):
    """Each arm in the description's root, base: the right arm's tool where the URDF's FK says."""
    from baxter_dh_cli.model import kinematics

    fig = plot.pose_figure(both(arms), title="t")
    (ax,) = fig.axes
    s = arms["right"]
    q = trajectory.baxter_pose("untuck", s.chain.variables, "right")
    tip = compare.fixed_transform(s.urdf, "base", s.chain.base_link) @ kinematics.chain_fk(s.chain, q)
    anchor = next(t for t in ax.texts if t.get_text() == "tool: right_gripper").xy
    from mpl_toolkits.mplot3d import proj3d

    expected = proj3d.proj_transform(*tip[:3, 3], ax.get_proj())[:2]
    assert np.allclose(anchor, expected, atol=1e-12)


def test_dh_frame_arrows_are_long_and_opaque_and_the_urdf_ones_readable(arms):
    fig = plot.pose_figure([drawing(arms["left"])], title="t")
    (ax,) = fig.axes

    def lengths(gid):
        out = []
        for c in ax.collections:
            if c.get_gid() == gid:
                shaft = np.asarray(c._segments3d[0])  # the arrow's shaft: origin -> tip
                out.append((float(np.linalg.norm(shaft[1] - shaft[0])), c.get_alpha(), c.get_linewidth()[0]))
        return out

    dh, urdf = lengths("dh-frame"), lengths("urdf-frame")
    assert len(dh) == 8 * 3 and len(urdf) == 7 * 3
    span = max(np.ptp(np.array(ax.get_w_lims()).reshape(3, 2), axis=1))
    assert min(length for length, _, _ in dh) > 0.07 * span / 1.1 / 1.1
    assert min(alpha for _, alpha, _ in urdf) >= 0.8  # no longer pale (0.45)
    assert min(length for length, _, _ in dh) > max(length for length, _, _ in urdf)  # told apart
    assert min(w for _, _, w in dh) > max(w for _, _, w in urdf)


def test_plot_view_and_several_chains_from_the_command_line(tmp_path):
    out = tmp_path / "arms.png"
    args = [
        "plot",
        "--chain",
        "left",
        "--chain",
        "right",
        "--pose",
        "untuck",
        "--view",
        "20,-120",
        "-o",
        str(out),
    ]
    r = runner.invoke(app, args)
    assert r.exit_code == 0, r.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--view", "30"], "--view 30: expected ELEV,AZIM in degrees"),
        (["--view", "a,b"], "expected ELEV,AZIM"),
        (["--view", "nan,0"], "expected finite angles"),
        (["--chain", "left", "--chain", "right", "--tip", "left_gripper"], "--base/--tip name one chain"),
        (["--chain", "left", "--chain", "right", "--dh", "left.json"], "a table file is one chain's"),
    ],
)
def test_bad_views_and_chains_are_one_line(tmp_path, args, message):
    r = runner.invoke(app, ["plot", *args, "-o", str(tmp_path / "x.png")])
    assert r.exit_code == 1 and message in r.stderr and r.stderr.count("\n") == 1, r.stderr
    assert not (tmp_path / "x.png").exists()

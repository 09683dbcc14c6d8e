"""Figures with matplotlib (an optional extra: ``pip install 'baxter-dh-cli[plot]'``), Agg backend.

- ``pose``: the chain at one configuration in 3-D, the DH frames (x, y, z arrows) beside the URDF's
  joint frames, base and tool marked (the paper's Fig. 7 and 9), POSE_SIZE inches at DPI.
- ``trajectory``: model and reference position and orientation over the configurations, and the
  deviations of formula (5) (the paper's Fig. 8), TRAJECTORY_SIZE inches at DPI.

PNG files are exactly size × DPI pixels; SVG files size × 72 points. Written atomically.
"""

from __future__ import annotations

import io
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from baxter_dh_cli.errors import ConversionError, OutputError
from baxter_dh_cli.model import kinematics
from baxter_dh_cli.model import transforms as tf

DPI = 100
POSE_SIZE = (9.0, 9.0)
TRAJECTORY_SIZE = (12.0, 9.0)
FORMATS = ("png", "svg")
INSTALL_HINT = (
    "matplotlib is not installed; install it with: "
    "pip install 'baxter-dh-cli[plot]' (or pip install matplotlib)"
)
AXIS_COLORS = ("#d62728", "#2ca02c", "#1f77b4")  # x red, y green, z blue
REFERENCE_COLOR, MODEL_COLOR = "#9a9a9a", "#d62728"


class PlotUnavailable(ConversionError):
    """matplotlib is missing."""


def pyplot():
    """matplotlib.pyplot on the Agg backend, or PlotUnavailable with the line that says how to get it."""
    try:
        import matplotlib
    except ImportError:
        raise PlotUnavailable(INSTALL_HINT) from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def image_format(path: str | os.PathLike) -> str:
    """'png' or 'svg' from the file name."""
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        raise OutputError(f"{path}: write the figure as .png or .svg")
    return suffix


def save(fig, path: str | os.PathLike) -> None:
    """Write the figure atomically, at the figure's size (no tight bbox), reproducibly."""
    from baxter_dh_cli import output

    fmt = image_format(path)
    plt = pyplot()
    buf = io.BytesIO()
    metadata = {"Date": None} if fmt == "svg" else {"Software": None}
    with plt.rc_context({"svg.hashsalt": "baxter-dh", "svg.fonttype": "path"}):
        fig.savefig(buf, format=fmt, dpi=DPI, metadata=metadata)
    plt.close(fig)
    output.write_atomic(path, buf.getvalue())


# --- the pose of a chain ---------------------------------------------------------------


def urdf_frames(chain, q_all) -> list[np.ndarray]:
    """Each moving joint's child-link frame at q (the frames RViz shows), then the tip, in the base link."""
    return kinematics.link_frames(chain, q_all)


def dh_frames(model, q_all, placement: np.ndarray | None = None) -> list[np.ndarray]:
    """DH frames 0..n and the tool frame at q; ``placement`` maps the model's base link to the drawing's."""
    frames = kinematics.dh_frames(model, q_all, placement)
    return [*frames, frames[-1] @ model.tool]


@dataclass(frozen=True)
class Drawing:
    """One chain of a pose figure: the chain at ``q_all`` (every chain joint's value), the DH
    ``model`` at ``q_model`` (every model row's; default q_all), ``placement`` the pose of the
    model's base link in the chain's base link, and ``base`` the chain's base link in the
    figure's frame (several chains share one figure: Baxter's two arms in ``base``)."""

    chain: object
    model: object
    q_all: np.ndarray
    placement: np.ndarray | None = None
    q_model: np.ndarray | None = None
    model_label: str = "DH"
    base: np.ndarray | None = None


def pose(chain, model, q_all, path, *, title: str, placement=None, model_label="DH", q_model=None, view=None):
    """Draw the chain at q: URDF joint frames and links, the DH frames, base and tool; write path.

    ``q_all`` holds every chain joint's value; ``q_model`` every model row's (default q_all);
    ``placement`` is the pose of the model's base link in the chain's base link; ``view`` the
    camera's (elevation, azimuth) in degrees.
    """
    drawing = Drawing(chain, model, q_all, placement, q_model, model_label)
    save(pose_figure([drawing], title=title, view=view), path)


def poses(drawings: list[Drawing], path, *, title: str, view=None) -> None:
    """Several chains in one figure (``pose_figure``), written to path."""
    save(pose_figure(drawings, title=title, view=view), path)


# Arrow lengths as fractions of the drawing's span: the DH frames bold, the URDF joint frames
# thinner and shorter but opaque enough to read against the grid.
DH_ARROW, URDF_ARROW, TIP_ARROW = 0.09, 0.065, 0.075
URDF_ARROW_ALPHA = 0.85


def pose_figure(drawings: list[Drawing], *, title: str, view=None):
    """The figure of ``pose``/``poses`` (not written): one or more chains in one 3-D axes.

    Labels are placed after the view is set, in screen space, so that no two overlap
    (``_place_labels``); each is tied to its point by a thin leader line where it had to move.
    """
    plt = pyplot()
    from matplotlib.lines import Line2D

    many = len(drawings) > 1
    parts = []
    for d in drawings:
        base = np.eye(4) if d.base is None else np.asarray(d.base, dtype=float)
        urdf = [base @ f for f in urdf_frames(d.chain, d.q_all)]
        dh = [base @ f for f in dh_frames(d.model, d.q_all if d.q_model is None else d.q_model, d.placement)]
        parts.append((d, base, urdf, dh))
    robot_all = np.array([p for _, base, urdf, _ in parts for p in (base[:3, 3], *[f[:3, 3] for f in urdf])])
    # Nearly parallel axes can put a DH frame kilometres away: such frames are drawn at the edge
    # of the drawing, in their direction, labelled with their distance.
    center = (robot_all.min(axis=0) + robot_all.max(axis=0)) / 2
    radius = 1.5 * max(float(np.ptp(robot_all, axis=0).max()), 0.1)
    drawn = []
    for d, base, urdf, dh in parts:
        far = [float(np.linalg.norm(f[:3, 3] - center)) > radius for f in dh]
        drawn.append((d, base, urdf, dh, far, [_toward(f[:3, 3], center, radius) for f in dh]))
    points = np.array([*robot_all, *[p for *_, pts in drawn for p in pts]])
    span = float(np.ptp(points, axis=0).max()) or 1.0

    fig = plt.figure(figsize=POSE_SIZE, dpi=DPI)
    ax = fig.add_subplot(projection="3d")
    labels: list[_Label] = []
    for d, base, urdf, dh, far, dh_points in drawn:
        chain = d.chain
        robot = np.array([base[:3, 3], *[f[:3, 3] for f in urdf]])
        prefix = f"{chain.tip_link}: " if many else ""
        # The robot: its link frames joined in chain order, from the base link's origin to the tip.
        ax.plot(*robot.T, color="#555555", lw=4, alpha=0.35, solid_capstyle="round")
        ax.plot(*robot[1:-1].T, "o", color="#555555", ms=5, alpha=0.7)
        # The DH model: frame origins 0..n joined, then the tool.
        ax.plot(*np.array(dh_points).T, color="#ff7f0e", lw=1.6, ls="--")
        for f in urdf[:-1]:
            _arrows(ax, f, URDF_ARROW * span, alpha=URDF_ARROW_ALPHA, lw=1.4, gid="urdf-frame")
        for f, away in zip(dh[:-1], far, strict=False):
            if not away:
                _arrows(ax, f, DH_ARROW * span, alpha=1.0, lw=2.4, gid="dh-frame")
        names = [
            f"{i} ({np.linalg.norm(f[:3, 3] - center):.3g} m away)" if away else str(i)
            for i, (f, away) in enumerate(zip(dh[:-1], far, strict=False))
        ]
        labels += _grouped(dh_points[:-1], names, kind="dh", color="#b35900", size=10, bold=True)
        labels += _grouped([f[:3, 3] for f in urdf[:-1]], [j.name for j in chain.joints], kind="joint")
        ax.scatter(*base[:3, 3], marker="s", s=80, color="black", depthshade=False)
        labels.append(_Label(base[:3, 3], f"base: {chain.base_link}", "base", "black", 9))
        tip = urdf[-1][:3, 3]
        ax.scatter(*tip, marker="*", s=220, color="#9467bd", depthshade=False)
        _arrows(ax, urdf[-1], TIP_ARROW * span, alpha=0.9, lw=1.8, gid="tool-frame")
        labels.append(_Label(tip, f"tool: {chain.tip_link}", "tool", "#5c3d8a", 9))
        dh_tip = dh_points[-1]
        if np.linalg.norm(dh_tip - tip) > 1e-3 * span:
            ax.scatter(*dh_tip, marker="*", s=160, color="#ff7f0e", depthshade=False)
            labels.append(_Label(dh_tip, f"{prefix}{d.model_label} tool", "tool", "#b35900", 9))
    _equal(ax, points)
    if view is not None:
        ax.view_init(elev=float(view[0]), azim=float(view[1]))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(title, fontsize=11)
    model_labels = list(dict.fromkeys(d.model_label for d in drawings))
    model_label = " / ".join(model_labels)
    legend = [
        Line2D([], [], color="#555555", lw=4, alpha=0.35, label="URDF: link frames (joints)"),
        Line2D([], [], color="#ff7f0e", lw=1.6, ls="--", label=f"{model_label}: frames 0..n"),
        *(
            Line2D([], [], color=c, lw=2.4, label=f"{a} axis")
            for c, a in zip(AXIS_COLORS, "xyz", strict=True)
        ),
        Line2D([], [], color="gray", lw=2.4, label="long, bold arrows: DH frames"),
        Line2D(
            [],
            [],
            color="gray",
            lw=1.4,
            alpha=URDF_ARROW_ALPHA,
            label="shorter, thin arrows: URDF joint frames",
        ),
        Line2D([], [], ls="none", marker="$1$", color="#b35900", label=f"{model_label} frame numbers"),
    ]
    ax.legend(handles=legend, loc="upper left", fontsize=8, framealpha=0.8)
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.02, top=0.94)
    _place_labels(fig, ax, labels, points)
    return fig


@dataclass
class _Label:
    point: np.ndarray  # where it belongs (data coordinates)
    text: str
    kind: str  # dh | joint | base | tool: the gid of its artist, "label-<kind>"
    color: str = "#444444"
    size: int = 8
    bold: bool = False


def _grouped(points, names, *, kind: str, color: str = "#444444", size: int = 8, bold: bool = False):
    """One label per distinct point; frames that share an origin share a label ('1, 2')."""
    groups: list[tuple[np.ndarray, list[str]]] = []
    for p, name in zip(points, names, strict=True):
        for q, members in groups:
            if np.linalg.norm(p - q) < 1e-4:
                members.append(name)
                break
        else:
            groups.append((p, [name]))
    return [_Label(p, ", ".join(members), kind, color, size, bold) for p, members in groups]


# Where a label may go, in points from its point: close first, then farther, all around.
_DIRECTIONS = [(0, 1), (1, 0), (0, -1), (-1, 0), (1, 1), (-1, 1), (1, -1), (-1, -1)]
_DIRECTIONS += [(2, 1), (-2, 1), (2, -1), (-2, -1), (1, 2), (-1, 2), (1, -2), (-1, -2)]
_RADII = (9, 16, 26, 38, 52, 70, 95, 125)
_PREFERRED = {"dh": (0, 1), "joint": (0, -1), "base": (0, -1), "tool": (0, -1)}


def _place_labels(fig, ax, labels: list[_Label], points) -> None:
    """Put every label near its point where it overlaps no label placed before it (the DH frame
    numbers first) nor the marker of another point; a label that had to move gets a thin leader
    line. In screen space, after the view is set: what the figure shows is what is checked."""
    from mpl_toolkits.mplot3d import proj3d

    fig.canvas.draw()  # the 3-D projection as the figure is drawn
    renderer = fig.canvas.get_renderer()
    proj = ax.get_proj()

    def projected(p):
        x, y, _ = proj3d.proj_transform(p[0], p[1], p[2], proj)
        return (x, y), ax.transData.transform((x, y))

    marks = np.array([projected(p)[1] for p in points])
    taken: list = []
    for label in sorted(labels, key=lambda lab: ("dh", "base", "tool", "joint").index(lab.kind)):
        xy, at = projected(label.point)
        others = marks[np.hypot(*(marks - at).T) >= 1.0]  # the markers of every other point
        first = _PREFERRED[label.kind]
        candidates = [(r, d) for r in _RADII for d in [first] + [d for d in _DIRECTIONS if d != first]]
        text = None
        for strict in (True, False):  # clear of the other markers too, where there is room
            for radius, (dx, dy) in candidates:
                text = _annotate(ax, label, xy, (dx * radius, dy * radius), leader=False)
                box = text.get_window_extent(renderer).expanded(1.04, 1.1)
                if not any(box.overlaps(b) for b in taken) and not (
                    strict and any(box.contains(*m) for m in others)
                ):
                    break
                text.remove()
                text = None
            if text is not None:
                break
        if text is None:  # nowhere clear (a very crowded figure): where it was first tried
            radius, (dx, dy) = candidates[0]
            text = _annotate(ax, label, xy, (dx * radius, dy * radius), leader=False)
        if radius > _RADII[0]:  # moved away from its point: a leader line says whose it is
            text.remove()
            text = _annotate(ax, label, xy, (dx * radius, dy * radius), leader=True)
        taken.append(text.get_window_extent(renderer).expanded(1.04, 1.1))


def _annotate(ax, label: _Label, xy, offset, leader: bool):
    dx, dy = offset
    return ax.annotate(
        label.text,
        xy=xy,
        xycoords="data",
        xytext=offset,
        textcoords="offset points",
        ha="center" if dx == 0 else ("left" if dx > 0 else "right"),
        va="center" if dy == 0 else ("bottom" if dy > 0 else "top"),
        fontsize=label.size,
        color=label.color,
        fontweight="bold" if label.bold else "normal",
        bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.75},
        gid=f"label-{label.kind}",
        annotation_clip=False,
        zorder=1000,  # above every depth-sorted line and arrow of the 3-D axes
        arrowprops={
            "arrowstyle": "-",
            "color": label.color,
            "lw": 0.6,
            "alpha": 0.7,
            "shrinkA": 0,
            "shrinkB": 2,
        }
        if leader
        else None,
    )


def _toward(p: np.ndarray, center: np.ndarray, radius: float) -> np.ndarray:
    """p, or the point at ``radius`` from center in p's direction when p is farther."""
    d = p - center
    n = float(np.linalg.norm(d))
    return p if n <= radius else center + d * (radius / n)


def _arrows(ax, frame, length, alpha, lw, gid=None) -> None:
    origin = frame[:3, 3]
    for k, color in enumerate(AXIS_COLORS):
        q = ax.quiver(
            *origin, *(frame[:3, k] * length), color=color, alpha=alpha, linewidth=lw, arrow_length_ratio=0.25
        )
        q.set_gid(gid)


def _equal(ax, points) -> None:
    lo, hi = points.min(axis=0), points.max(axis=0)
    center, half = (lo + hi) / 2, max(float((hi - lo).max()) / 2 * 1.1, 1e-3)
    ax.set_xlim(center[0] - half, center[0] + half)
    ax.set_ylim(center[1] - half, center[1] + half)
    ax.set_zlim(center[2] - half, center[2] + half)
    ax.set_box_aspect((1, 1, 1))


# --- a trajectory ----------------------------------------------------------------------


# m and rad: the default verification tolerance; below it a deviation is the floats' rounding.
ROUNDING = 1e-9


def trajectory(result, path, *, title: str | None = None) -> None:
    """Model (red) over reference (gray): x y z, roll pitch yaw, and formula (5)'s deviations."""
    plt = pyplot()
    n = result.samples
    steps = np.arange(n)
    model_xyz, ref_xyz = result.model_poses[:, :3, 3], result.reference_poses[:, :3, 3]
    # Unwrapped along the motion for drawing only; the deviations are wrapped to (-pi, pi].
    model_rpy = np.unwrap(tf.rpy_from_matrix(result.model_poses), axis=0)
    ref_rpy = np.unwrap(tf.rpy_from_matrix(result.reference_poses), axis=0)
    # Deviations below the rounding floor are drawn as 0: they are rounding noise, which moves
    # with any change of evaluation order (and made the figures differ from run to run of code).
    delta = np.where(np.abs(result.delta) < ROUNDING, 0.0, result.delta) * 1e3
    rotation = np.where(result.rotation < ROUNDING, 0.0, result.rotation) * 1e3
    floor = f"|Δ| < {ROUNDING * 1e3:g} (rounding) drawn as 0"
    model_name, ref_name = result.model["label"], result.reference["label"]

    fig, axes = plt.subplots(3, 3, figsize=TRAJECTORY_SIZE, dpi=DPI, sharex=True)
    for k, name in enumerate(("x", "y", "z")):
        ax = axes[0, k]
        ax.plot(steps, ref_xyz[:, k], color=REFERENCE_COLOR, lw=4, alpha=0.7, label=ref_name)
        ax.plot(steps, model_xyz[:, k], color=MODEL_COLOR, lw=1.2, label=model_name)
        ax.set_ylabel(f"{name} (m)")
    measured_orientation = getattr(result, "orientation", True)  # False: points alone
    for k, name in enumerate(("roll", "pitch", "yaw")):
        ax = axes[1, k]
        if measured_orientation:  # points carry no orientation: only the model's is drawn
            ax.plot(steps, ref_rpy[:, k], color=REFERENCE_COLOR, lw=4, alpha=0.7, label=ref_name)
        ax.plot(steps, model_rpy[:, k], color=MODEL_COLOR, lw=1.2, label=model_name)
        ax.set_ylabel(f"{name} (rad)")
    axes[0, 0].legend(fontsize=8, loc="best")
    for k, name in enumerate(("Δx", "Δy", "Δz")):
        axes[2, 0].plot(steps, delta[:, k], color=AXIS_COLORS[k], lw=1.2, label=name)
    axes[2, 0].set_ylabel("position deviation (mm)")
    for k, name in enumerate(("Δroll", "Δpitch", "Δyaw")):
        axes[2, 1].plot(steps, delta[:, 3 + k], color=AXIS_COLORS[k], lw=1.2, label=name)
    axes[2, 1].set_ylabel("orientation deviation (mrad)")
    for ax, part in ((axes[2, 0], delta[:, :3]), (axes[2, 1], delta[:, 3:])):
        if np.any(part == 0):
            ax.set_title(floor, fontsize=8)
    if not measured_orientation:
        axes[2, 1].set_title("orientation not measured (points): not computed", fontsize=8)
    axes[2, 2].plot(steps, result.distance * 1e3, color="black", lw=1.2, label="|Δp| (mm)")
    if measured_orientation:
        axes[2, 2].plot(steps, rotation, color="#9467bd", lw=1.2, ls="--", label="rotation angle (mrad)")
    axes[2, 2].set_ylabel("distance (mm) / angle (mrad)")
    for ax in axes[2]:
        ax.legend(fontsize=8, loc="best")
        ax.axhline(0.0, color="gray", lw=0.5)
    xlabel = {"tuck-untuck": "step (tuck → untuck → tuck)", "measured": "measurement"}.get(
        result.configurations.get("kind"), "configuration"
    )
    for ax in axes[2]:
        ax.set_xlabel(xlabel)
    for ax in axes.flat:
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.tick_params(labelsize=8)
    chain = result.chain
    name = f"{chain['robot']} {chain['name']}" if chain.get("name") else chain["robot"]
    fig.suptitle(
        title
        or f"{name} ({chain['tip_link']} in {result.frame}): {model_name} (red) vs {ref_name} (gray); "
        f"Δ = {model_name} − {ref_name}, formula (5)",
        fontsize=11,
    )
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    save(fig, path)

"""``calibrate --plot``: each pose's residual before and after the fit, and held out of it."""

from __future__ import annotations

import numpy as np

from baxter_dh_cli.analysis import plot

SIZE = (12.0, 8.0)


def figure(result, path, *, title: str | None = None) -> None:
    """Position (mm) and, for poses, orientation (mrad) error per pose: before the fit (the
    nominal chain with its best measurement frame and marker), after it, and held out (k-fold)."""
    plt = plot.pyplot()
    points = result.model.points
    rows = 1 if points else 2
    fig, axes = plt.subplots(rows, 1, figsize=SIZE, sharex=True, squeeze=False)
    index = np.arange(1, result.poses + 1)
    series = [("before", result.residual_before, "#9a9a9a"), ("after", result.residual_after, "#d62728")]
    if result.held_out is not None:
        series.append(("held out (" + result.validation["method"] + ")", result.held_out, "#1f77b4"))
    parts = [("position error (mm)", slice(0, 3))]
    if not points:
        parts.append(("orientation error (mrad)", slice(3, 6)))
    for ax, (label, cols) in zip(axes[:, 0], parts, strict=True):
        for name, res, color in series:
            values = np.linalg.norm(res[:, cols], axis=1)
            ax.plot(index, values, "o-", ms=3, lw=0.8, color=color, label=name)
        ax.set_yscale("log")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1, 0].set_xlabel("pose (log row)")
    fig.suptitle(title or f"calibration from {result.poses} {'points' if points else 'poses'}")
    plot.save(fig, path)

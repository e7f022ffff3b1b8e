"""The drill experiment's figure (the paper's Fig. 9): the drill's start pose through the
optimization, one panel per weighting, over the torque-cost field u_f on the table."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..geometry import wrap_angle
from .figures import new_figure, save_figure
from .topview import draw_scene


def sweep_figure(scene, p0, field, sweeps, path: Path) -> Path:
    """Fig. 9: the drill's start pose ``p0`` through the optimization, one panel per weighting, over
    the torque-cost field u_f on the table (``field`` = (U, L, xs, ys): at each point the lowest u_f
    and worst motor load over the drill's headings), with the feasibility boundary (no heading's
    grasp within load 1). ``sweeps``: per weighting (beta_f, beta_d, the start's planar poses
    through the iterations (M, 3), the lift's worst motor load)."""
    U, L, xs, ys = field
    half = scene.table.size / 2
    T_wt = scene.table.T_world_table
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    WX, WY = T_wt[0, 0] * X + T_wt[0, 1] * Y + T_wt[0, 3], T_wt[1, 0] * X + T_wt[1, 1] * Y + T_wt[1, 3]
    fig, axes = new_figure(1, len(sweeps), figsize=(4.4 * len(sweeps), 5.4))
    for ax, (bf, bd, P, load) in zip(axes, sweeps, strict=True):
        draw_scene(ax, scene, object_pose=p0, show_start=False)
        m = ax.pcolormesh(
            WX, WY, np.ma.masked_invalid(U), shading="nearest", cmap="magma", zorder=2, alpha=0.8
        )
        if np.nanmax(L) > 1.0:  # hatched: no heading holds the drill within the motor limits
            ax.contourf(
                WX,
                WY,
                np.nan_to_num(L, nan=0.0),
                levels=[1.0, np.inf],
                colors="none",
                hatches=["xx"],
                zorder=3,
            )
        W = P[:, :2] @ T_wt[:2, :2].T + T_wt[:2, 3]
        ax.plot(W[:, 0], W[:, 1], ".-", color="orange", lw=1.2, ms=3, zorder=8)
        ax.plot(W[0, 0], W[0, 1], "o", color="limegreen", ms=8, zorder=9)
        for k, pose in ((0, P[0]), (-1, P[-1])):  # the drill's heading at the start and the end
            a = pose[2] + np.arctan2(T_wt[1, 0], T_wt[0, 0])
            ax.arrow(
                W[k, 0], W[k, 1], 0.06 * np.cos(a), 0.06 * np.sin(a), color="white", width=0.004, zorder=9
            )
        turned = np.degrees(abs(wrap_angle(P[-1, 2] - P[0, 2])))
        ax.set_title(
            f"beta_f = {bf:g}, beta_d = {bd:g}\nslid {100 * np.linalg.norm(W[-1] - W[0]):.0f} cm, "
            f"turned {turned:.0f} deg\nworst motor load of the lift {load:.2f}",
            fontsize=8,
        )
        corners = np.array([[sx * half[0], sy * half[1]] for sx in (-1, 1) for sy in (-1, 1)])
        cw = corners @ T_wt[:2, :2].T + T_wt[:2, 3]
        ax.set_xlim(cw[:, 0].min() - 0.08, cw[:, 0].max() + 0.08)
        ax.set_ylim(cw[:, 1].min() - 0.08, cw[:, 1].max() + 0.08)
        ax.set_aspect("equal")
    fig.colorbar(m, ax=axes, shrink=0.7, label="u_f: sum of squared motor loads (best heading)")
    fig.suptitle(
        "The drill's start pose through the optimization (green: start, orange: iterations, arrows: "
        "heading); hatched: no heading's grasp within the motor limits",
        fontsize=10,
    )
    return save_figure(fig, path, dpi=100)

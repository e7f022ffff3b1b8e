"""The push cost field and push paths, drawn over the scene's top view (the paper's Fig. 5)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib import colormaps

from ..push.field import CostField, PushPath
from .figures import new_figure, save_figure
from .topview import draw_scene

SIDE_COLORS = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd"]
SIDE_NAMES = ["side 0 (push +x)", "side 1 (push +y)", "side 2 (push -x)", "side 3 (push -y)"]


def draw_cost_field(ax, scene, field: CostField):
    """Heat map of min over theta of u_R*(x, y, theta) (reachable poses only), world axes."""
    L = field.lattice
    res = L.options.resolution
    U = np.min(field.dist, axis=2)
    U = np.ma.masked_invalid(np.where(np.isfinite(U), U, np.nan))
    x = L.x0 + np.arange(L.nx + 1) * res - res / 2
    y = L.y0 + np.arange(L.ny + 1) * res - res / 2
    X, Y = np.meshgrid(x, y, indexing="ij")
    T = scene.table.T_world_table
    WX = T[0, 0] * X + T[0, 1] * Y + T[0, 3]
    WY = T[1, 0] * X + T[1, 1] * Y + T[1, 3]
    return ax.pcolormesh(WX, WY, U, cmap="viridis", shading="flat", zorder=2, alpha=0.85)


def draw_push_path(ax, scene, path: PushPath):
    T = scene.table.T_world_table
    P = path.poses[:, :2] @ T[:2, :2].T + T[:2, 3]
    for s in range(4):
        m = path.sides == s
        if m.any():
            ax.plot(P[m, 0], P[m, 1], ".", color=SIDE_COLORS[s], ms=4, zorder=7, label=SIDE_NAMES[s])
    ax.plot(P[:, 0], P[:, 1], "-", color="white", lw=0.8, zorder=6)
    if len(path.switches):
        ax.plot(P[path.switches, 0], P[path.switches, 1], "kx", ms=7, zorder=8, label="side switch")
    hp = path.hand_poses[:, :2, 3]
    ax.plot(hp[::4, 0], hp[::4, 1], "+", color="#444444", ms=4, zorder=7, label="hand contact")


def push_figure(
    scene, field: CostField, path: PushPath | None, out: str | Path, target=None, title=None
) -> Path:
    fig, ax = new_figure(figsize=(7, 6.5))
    draw_scene(ax, scene)
    mesh = draw_cost_field(ax, scene, field)
    fig.colorbar(mesh, ax=ax, shrink=0.7, label="u_R* = min over heading of push distance (m)")
    if path is not None:
        draw_push_path(ax, scene, path)
        draw_scene_goal = scene.T_world_object(path.poses[-1])
        ax.plot(*draw_scene_goal[:2, 3], "o", mfc="none", mec="k", ms=10, zorder=9, label="target")
    elif target is not None:
        tw = scene.T_world_object(target)
        ax.plot(*tw[:2, 3], "o", mfc="none", mec="r", ms=10, zorder=9, label="target (unreachable)")
    ax.autoscale()
    ax.legend(loc="upper left", fontsize=6)
    ax.set_title(title or f"{scene.name}: push cost field and path", fontsize=9)
    return save_figure(fig, out, dpi=120)


REFUSAL_COLORS = {
    "stability": "#7f7f7f",
    "obstacle": "#d62728",
    "reach": "#ff7f0e",
    "overhang_band": "#17becf",
    "grasp_ik": "#9467bd",
    "lift": "#8c564b",
    "approach": "#e377c2",
}


def reach_figure(task, out: str | Path) -> Path:
    """Why a book scene can or cannot work: the start set S (its poses, by arm and grasp) over the
    push-reachable region (min over heading of u_R*), and every edge pose left out of S in the
    colour of what refused it (:data:`pregrasp.tasks.StartSet.REFUSALS`); the title gives the
    task's infeasibility claim, if it makes one."""
    scene, S = task.scene, task.start_set
    fig, ax = new_figure(figsize=(7, 6.5))
    draw_scene(ax, scene)
    mesh = draw_cost_field(ax, scene, task.field)
    fig.colorbar(mesh, ax=ax, shrink=0.7, label="push-reachable: u_R* (m), min over heading")
    T = scene.table.T_world_table

    def world(poses):
        return poses[:, :2] @ T[:2, :2].T + T[:2, 3]

    for i, why in enumerate(S.REFUSALS):
        m = S.refused_by == i
        if m.any():
            w = world(S.refused[m])
            label = f"refused: {why} ({int(m.sum())})"
            ax.plot(w[:, 0], w[:, 1], "x", color=REFUSAL_COLORS[why], ms=4, zorder=8, label=label)
    # S by grasp: concentric markers, largest first, so that a pose several grasps hold shows each
    held = [g for g in task.grasps if (S.grasp == g.index).any()]
    greens = colormaps["viridis"](np.linspace(0.35, 0.95, max(len(held), 1)))
    for k, g in enumerate(held):
        m = S.grasp == g.index
        w = world(S.poses[m])
        what = f"grasp {g.index}: {g.offset * 100:+.0f} cm along the spine" + (
            ", turned over" if g.turned else ""
        )
        label = f"S: {scene.arm}, {what} ({int(m.sum())})"
        ms = 9 - 6 * k / max(len(held) - 1, 1)
        ax.plot(w[:, 0], w[:, 1], "o", color=greens[k], mec="k", mew=0.4, ms=ms, zorder=9 + k, label=label)
    claim = task.infeasibility()
    title = f"{scene.name}: S over the push-reachable region"
    if claim is not None:
        title += f"\ninfeasible: {claim['claim']}"
    ax.autoscale()
    ax.legend(loc="upper left", fontsize=6)
    ax.set_title(title, fontsize=9)
    return save_figure(fig, out, dpi=120)

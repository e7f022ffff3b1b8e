"""A plan drawn over the scene: cost field, push path, grasp pose and the transport's tool path."""

from __future__ import annotations

from pathlib import Path

from .figures import new_figure, save_figure
from .push import draw_cost_field, draw_push_path
from .topview import draw_scene


def plan_figure(task, r, out: str | Path) -> Path:
    s = task.scene
    fig, ax = new_figure(figsize=(7, 6.5))
    draw_scene(ax, s, object_pose=r.object_pose)
    if hasattr(task, "field"):  # a push task's cost field u_R*
        mesh = draw_cost_field(ax, s, task.field)
        fig.colorbar(mesh, ax=ax, shrink=0.7, label="u_R* (m)")
    if r.push_path is not None:
        draw_push_path(ax, s, r.push_path)
    if r.transport is not None:
        tool = task.chain.tool_pose(r.transport)[:, :3, 3]
        ax.plot(tool[:, 0], tool[:, 1], "-", color="#d62728", lw=2, zorder=9, label="transport (tool)")
        ax.plot(tool[0, 0], tool[0, 1], "o", color="#d62728", zorder=10, label="grasp")
    ax.autoscale()
    ax.legend(loc="upper left", fontsize=6)
    status = "success" if r.success else f"failed at {r.stage}: {r.reason[:60]}"
    ax.set_title(f"{s.name} - {r.algorithm} (alpha {r.alpha:g}): {status}", fontsize=8)
    return save_figure(fig, out, dpi=110)

"""A plan drawn over the scene: cost field, push path, grasp pose and the transport's tool path."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .push import draw_cost_field, draw_push_path  # noqa: E402
from .topview import draw_scene  # noqa: E402


def plan_figure(task, r, out: str | Path) -> Path:
    s = task.scene
    fig, ax = plt.subplots(figsize=(7, 6.5))
    draw_scene(ax, s, object_pose=r.object_pose)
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
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return out

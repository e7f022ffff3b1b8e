"""Top views of scenes: table, obstacles, shelf, object and robot base, in world x-y."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.patches import Circle, Polygon

from ..scene.scene import Scene
from .figures import new_figure, save_figure


def _shape_outline(s) -> np.ndarray:
    """The top view of a placed shape (its :meth:`~pregrasp.shapes.Shape.hull_points` projected)
    as a convex polygon."""
    T = s.pose
    return _hull((s.shape.hull_points(24) @ T[:3, :3].T + T[:3, 3])[:, :2])


def _hull(p: np.ndarray) -> np.ndarray:
    from scipy.spatial import ConvexHull

    return p[ConvexHull(p).vertices]


def draw_scene(ax, scene: Scene, object_pose=None, show_start: bool = True) -> None:
    """Draw a scene's top view on ``ax`` (world metres)."""
    tb = scene.table.box()
    ax.add_patch(
        Polygon(
            _shape_outline(tb),
            closed=True,
            fc="#e8dcc4",
            ec="#8a7550",
            lw=1.5,
            zorder=1,
        )
    )
    for o in scene.obstacles:
        ax.add_patch(Polygon(_shape_outline(o), closed=True, fc="#5b7fbf", ec="#2d4d8a", alpha=0.9, zorder=3))
    if scene.shelf is not None:
        for b in scene.shelf.boxes:
            ax.add_patch(
                Polygon(_shape_outline(b), closed=True, fc="#b08a5a", ec="#6b5030", alpha=0.5, zorder=2)
            )
        slot = scene.shelf.T_world_slot
        ax.plot(*slot[:2, 3], marker="*", ms=12, color="#d62728", zorder=6, label="goal slot")
    if show_start:
        for s in scene.obj.shapes(scene.T_world_object_start):
            ax.add_patch(
                Polygon(_shape_outline(s), closed=True, fc="#3fae49", ec="#1f6b27", alpha=0.9, zorder=4)
            )
    if object_pose is not None:
        for s in scene.obj.shapes(scene.T_world_object(object_pose)):
            ax.add_patch(
                Polygon(
                    _shape_outline(s),
                    closed=True,
                    fc="none",
                    ec="#1f6b27",
                    ls="--",
                    lw=1.5,
                    zorder=5,
                )
            )
    base = scene.T_world_robot[:3, 3]
    ax.add_patch(Circle(base[:2], 0.2, fc="#cccccc", ec="#555555", zorder=2))
    yaw = np.arctan2(scene.T_world_robot[1, 0], scene.T_world_robot[0, 0])
    ax.arrow(
        base[0],
        base[1],
        0.15 * np.cos(yaw),
        0.15 * np.sin(yaw),
        width=0.01,
        color="#555555",
        zorder=3,
    )
    chain = scene.chain()
    sh = chain.link_poses(scene.start_q)[0, :, :3, 3]
    ax.plot(
        sh[:, 0],
        sh[:, 1],
        "-o",
        color="#444444",
        ms=2,
        lw=1,
        zorder=6,
        label=f"{chain.group} at start",
    )
    ax.set_aspect("equal")
    ax.set_xlabel("world x (m)")
    ax.set_ylabel("world y (m)")


def scene_figure(scene: Scene, path: str | Path) -> Path:
    fig, ax = new_figure(figsize=(6, 6))
    draw_scene(ax, scene)
    ax.autoscale_view()
    ax.set_title(f"{scene.name}: {scene.description}", fontsize=8, wrap=True)
    ax.legend(loc="upper left", fontsize=7)
    ax.relim()
    ax.autoscale()
    return save_figure(fig, path, dpi=120)

"""Variants of book_01 for the tests of narrow books and infeasible scenes, and an oracle of the
hand against the table (coal on the URDF's hand geometry, independent of the overhang band's own
search)."""

from __future__ import annotations

import numpy as np
import yaml

from pregrasp.scene import load_scene

BOOK_01 = load_scene("book_01").source


def variant(tmp_path, name: str, edit) -> str:
    doc = yaml.safe_load(open(BOOK_01))
    doc["name"] = name
    edit(doc)
    p = tmp_path / f"{name}.yaml"
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    return str(p)


def book_of_width(w: float):
    """book_01 with a book ``w`` wide: the scene's grasp holds its spine 2 cm deep, and its slot
    puts the spine 1 cm inside the shelf's opening (both as book_01's do for its 21 cm book)."""

    def edit(doc):
        doc["object"]["size"] = [0.28, w, 0.03]
        doc["object"]["grasp"]["xyz"] = [0.0, -0.015, round(w / 2 - 0.02, 4)]
        doc["bookshelf"]["slot"]["pose"]["xyz"] = [0.015, round(-0.14 + w / 2, 4), 1.10]

    return edit


def hand_table(task, T_g, o: float) -> float:
    """By coal here: the least distance between the hand holding the book by T_g with its spine
    ``o`` over the table's first edge (at the grasp and lifted by up to the smallest lift, every
    1 mm) and the table top."""
    import coal

    from pregrasp.chomp.constraints import table_edges
    from pregrasp.exact import coal_tf
    from pregrasp.push.contact import hand_bodies
    from pregrasp.robot.held import grasp_tool_pose

    s = task.scene
    table = s.table.box()
    edge = table_edges(s.table.size)[0]
    T = grasp_tool_pose(s.T_world_object(edge.pose_at(0.0, o, 0.5 * s.obj.footprint[1])), T_g)
    lifted = [T + np.pad([[h]], ((2, 1), (3, 0))) for h in np.arange(0.0, task.facts.lifts[-1] + 1e-9, 0.001)]
    return min(
        coal.distance(g, coal_tf(Tl @ Tg), coal.Box(*table.size), coal_tf(table.T_world_box),
                      coal.DistanceRequest(), coal.DistanceResult())
        for Tl in lifted for _, g, Tg in hand_bodies(s.robot, task.free_chain)
    )  # fmt: skip


def out_from_spine(d: float) -> np.ndarray:
    """T_z(d): a grasp T_g moved d out from the spine along the approach axis is T_z(d) T_g."""
    T = np.eye(4)
    T[2, 3] = d
    return T

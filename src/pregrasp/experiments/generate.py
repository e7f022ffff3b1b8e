"""Random book scenes, so the benchmark can run on scenes nobody tuned to.

The settings are a data file (``data/generator/book_scenes.yaml``: the template scene, the ranges
of the boxes on the table and of the book's start). Scene k of seed S draws from
``numpy.random.default_rng([S, k])``: the number of boxes, each box's footprint, height, place and
yaw, and the book's start pose; a draw is kept when

- every box lies on the table top (``edge_margin`` inside its edge), at least ``clearance`` from
  the book's start footprint and from the other boxes (exact box distances, coal);
- the file loads and validates like any scene (``load_scene``: the book stable on the table and
  clear of everything);
- the book start is reachable: a push from it reaches a pose of the start set S with a clear,
  liftable grasp (the Pre-Grasp pose exists).

Otherwise the scene redraws, up to ``attempts`` times. The same seed writes the same files.
"""

from __future__ import annotations

import copy
import math
import tempfile
from pathlib import Path

import numpy as np
import yaml

from ..errors import PregraspInputError
from ..exact import coal_shape, distance
from ..geometry import inverse, make_transform
from ..io import load_yaml, write_text_atomic
from ..scene.scene import load_scene, resolve_scene_path
from ..tasks import task_for

SETTINGS = Path(__file__).resolve().parents[1] / "data" / "generator" / "book_scenes.yaml"


def _range(node, key: str) -> tuple[float, float]:
    lo, hi = node.vector(key, 2)
    if lo > hi:
        raise node.error(key, f"is [{lo:g}, {hi:g}]", "[low, high] with low <= high")
    return lo, hi


def load_settings(path: str | Path = SETTINGS) -> dict:
    """The generator's settings, each field checked (errors name the file and the field)."""
    doc = load_yaml(path)
    doc.unknown_keys({"template", "obstacles", "book", "attempts"})
    ob, bk = doc.mapping("obstacles"), doc.mapping("book")
    ob.unknown_keys({"count", "size_xy", "height", "yaw", "edge_margin", "clearance"})
    bk.unknown_keys({"x", "y", "theta"})
    count = _range(ob, "count")
    if count[0] < 0 or any(c != int(c) for c in count):
        raise ob.error("count", f"is {list(count)}", "[low, high] whole numbers >= 0")
    return {
        "template": doc.string("template"),
        "count": (int(count[0]), int(count[1])),
        "size_xy": _range(ob, "size_xy"),
        "height": _range(ob, "height"),
        "yaw": _range(ob, "yaw"),
        "edge_margin": ob.number("edge_margin", nonnegative=True),
        "clearance": ob.number("clearance", nonnegative=True),
        "x": _range(bk, "x"),
        "y": _range(bk, "y"),
        "theta": _range(bk, "theta"),
        "attempts": int(doc.number("attempts", positive=True)),
        "source": str(path),
    }


def _box_distance(a, b) -> float:
    """Exact distance between two boxes (size (3,), T (4, 4)) by coal; negative when they overlap."""
    return distance(coal_shape("box", a[0]), a[1], coal_shape("box", b[0]), b[1])


def _object_boxes(scene, planar) -> list:
    """The object's box parts at table pose ``planar``: [(size (3,), T_table_part)]."""
    T_table_object = inverse(scene.table.T_world_table) @ scene.T_world_object(planar)
    return [(np.array(p.dims), T_table_object @ p.T_object_part) for p in scene.obj.parts if p.kind == "box"]


PLACEMENT_TRIES = 50  # draws of one box (size, place, yaw) before the whole scene is drawn again


def _draw(rng: np.random.Generator, st: dict, base):
    """One draw: the book's start (x, y, theta) and the boxes [(size (3,), xyz, yaw)], or None if
    some box found no place (on the top, clear of the book and the other boxes) in
    PLACEMENT_TRIES draws."""
    table_size = base.table.size
    start = [float(rng.uniform(*st[k])) for k in ("x", "y", "theta")]
    boxes, placed = [], _object_boxes(base, start)
    n = int(rng.integers(st["count"][0], st["count"][1] + 1))
    for _ in range(n):
        for _ in range(PLACEMENT_TRIES):
            sx, sy = (float(v) for v in rng.uniform(*st["size_xy"], size=2))
            h = float(rng.uniform(*st["height"]))
            yaw = float(rng.uniform(*st["yaw"]))
            # the footprint's half extent along the table axes, to keep it on the top
            ex = 0.5 * (abs(sx * math.cos(yaw)) + abs(sy * math.sin(yaw)))
            ey = 0.5 * (abs(sx * math.sin(yaw)) + abs(sy * math.cos(yaw)))
            hx = 0.5 * table_size[0] - ex - st["edge_margin"]
            hy = 0.5 * table_size[1] - ey - st["edge_margin"]
            if hx <= 0 or hy <= 0:
                continue
            x, y = float(rng.uniform(-hx, hx)), float(rng.uniform(-hy, hy))
            box = (np.array([sx, sy, h]), make_transform((x, y, 0.5 * h), (0, 0, yaw)))
            if all(_box_distance(box, other) >= st["clearance"] for other in placed):
                placed.append(box)
                boxes.append(((sx, sy, h), (x, y, 0.5 * h), yaw))
                break
        else:
            return None
    return start, boxes


def _scene_doc(template: dict, name: str, start, boxes, seed: int, k: int, attempt: int) -> dict:
    doc = copy.deepcopy(template)
    doc["name"] = name
    doc["description"] = (
        f"Generated (seed {seed}, scene {k}, draw {attempt}): {len(boxes)} box(es) on the table, "
        f"the book at ({start[0]:.3f}, {start[1]:.3f}, {start[2]:.3f})."
    )
    doc["obstacles"] = [
        {
            "name": f"box_{chr(ord('a') + i)}",
            "size": [round(v, 4) for v in size],
            "pose": {"xyz": [round(v, 4) for v in xyz], "rpy": [0.0, 0.0, round(yaw, 4)]},
        }
        for i, (size, xyz, yaw) in enumerate(boxes)
    ]
    doc["object"]["start"] = [round(v, 4) for v in start]
    return doc


def generate(
    out: str | Path, count: int, seed: int, settings: str | Path = SETTINGS, reachable=True
) -> list[Path]:
    """Write ``count`` random book scenes into directory ``out`` (``gen_<seed>_<k>.yaml``, each
    written whole or not at all); return their paths. ``reachable`` False skips the push check
    (faster; the scenes are then only valid, not necessarily solvable)."""

    if count < 1:
        raise PregraspInputError(None, "--count", f"is {count}", "a whole number >= 1")
    st = load_settings(settings)
    template_path = resolve_scene_path(st["template"])
    template = yaml.safe_load(template_path.read_text())
    base = load_scene(template_path)
    out = Path(out)
    written = []
    for k in range(count):
        rng = np.random.default_rng([seed, k])
        name = f"gen_{seed}_{k:02d}"
        for attempt in range(st["attempts"]):
            drawn = _draw(rng, st, base)
            if drawn is None:
                continue
            doc = _scene_doc(template, name, *drawn, seed, k, attempt)
            text = f"# {doc['description']}\n" + yaml.safe_dump(
                doc, sort_keys=False, default_flow_style=None, width=100
            )
            with tempfile.TemporaryDirectory() as d:
                trial = Path(d) / f"{name}.yaml"
                trial.write_text(text)
                try:
                    scene = load_scene(trial)
                except PregraspInputError:
                    continue
                if reachable and task_for(scene).pregrasp_pose()[0] is None:
                    continue
            path = out / f"{name}.yaml"
            write_text_atomic(path, text)
            written.append(path)
            break
        else:
            raise PregraspInputError(
                st["source"],
                "attempts",
                f"scene {k} of seed {seed}: no valid, reachable draw in {st['attempts']} attempts",
                "wider ranges, fewer or smaller boxes, or more attempts",
            )
    return written

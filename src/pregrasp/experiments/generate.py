"""Random book scenes, so the benchmark can run on scenes nobody tuned to.

The settings are a data file (``data/generator/book_scenes.yaml``: the template scene and the
ranges of what a user varies: the book's size, the table's place, height and yaw, the shelf's
place beside it, the boxes on the table and the book's start). Scene k of seed S draws from
``numpy.random.default_rng([S, k])``: the book (length, width, thickness; its mass from a density;
the grasp holding its spine as deep as the template's and the book centred between the fingers
as the template's is, the slot sized to it: its spine as far
inside the opening, its end on the same board), the table, the shelf, the number of boxes, each
box's footprint, height, place and yaw, and the book's start pose; a draw is kept when

- every box lies on the table top (``edge_margin`` inside its edge), at least ``clearance`` from
  the book's start footprint and from the other boxes (exact box distances, coal);
- the file loads and validates like any scene (``load_scene``: the book stable on the table and
  clear of everything, the robot at its start -- both arms -- clear of the table, the shelf, the
  boxes and the book).

Otherwise the scene redraws, up to ``attempts`` times. Every valid scene is kept, whether or not a
plan exists: :func:`claims` says which are infeasible (:meth:`pregrasp.tasks.Task.infeasibility`).
The same seed writes the same files.
"""

from __future__ import annotations

import copy
import math
import tempfile
from pathlib import Path

import numpy as np
import yaml

from ..errors import PregraspInputError
from ..exact import distance
from ..geometry import inverse, make_transform
from ..io import load_yaml, write_text_atomic
from ..scene.scene import load_scene, resolve_scene_path
from ..shapes import Shape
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
    doc.unknown_keys({"template", "obstacles", "book", "book_size", "table", "shelf", "attempts"})
    ob, bk = doc.mapping("obstacles"), doc.mapping("book")
    optional = {}
    for section, keys in (
        ("book_size", ("length", "width", "thickness")),
        ("table", ("distance", "height", "yaw")),
        ("shelf", ("offset_x", "offset_y")),
    ):
        if doc.raw(section, None) is None:
            continue
        node = doc.mapping(section)
        node.unknown_keys({*keys, "density"} if section == "book_size" else set(keys))
        optional[section] = {k: _range(node, k) for k in keys}
        if section == "book_size":
            optional[section]["density"] = node.number("density", positive=True, bound=2e4)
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
        **optional,
    }


def _box_distance(a, b) -> float:
    """Exact distance between two boxes (size (3,), T (4, 4)) by coal; negative when they overlap."""
    return distance(Shape("box", tuple(a[0])).coal(), a[1], Shape("box", tuple(b[0])).coal(), b[1])


def _object_boxes(scene, planar) -> list:
    """The object's box parts at table pose ``planar``: [(size (3,), T_table_part)]."""
    T_table_object = inverse(scene.table.T_world_table) @ scene.T_world_object(planar)
    return [(np.array(p.dims), T_table_object @ p.T_object_part) for p in scene.obj.parts if p.kind == "box"]


PLACEMENT_TRIES = 50  # draws of one box (size, place, yaw) before the whole scene is drawn again


def _draw_setting(rng: np.random.Generator, st: dict) -> dict:
    """The book's size, the table's place and the shelf's offset, each where the settings vary it
    (drawn in this order, a fixed number of draws each, so that a setting left out changes no
    other draw)."""
    out = {}
    for section in ("book_size", "table", "shelf"):
        if section in st:
            out[section] = {k: float(rng.uniform(*v)) for k, v in st[section].items() if k != "density"}
    return out


def _draw(rng: np.random.Generator, st: dict, base, setting: dict):
    """One draw: the book's start (x, y, theta) and the boxes [(size (3,), xyz, yaw)], or None if
    some box found no place (on the top, clear of the book and the other boxes) in
    PLACEMENT_TRIES draws."""
    table_size = base.table.size
    start = [float(rng.uniform(*st[k])) for k in ("x", "y", "theta")]
    if "book_size" in setting:  # the drawn book's footprint, not the template's
        b = setting["book_size"]
        size = np.array([b["length"], b["width"], b["thickness"]])
        placed = [(size, make_transform((start[0], start[1], 0.5 * size[2]), (0.0, 0.0, start[2])))]
    else:
        placed = _object_boxes(base, start)
    boxes = []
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


def _apply_setting(doc: dict, template: dict, setting: dict, st: dict) -> None:
    """The drawn book, table and shelf into a scene document made from ``template``."""
    if "book_size" in setting:
        b, obj = setting["book_size"], doc["object"]
        L0, W0, T0 = template["object"]["size"][:3]
        L, W, T = (round(b[k], 4) for k in ("length", "width", "thickness"))  # as the file holds them
        obj["size"] = [L, W, T]
        obj["mass"] = round(st["book_size"]["density"] * L * W * T, 4)
        # the spine as deep in the hand (the origin moves with the half width) and the book as
        # centred between the fingers (its mid-plane where the template's is)
        g = obj["grasp"]
        R = make_transform(rpy=g.get("rpy", (0.0, 0.0, 0.0)))[:3, :3]  # the book's axes in the tool's
        xyz = np.asarray(g["xyz"], float) + R @ np.array([0.0, (W - W0) / 2, (T0 - T) / 2])
        g["xyz"] = [round(float(v), 4) for v in xyz]
        if "bookshelf" in doc and "slot" in doc["bookshelf"]:
            s = doc["bookshelf"]["slot"]["pose"]["xyz"]  # spine as far in, the end on the same board
            doc["bookshelf"]["slot"]["pose"]["xyz"] = [
                s[0],
                round(s[1] - W0 / 2 + W / 2, 4),
                round(s[2] - L0 / 2 + L / 2, 4),
            ]
    if "table" in setting:
        t0, t = template["table"], setting["table"]
        c0, yaw0 = np.array(t0["center"], float), float(t0.get("yaw", 0.0))
        c1, yaw1 = np.round([t["distance"], c0[1]], 4), round(t["yaw"], 4)  # as the file holds them
        doc["table"]["center"] = [float(v) for v in c1]
        doc["table"]["height"] = round(t["height"], 4)
        doc["table"]["yaw"] = yaw1
        if "bookshelf" in doc:  # the shelf keeps its place beside the table (on the floor)
            pose = doc["bookshelf"]["pose"]
            p0 = np.array(pose["xyz"][:2], float)
            off = setting.get("shelf", {})
            rel = _rot2(-yaw0) @ (p0 - c0) + np.array([off.get("offset_x", 0.0), -off.get("offset_y", 0.0)])
            p1 = c1 + _rot2(yaw1) @ rel
            pose["xyz"] = [round(float(p1[0]), 4), round(float(p1[1]), 4), pose["xyz"][2]]
            rpy = list(pose.get("rpy", [0.0, 0.0, 0.0]))
            pose["rpy"] = [rpy[0], rpy[1], round(rpy[2] + yaw1 - yaw0, 6)]


def _rot2(a: float) -> np.ndarray:
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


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


def generate(out: str | Path, count: int, seed: int, settings: str | Path = SETTINGS) -> list[Path]:
    """Write ``count`` random book scenes into directory ``out`` (``gen_<seed>_<k>.yaml``, each
    written whole or not at all); return their paths. Every valid scene is kept, feasible or not
    (:func:`claims`)."""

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
            setting = _draw_setting(rng, st)
            drawn = _draw(rng, st, base, setting)
            if drawn is None:
                continue
            doc = _scene_doc(template, name, *drawn, seed, k, attempt)
            _apply_setting(doc, template, setting, st)
            text = f"# {doc['description']}\n" + yaml.safe_dump(
                doc, sort_keys=False, default_flow_style=None, width=100
            )
            with tempfile.TemporaryDirectory() as d:
                trial = Path(d) / f"{name}.yaml"
                trial.write_text(text)
                try:
                    load_scene(trial)
                except PregraspInputError:
                    continue
            path = out / f"{name}.yaml"
            write_text_atomic(path, text)
            written.append(path)
            break
        else:
            raise PregraspInputError(
                st["source"],
                "attempts",
                f"scene {k} of seed {seed}: no valid draw in {st['attempts']} attempts",
                "wider ranges, fewer or smaller boxes, or more attempts",
            )
    return written


def claims(paths) -> dict:
    """Per generated scene file: "infeasible: <claim>" (the task's evidence that no plan exists),
    "no claim" (a plan may exist), or "no task: <reason>" (the task could not be built, without a
    claim)."""
    from ..planners.result import StageError

    out = {}
    for p in paths:
        try:
            c = task_for(load_scene(p)).infeasibility()
        except StageError as e:
            out[str(p)] = f"infeasible: {e.evidence['claim']}" if e.evidence else f"no task: {e.reason}"
            continue
        out[str(p)] = f"infeasible: {c['claim']}" if c else "no claim"
    return out

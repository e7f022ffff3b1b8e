"""Scenes: YAML files describing the table, obstacles, bookshelf, object, robot and task.

The schema is documented in ``docs/scenes.md``; every field error names the file and field.

Frames: ``world`` (z up); the table frame ``T_world_table`` sits at the centre of the table top
(z = 0 on the surface); obstacles are given in the table frame unless ``frame: world``; the
bookshelf's boxes and slot in the shelf frame; object parts in the object frame, whose origin is
the centre of the object's footprint on its support surface (so an object resting on the table
has table-frame pose (x, y, 0) with yaw theta, and the start constraint (14) is h = 0).
"""

from __future__ import annotations

import dataclasses
import hashlib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from ..constants import STABILITY_MARGIN
from ..errors import PregraspInputError
from ..geometry import make_transform, planar_to_transform
from ..io import Node, load_yaml, note_read
from ..robot.loading import load_robot
from ..robot.model import ArmChain, RobotModel
from ..shapes import Shape, load_mesh
from .collision import Ball, Box, Capsule, CollisionWorld, Cylinder, MeshShape, placed

# Physical bounds, checked at load before anything is sized by the input (docs/scenes.md):
POSITION_BOUND = 100.0  # m: every position, and every obstacle or shelf box dimension
ANGLE_BOUND = 100.0  # rad: every angle
TABLE_BOUND = 4.0  # m: a side of the table top (the push lattice covers it at 1 cm)
TABLE_HEIGHT_BOUND = 3.0  # m: table height; its thickness at most 1 m
OBJECT_BOUND = 1.0  # m: a dimension of the manipulated object (something a hand pushes and grasps)
MASS_BOUND = 1e4  # kg: masses in (0, 1e4]
FRICTION_BOUND = 10.0  # friction coefficients in (0, 10]


def scenes_dir() -> Path:
    return Path(str(resources.files("pregrasp") / "data" / "scenes"))


def shipped_scenes() -> list[Path]:
    return sorted(scenes_dir().glob("*.yaml"))


@dataclass(frozen=True)
class Table:
    T_world_table: np.ndarray  # frame at the centre of the top surface
    size: np.ndarray  # (lx, ly) of the top, m
    thickness: float

    def __post_init__(self):  # a Table built through the API is held to the loader's bounds
        size = np.asarray(self.size, float)
        if (
            size.shape != (2,)
            or not np.all(np.isfinite(size))
            or np.any(size <= 0)
            or np.any(size > TABLE_BOUND)
        ):
            raise PregraspInputError(
                "<Table>",
                "size",
                f"is {np.asarray(self.size).tolist()}",
                f"two sides in (0, {TABLE_BOUND:g}] m",
            )
        if not (np.isfinite(self.thickness) and 0 < self.thickness <= 1.0):
            raise PregraspInputError(
                "<Table>", "thickness", f"is {self.thickness}", "a thickness in (0, 1] m"
            )
        T = np.asarray(self.T_world_table, float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise PregraspInputError("<Table>", "T_world_table", "is not a finite 4 x 4 pose", "a pose")

    @property
    def height(self) -> float:
        return float(self.T_world_table[2, 3])

    def box(self) -> Box:
        T = self.T_world_table @ make_transform((0, 0, -self.thickness / 2))
        return Box("table", T, np.array([self.size[0], self.size[1], self.thickness]))

    def contains_xy(self, xy: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Whether table-frame points (..., 2) lie on the top, at least ``margin`` inside."""
        xy = np.asarray(xy)
        return np.all(np.abs(xy) <= self.size / 2 - margin, axis=-1)


@dataclass(frozen=True)
class Part:
    """One rigid piece of the object (a box or a cylinder: :class:`pregrasp.shapes.Shape`), in the
    object frame."""

    name: str
    shape: Shape
    T_object_part: np.ndarray

    @property
    def kind(self) -> str:
        return self.shape.kind

    @property
    def dims(self) -> tuple:  # box: (lx, ly, lz); cylinder: (radius, length)
        return self.shape.dims


@dataclass(frozen=True)
class ObjectSpec:
    kind: str  # "book" | "drill"
    parts: tuple[Part, ...]
    mass: float  # kg
    com: np.ndarray  # centre of mass in the object frame, m
    mu_table: float
    mu_finger: float
    start: np.ndarray  # (x, y, theta) in the table frame
    T_tool_object: np.ndarray  # grasp transform T_g of (13)
    footprint: np.ndarray  # (lx, ly) of the support rectangle, centred at the object origin
    grasp_pinned: bool = False  # the scene's grasp is the only one (else one member of the task's set)

    def sphere_cover(self, tolerance: float = 0.015):
        """Spheres containing every part (object frame): centres (k, 3), radii (k,); see
        :mod:`pregrasp.robot.spheres` for the rule and ``tolerance`` (m of protrusion)."""
        from ..robot.spheres import cover_in_frame

        covers = [cover_in_frame(p.shape, p.T_object_part, tolerance) for p in self.parts]
        return np.concatenate([c.centers for c in covers]), np.concatenate([c.radii for c in covers])

    def extreme_points(self, n_rim: int = 16) -> np.ndarray:
        """Points (P, 3), object frame, whose convex hull contains every part (each part's
        :meth:`~pregrasp.shapes.Shape.hull_points`)."""
        return np.concatenate(
            [
                p.shape.hull_points(n_rim) @ p.T_object_part[:3, :3].T + p.T_object_part[:3, 3]
                for p in self.parts
            ]
        )

    MAX_SAMPLES_PER_PART = 200_000  # sample_points coarsens its spacing rather than exceed this

    def shapes(self, T_world_object: np.ndarray, prefix: str = "object") -> list:
        out = []
        for p in self.parts:
            T = T_world_object @ p.T_object_part
            name = f"{prefix}.{p.name}"
            out.append(placed(name, p.shape, T))
        return out

    def sample_points(
        self, T_world_object: np.ndarray, spacing: float = 0.01, shrink: float = 0.002
    ) -> np.ndarray:
        """Points filling the object (a grid in each part, pulled ``shrink`` inside), world frame."""
        pts = []
        for p in self.parts:
            if p.kind == "box":
                h = np.array(p.dims) / 2 - shrink
            else:
                r, L = p.dims
                h = np.array([r - shrink, r - shrink, L / 2 - shrink])
            h = np.maximum(h, 0.0)
            # at most MAX_SAMPLES_PER_PART points, whatever the part's size
            step = max(spacing, float(np.prod(2 * h + spacing) / self.MAX_SAMPLES_PER_PART) ** (1 / 3))
            axes = [np.linspace(-h[a], h[a], max(2, int(np.ceil(2 * h[a] / step)) + 1)) for a in range(3)]
            g = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
            if p.kind == "cylinder":
                g = g[np.hypot(g[:, 0], g[:, 1]) <= h[0]]
            pts.append(g @ p.T_object_part[:3, :3].T + p.T_object_part[:3, 3])
        P = np.concatenate(pts)
        return P @ T_world_object[:3, :3].T + T_world_object[:3, 3]


@dataclass(frozen=True)
class Shelf:
    T_world_shelf: np.ndarray
    boxes: tuple[Box, ...]  # world frame
    T_world_slot: np.ndarray  # goal pose of the object in the slot
    slot_size: np.ndarray
    # placement by insertion: the object is carried to a pre-place pose ``insert_length`` in front of
    # the slot (against ``insert_direction``, a world unit vector into the slot) and ``insert_rise``
    # above it, then moved along a straight line into the slot
    insert_direction: np.ndarray = field(default_factory=lambda: np.array([0.0, 1.0, 0.0]))
    insert_length: float = 0.15
    insert_rise: float = 0.02
    turned_over: bool = True  # the slot accepts the object turned over (about the y axis through its centre)

    def T_world_preplace(self) -> np.ndarray:
        T = self.T_world_slot.copy()
        T[:3, 3] += -self.insert_length * self.insert_direction + np.array([0.0, 0.0, self.insert_rise])
        return T


@dataclass(frozen=True)
class Goal:
    kind: str  # "shelf_slot" | "pose"
    T_world_object: np.ndarray


@dataclass(frozen=True)
class Scene:
    name: str
    source: Path
    description: str
    robot: RobotModel
    T_world_robot: np.ndarray
    arm: str
    start_q: np.ndarray
    q_other: dict  # joint values of the robot's other groups (stowed by default): static for planning
    table: Table
    obstacles: tuple[Box | Cylinder | Capsule | Ball | MeshShape, ...]
    shelf: Shelf | None
    obj: ObjectSpec
    goal: Goal
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    def chain(self) -> ArmChain:
        """The planning arm, placed at the robot's base pose."""
        if "chain" not in self._cache:
            self._cache["chain"] = self.robot.chain(self.arm).placed(self.T_world_robot)
        return self._cache["chain"]

    def for_arm(self, arm: str) -> Scene:
        """The same scene seen from another arm group of the robot: ``arm`` moves, starting from
        where the scene holds it (its value in ``q_other``), and every other group is static, the
        planning arm at its start configuration. The pushing arm of a bimanual push plans in it."""
        if arm == self.arm:
            return self
        g = self.robot.groups[arm]
        start = np.array([self.q_other[j] for j in g.joints])
        others = {j: v for j, v in self.q_other.items() if j not in set(g.joints)}
        others.update(zip(self.chain().joint_names, self.start_q, strict=True))
        return dataclasses.replace(self, arm=arm, start_q=start, q_other=others, _cache={})

    def static_shapes(self) -> list[Box | MeshShape]:
        """The table, the obstacles (boxes and meshes) and the shelf's boxes."""
        shapes = [self.table.box(), *self.obstacles]
        if self.shelf is not None:
            shapes += list(self.shelf.boxes)
        return shapes

    def arm_world(self, chain: ArmChain | None = None):
        """What the planning arm's spheres (``chain``, default :meth:`chain`) are checked against:
        the scene's boxes and every link of the robot the arm does not move, at home, exactly;
        cached per chain."""
        from .arm_world import ArmWorld

        chain = self.chain() if chain is None else chain
        key = ("arm_world", id(chain))
        if key not in self._cache:
            self._cache[key] = (chain, ArmWorld.build(self.static_shapes(), self.robot, chain, self.q_other))
        return self._cache[key][1]

    def support_top(self, name: str) -> float:
        """World z of the top face of an upright static box (the table's is the table height)."""
        for b in self.static_shapes():
            if b.name == name and isinstance(b, Box):
                return float(b.T_world_box[2, 3] + 0.5 * np.abs(b.T_world_box[2, :3]) @ b.size)
        raise KeyError(name)

    def collision_world(self, resolution: float = 0.01) -> CollisionWorld:
        """The static world (table, obstacles, shelf): exact boxes, a mesh as its sphere cover;
        cached per resolution."""
        key = ("world", resolution)
        if key not in self._cache:
            self._cache[key] = CollisionWorld(self.static_shapes(), resolution=resolution)
        return self._cache[key]

    def T_world_object(self, planar) -> np.ndarray:
        """World pose of the object resting on the table at table-frame (x, y, theta)."""
        return self.table.T_world_table @ planar_to_transform(*planar)

    def T_world_object_batch(self, planar: np.ndarray) -> np.ndarray:
        """World poses (M, 4, 4) of the object resting at table-frame poses (M, 3)."""
        planar = np.atleast_2d(planar)
        T = np.tile(np.eye(4), (len(planar), 1, 1))
        c, s = np.cos(planar[:, 2]), np.sin(planar[:, 2])
        T[:, 0, 0], T[:, 0, 1], T[:, 1, 0], T[:, 1, 1] = c, -s, s, c
        T[:, 0, 3], T[:, 1, 3] = planar[:, 0], planar[:, 1]
        return self.table.T_world_table @ T

    @property
    def T_world_object_start(self) -> np.ndarray:
        return self.T_world_object(self.obj.start)

    def fingerprint(self) -> str:
        """A digest of everything the scene says (robot included; caches excluded), computed from
        the current contents: two scenes with equal fingerprints plan alike, and a scene changed in
        any way (a field replaced, an array edited in place) gets a new one."""
        h = hashlib.sha256()
        _digest(self, h)
        return h.hexdigest()


def _digest(v, h) -> None:
    """Feed a canonical serialization of ``v`` (dataclasses, mappings, sequences, arrays, scalars)
    to the hash ``h``; dataclass fields declared ``compare=False`` (caches) are skipped."""
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        h.update(f"<{type(v).__name__}".encode())
        for f in dataclasses.fields(v):
            if f.compare:
                h.update(f.name.encode())
                _digest(getattr(v, f.name), h)
        h.update(b">")
    elif isinstance(v, dict):
        h.update(b"{")
        for k in sorted(v, key=_canonical):
            _digest(k, h)
            _digest(v[k], h)
        h.update(b"}")
    elif isinstance(v, list | tuple):
        h.update(b"[")
        for x in v:
            _digest(x, h)
        h.update(b"]")
    elif isinstance(v, frozenset | set):
        h.update(b"(")
        for x in sorted(v, key=_canonical):
            _digest(x, h)
        h.update(b")")
    elif isinstance(v, np.ndarray):
        a = np.ascontiguousarray(v)
        h.update(f"a{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    else:
        h.update(f"{type(v).__name__}:{v!r};".encode())


def _canonical(v) -> bytes:
    """An order key for the members of a set or the keys of a mapping that does not depend on the
    process: their own digest (a repr would not do: a set's repr, e.g. of a frozenset pair in the
    robot's disabled collision pairs, follows string hashing, which differs per process)."""
    h = hashlib.sha256()
    _digest(v, h)
    return h.digest()


# ----------------------------------------------------------------------------------------------
# Loading


def resolve_scene_path(name_or_path: str | Path) -> Path:
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml"):
        if not p.exists():
            raise PregraspInputError(p, "<file>", "does not exist", "a path to a scene YAML file")
        return p
    shipped = scenes_dir() / f"{name_or_path}.yaml"
    if shipped.exists():
        return shipped
    names = ", ".join(s.stem for s in shipped_scenes())
    raise PregraspInputError(
        name_or_path,
        "scene",
        f"no shipped scene is called {str(name_or_path)!r}",
        f"one of {names}, or a path to a .yaml file",
    )


def load_scene(name_or_path: str | Path, robots=None) -> Scene:
    """Load and validate a scene by shipped name (``book_01``) or by path. ``robots``: a
    :class:`~pregrasp.robot.loading.RobotCache` to take the scene's robot from (else it is loaded
    anew)."""
    path = resolve_scene_path(name_or_path)
    doc = load_yaml(path)
    doc.unknown_keys({"name", "description", "robot", "table", "obstacles", "bookshelf", "object", "task"})

    rn = doc.mapping("robot")
    rn.unknown_keys({"name", "base", "arm", "start", "other_arms"})
    rname = rn.string("name")
    rpath = Path(rname)
    if rpath.suffix in (".yaml", ".yml", ".urdf") and not rpath.is_absolute():
        rname = str(path.parent / rpath)
    try:
        robot = load_robot(rname) if robots is None else robots.get(rname)
    except PregraspInputError as e:
        if e.source == rname and e.field == "robot":  # no such robot
            raise rn.error("name", e.problem, e.expected) from None
        raise PregraspInputError(
            path, f"robot.name -> {e.source}: {e.field}", e.problem, e.expected
        ) from None
    T_world_robot = _pose(rn, "base", optional=True)
    arm = rn.string("arm", next(iter(robot.groups)))
    if arm not in robot.groups:
        raise rn.error(
            "arm",
            f"{arm!r} is not an arm group of {robot.name}",
            "one of " + ", ".join(robot.groups),
        )
    chain = robot.chain(arm)
    start = rn.raw("start", "home")
    if start == "home":
        start_q = chain.home.copy()
    else:
        start_q = np.array(rn.vector("start", chain.dof))  # its limits: check_scene

    q_other = robot.other_arms(arm, rn.string("other_arms", "stow", choices=("stow", "home")))

    tn = doc.mapping("table")
    tn.unknown_keys({"center", "yaw", "size", "height", "thickness"})
    cx, cy = tn.vector("center", 2, bound=POSITION_BOUND, unit=" m")
    height = tn.number("height", positive=True, bound=TABLE_HEIGHT_BOUND, unit=" m")
    yaw = tn.number("yaw", 0.0, bound=ANGLE_BOUND, unit=" rad")
    T_world_table = make_transform((cx, cy, height), (0, 0, yaw))
    table = Table(
        T_world_table,
        np.array(tn.vector("size", 2, positive=True, bound=TABLE_BOUND, unit=" m")),
        tn.number("thickness", 0.04, positive=True, bound=1.0, unit=" m"),
    )

    obstacles = tuple(
        _obstacle(o, f"obstacle {i}", T_world_table, path.parent)
        for i, o in enumerate(doc.nodes("obstacles", []))
    )

    shelf = None
    if doc.has("bookshelf"):
        sn = doc.mapping("bookshelf")
        sn.unknown_keys({"pose", "boxes", "slot"})
        T_ws = _pose(sn, "pose")
        boxes = tuple(_box(b, f"shelf {i}", T_ws) for i, b in enumerate(sn.nodes("boxes")))
        slot = sn.mapping("slot")
        slot.unknown_keys({"pose", "size", "insertion", "turned_over"})
        ins = slot.mapping("insertion", optional=True)
        ins.unknown_keys({"direction", "length", "rise"})
        direction = np.array(ins.vector("direction", 3, [0.0, 1.0, 0.0], bound=POSITION_BOUND))
        if np.linalg.norm(direction) < 1e-9:
            raise ins.error(
                "direction", "is the zero vector", "a direction into the slot, in the shelf frame"
            )
        shelf = Shelf(
            T_ws,
            boxes,
            T_ws @ _pose(slot, "pose"),
            np.array(slot.vector("size", 3, positive=True, bound=POSITION_BOUND, unit=" m")),
            T_ws[:3, :3] @ (direction / np.linalg.norm(direction)),
            ins.number("length", 0.15, positive=True, bound=10.0, unit=" m"),
            ins.number("rise", 0.02, nonnegative=True, bound=10.0, unit=" m"),
            slot.boolean("turned_over", True),
        )

    obj = _object(doc.mapping("object"))
    goal = _goal(doc.mapping("task"), shelf)
    scene = Scene(
        doc.string("name", path.stem),
        path,
        doc.string("description", ""),
        robot,
        T_world_robot,
        arm,
        start_q,
        q_other,
        table,
        obstacles,
        shelf,
        obj,
        goal,
    )
    check_scene(scene)
    return scene


def _pose(node: Node, key: str, optional: bool = False, keys=("xyz", "rpy")) -> np.ndarray:
    if optional and not node.has(key):
        return np.eye(4)
    p = node.mapping(key)
    p.unknown_keys(set(keys))
    return make_transform(
        p.vector("xyz", 3, [0.0, 0.0, 0.0], bound=POSITION_BOUND, unit=" m"),
        p.vector("rpy", 3, [0.0, 0.0, 0.0], bound=ANGLE_BOUND, unit=" rad"),
    )


def _box(node: Node, default_name: str, T_world_frame: np.ndarray, allow_frame: bool = False) -> Box:
    node.unknown_keys({"name", "type", "size", "pose", "frame"} if allow_frame else {"name", "size", "pose"})
    T = T_world_frame
    if allow_frame and node.string("frame", "table", choices=("table", "world")) == "world":
        T = np.eye(4)
    return Box(
        node.string("name", default_name),
        T @ _pose(node, "pose"),
        np.array(node.vector("size", 3, positive=True, bound=POSITION_BOUND, unit=" m")),
    )


MESH_BOUND = 10.0  # m: a mesh obstacle's hull fits in a box this large


def _obstacle(node: Node, default_name: str, T_world_table: np.ndarray, folder: Path):
    """An obstacle of any shape kind (docs/scenes.md): a box (``size``; the default), a
    ``type: cylinder`` or ``type: capsule`` (``radius``, ``length``, along its z; a capsule's
    length is its axis segment's), a ``type: sphere`` (``radius``) or a ``mesh: file``; ``pose``
    places its centre (a mesh: its file's frame), in the table frame unless ``frame: world``."""
    if node.has("mesh"):
        return _mesh_obstacle(node, default_name, T_world_table, folder)
    kind = node.string("type", "box", choices=("box", "cylinder", "capsule", "sphere"))
    if kind == "box":
        return _box(node, default_name, T_world_table, allow_frame=True)
    keys = {"cylinder": {"radius", "length"}, "capsule": {"radius", "length"}, "sphere": {"radius"}}[kind]
    node.unknown_keys({"name", "type", "pose", "frame", *keys})
    T = np.eye(4) if node.string("frame", "table", choices=("table", "world")) == "world" else T_world_table
    dims = tuple(
        node.number(k, positive=True, bound=POSITION_BOUND, unit=" m")
        for k in ("radius", "length")
        if k in keys
    )
    return placed(node.string("name", default_name), Shape(kind, dims), T @ _pose(node, "pose"))


def _mesh_obstacle(node: Node, default_name: str, T_world_table: np.ndarray, folder: Path) -> MeshShape:
    """An obstacle read from a mesh file (relative to the scene's folder), scaled; ``pose`` places
    the file's own frame, in the table frame unless ``frame: world``."""
    node.unknown_keys({"name", "mesh", "scale", "pose", "frame"})
    T = np.eye(4) if node.string("frame", "table", choices=("table", "world")) == "world" else T_world_table
    rel = node.string("mesh")
    file = Path(rel) if Path(rel).is_absolute() else folder / rel
    if isinstance(node.raw("scale", 1.0), list):
        factors = tuple(node.vector("scale", 3, positive=True, bound=MESH_BOUND))
    else:
        factors = (node.number("scale", 1.0, positive=True, bound=MESH_BOUND),) * 3
    if not file.is_file():
        raise node.error(
            "mesh",
            f"names {str(file)!r}, which is not a file",
            "a mesh file (STL, OBJ, DAE, PLY) beside the scene",
        )
    note_read(file)
    try:
        mesh = load_mesh(file, factors)
    except ValueError as e:
        raise node.error("mesh", f"{str(file)!r} {e}", "a mesh file with a volume") from None
    if np.any(2 * mesh.half > MESH_BOUND):
        raise node.error(
            "scale",
            f"makes the mesh {np.round(2 * mesh.half, 2).tolist()} m",
            f"sizes up to {MESH_BOUND:g} m",
        )
    return MeshShape(
        node.string("name", default_name), T @ _pose(node, "pose") @ make_transform(mesh.centre), mesh
    )


def _object(on: Node) -> ObjectSpec:
    on.unknown_keys(
        {
            "type",
            "size",
            "parts",
            "mass",
            "com",
            "mu_table",
            "mu_finger",
            "start",
            "grasp",
            "footprint",
        }
    )
    kind = on.string("type", choices=("book", "drill"))
    if kind == "book":
        size = on.vector("size", 3, positive=True, bound=OBJECT_BOUND, unit=" m")
        parts = (Part("book", Shape("box", tuple(size)), make_transform((0, 0, size[2] / 2))),)
        com = np.array([0.0, 0.0, size[2] / 2])
        footprint = np.array(size[:2])
    else:
        parts = []
        for i, pn in enumerate(on.nodes("parts")):
            pn.unknown_keys({"name", "type", "size", "radius", "length", "pose"})
            pk = pn.string("type", choices=("box", "cylinder"))
            dims = (
                tuple(pn.vector("size", 3, positive=True, bound=OBJECT_BOUND, unit=" m"))
                if pk == "box"
                else (
                    pn.number("radius", positive=True, bound=OBJECT_BOUND, unit=" m"),
                    pn.number("length", positive=True, bound=OBJECT_BOUND, unit=" m"),
                )
            )
            parts.append(Part(pn.string("name", f"part{i}"), Shape(pk, dims), _pose(pn, "pose")))
        parts = tuple(parts)
        com = np.array(on.vector("com", 3, bound=OBJECT_BOUND, unit=" m"))
        footprint = np.array(on.vector("footprint", 2, positive=True, bound=OBJECT_BOUND, unit=" m"))
    start = np.array(on.vector("start", 3, bound=min(POSITION_BOUND, ANGLE_BOUND)))  # m, m, rad
    if not parts:
        raise on.error("parts", "is empty", "at least one box or cylinder")
    return ObjectSpec(
        kind,
        parts,
        on.number("mass", positive=True, bound=MASS_BOUND, unit=" kg"),
        com,
        on.number("mu_table", positive=True, bound=FRICTION_BOUND),
        on.number("mu_finger", positive=True, bound=FRICTION_BOUND),
        start,
        _pose(on, "grasp", keys={"xyz", "rpy", "pinned"}),
        footprint,
        on.mapping("grasp").boolean("pinned", False),
    )


def _goal(tn: Node, shelf: Shelf | None) -> Goal:
    tn.unknown_keys({"goal", "pose"})
    kind = tn.string("goal", choices=("shelf_slot", "pose"))
    if kind == "shelf_slot":
        if shelf is None:
            raise tn.error(
                "goal",
                "is 'shelf_slot' but the scene has no bookshelf",
                "a bookshelf section, or goal: pose",
            )
        return Goal(kind, shelf.T_world_slot)
    return Goal(kind, _pose(tn, "pose"))


def check_scene(scene: Scene) -> None:
    """The checks a scene passes beyond its fields' formats, for a loaded scene and for one built or
    modified through the API alike (PregraspInputError naming the scene's file and the field): the
    robot's start inside its limits, every box finite and within the bounds, the object's centre
    of mass on the table top and its start clear of every obstacle."""
    src = scene.source

    def err(fld, problem, expected):
        return PregraspInputError(src, fld, problem, expected)

    chain = scene.robot.chain(scene.arm)
    q = np.asarray(scene.start_q, float)
    if q.shape != (chain.dof,) or not np.all(np.isfinite(q)):
        raise err("robot.start", f"is {q.tolist()}", f"{chain.dof} finite joint values")
    bad = np.flatnonzero((q < chain.lower - 1e-9) | (q > chain.upper + 1e-9))
    if len(bad):
        i = int(bad[0])
        raise err(
            f"robot.start[{i}]",
            f"is {q[i]:g}, outside {chain.joint_names[i]}'s limits",
            f"a value in [{chain.lower[i]:g}, {chain.upper[i]:g}]",
        )
    for b in [*scene.obstacles, *(scene.shelf.boxes if scene.shelf else ())]:
        if not isinstance(b, Box):  # a mesh, a cylinder, a sphere: sized where they were read
            if not np.all(np.isfinite(b.pose)) or not np.all(np.isfinite(b.shape.half)):
                raise err(f"{b.shape.kind} {b.name}", "is not finite", "a finite pose and size")
            continue
        size, T = np.asarray(b.size, float), np.asarray(b.T_world_box, float)
        ok = size.shape == (3,) and np.all(np.isfinite(size)) and np.all(size > 0)
        if not (ok and np.all(size <= POSITION_BOUND) and np.all(np.isfinite(T))):
            raise err(
                f"box {b.name}.size", f"is {size.tolist()}", f"three sizes in (0, {POSITION_BOUND:g}] m"
            )
    if scene.goal.kind == "shelf_slot" and scene.shelf is None:
        raise err(
            "task.goal",
            "is 'shelf_slot' but the scene has no bookshelf",
            "a bookshelf section, or goal: pose",
        )
    o = scene.obj
    if not (np.isfinite(o.mass) and 0 < o.mass <= MASS_BOUND):
        raise err("object.mass", f"is {o.mass}", f"a mass in (0, {MASS_BOUND:g}] kg")
    start = np.asarray(o.start, float)
    if start.shape != (3,) or not np.all(np.isfinite(start)):
        raise err("object.start", f"is {start.tolist()}", "(x, y, theta): three finite numbers")
    x, y, th = start
    c, s_ = np.cos(th), np.sin(th)
    com_xy = np.array([x, y]) + np.array([[c, -s_], [s_, c]]) @ np.asarray(o.com, float)[:2]
    if not scene.table.contains_xy(com_xy, STABILITY_MARGIN):
        raise err(
            "object.start",
            f"puts the object's centre of mass at table ({com_xy[0]:.3f}, {com_xy[1]:.3f}) m, "
            f"off the {scene.table.size[0]:g} x {scene.table.size[1]:g} m table top",
            f"a pose with the centre of mass at least {STABILITY_MARGIN} m inside the top",
        )
    others = [*scene.obstacles] + (list(scene.shelf.boxes) if scene.shelf else [])
    pts = o.sample_points(scene.T_world_object_start) if others else None
    for b in others:
        d = b.signed_distance(pts)
        if d.min() < 0:
            raise err(
                "object.start",
                f"puts the object inside {b.name} (penetration {-d.min() * 100:.1f} cm)",
                "a start pose clear of every obstacle",
            )
    contact = start_contact(scene)
    if contact is not None:
        link, shape, d = contact
        moved = scene.robot.moved_links(scene.chain().joint_names)
        where = "robot.start" if link in moved else "robot.other_arms"
        if shape.startswith("object."):
            where = "object.start"
        raise err(
            where,
            f"puts the robot's link {link} {-d * 100:.1f} cm into {shape} (the robot at its start: "
            f"the planning arm at robot.start, its other groups at robot.other_arms)",
            "a start with every link of the robot clear of the table, the shelf, the obstacles and "
            "the object",
        )


START_TOLERANCE = 1e-4  # m: a link may touch a shape at the start by this much (the exact check's)


def start_contact(scene: Scene, tolerance: float = START_TOLERANCE) -> tuple[str, str, float] | None:
    """The deepest pair (robot link, shape, signed distance) of the robot at its start (the
    planning arm at ``start_q``, every other joint at ``q_other``) that penetrates the table, a
    shelf board, an obstacle or the object at its start by more than ``tolerance``; None when the
    robot starts clear. Exact (coal, a mesh as its hull, as the exact check sees it); pairs whose
    bounding boxes are apart are not asked."""
    from ..exact import distance
    from .arm_world import link_of

    chain = scene.chain()
    q = {**scene.q_other, **dict(zip(chain.joint_names, scene.start_q, strict=True))}
    poses = scene.robot.link_poses(q, chain.T_world_root)
    links = [placed(g.link, g.shape, poses[g.link] @ g.T_link_geom) for g in scene.robot.geometry]
    others = [*scene.static_shapes(), *scene.obj.shapes(scene.T_world_object_start)]
    boxes = [b.bounds() for b in others]
    coals: dict = {}  # each other shape's coal shape, made once when first asked
    worst = None
    for a in links:
        lo_a, hi_a = a.bounds()
        ca = None
        for i, (b, (lo_b, hi_b)) in enumerate(zip(others, boxes, strict=True)):
            if np.any(lo_a > hi_b + tolerance) or np.any(lo_b > hi_a + tolerance):
                continue
            ca = a.shape.coal() if ca is None else ca
            cb = coals[i] = coals.get(i) or b.shape.coal()
            d = distance(ca, a.pose, cb, b.pose)
            if d < -tolerance and (worst is None or d < worst[2]):
                worst = (link_of(a.name), b.name, d)
    return worst

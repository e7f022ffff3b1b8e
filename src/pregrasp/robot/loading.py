"""Loading robots: a shipped name, a robot YAML file (groups, homes, collision data) over its URDF,
or any URDF with its chain's end named; self-collision exclusions from the robot file, an SRDF,
or computed. Every field is validated; an error names the file and the field.
"""

from __future__ import annotations

import dataclasses
import re
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import PregraspInputError
from ..io import Node, file_digest, load_yaml, note_read, track_reads
from ..shapes import Shape, load_mesh
from .drives import parse_drives
from .limits import parse_limits
from .model import (
    JOINT_TYPES,
    POSITION_MARGIN,
    URDF_BOUND,
    Geometry,
    GroupSpec,
    HandSpec,
    Joint,
    RobotModel,
    Sphere,
    topological_links,
)
from .packages import resolve_uri
from .spheres import SPHERE_TOLERANCE, cover_geometry, coverage_gaps


def robots_dir() -> Path:
    return Path(str(resources.files("pregrasp") / "data" / "robots"))


def shipped_robots() -> list[str]:
    """The robot files shipped with the package (those naming a URDF; the others are their parts)."""
    return sorted(p.stem for p in robots_dir().glob("*.yaml") if _URDF_KEY.search(p.read_text()))


_URDF_KEY = re.compile(r"^urdf:", re.M)


def load_robot(
    name_or_path: str | Path, tool: str | None = None, base: str | None = None, srdf: str | Path | None = None
) -> RobotModel:
    """Load a shipped robot by name (``wam7``, ``herb``, ``arms``), a robot YAML file, or any URDF
    by path: then the movable joints from ``base`` (default: the root) to ``tool`` form one group
    ``arm``; ``tool`` may be left out only when the movable joints form one serial chain (a tree
    names its chain's end); spheres are generated from the collision primitives; self-collision
    exclusions come from ``srdf`` (MoveIt's disable_collisions) or are computed.

    Every call reads the files anew (no cache: about 30 ms for HERB); hold the model to reuse it."""
    p = Path(name_or_path)
    if (tool is not None or base is not None or srdf is not None) and p.suffix != ".urdf":
        raise PregraspInputError(
            p, "tool", "is given for a robot file", "tool and base only with a .urdf path"
        )
    if p.suffix in (".yaml", ".yml") and p.exists():
        return _load_robot_yaml(p)
    if p.suffix == ".urdf":
        if not p.exists():
            raise PregraspInputError(p, "<file>", "does not exist", "a path to a URDF file")
        return _load_plain_urdf(p, tool, base, srdf)
    shipped = robots_dir() / f"{name_or_path}.yaml"
    if shipped.exists():
        return _load_robot_yaml(shipped)
    raise PregraspInputError(
        name_or_path,
        "robot",
        f"unknown robot {str(name_or_path)!r}",
        "one of " + ", ".join(shipped_robots()) + ", or a path to a .urdf or robot .yaml file",
    )


class RobotCache:
    """Robots by the content of every file their loading read (robot YAML, URDF, SRDF, sphere and
    drive files), held by the caller (e.g. a TaskCache, or a test that loads many scenes of one
    robot): an unchanged robot is not parsed again, a file changed in any way is."""

    def __init__(self):
        self._robots: dict = {}  # (resolved path, options) -> (((file, sha256), ...), RobotModel)

    def get(self, name_or_path, tool=None, base=None, srdf=None) -> RobotModel:
        key = (str(name_or_path), tool, base, None if srdf is None else str(Path(srdf).resolve()))
        hit = self._robots.get(key)
        if hit is not None and all(file_digest(f) == d for f, d in hit[0]):
            return hit[1]
        with track_reads() as files:
            model = load_robot(name_or_path, tool, base, srdf)
            files.append(model.urdf_path)
        self._robots[key] = (tuple((str(f), file_digest(f)) for f in dict.fromkeys(files)), model)
        return model


def _parse_urdf(path: Path, package_paths=()):
    """A URDF's kinematic tree and collision geometry, checked: (name, root, links, joints,
    parent_joint, geometry, inertials, package_dirs)."""
    robot = _read_urdf(path).robot
    if not robot.links:
        raise PregraspInputError(path, "robot", "has no links", "a URDF with at least one link")
    joints = {j.name: _joint(j, path) for j in robot.joints}
    root = _single_tree(robot, joints, path)
    packages: dict = {}  # the packages the meshes' URIs name, as they resolved
    geometry = tuple(
        _collision(lk.name, c, path, package_paths, packages) for lk in robot.links for c in lk.collisions
    )
    parent_joint = {j.child: j.name for j in joints.values()}
    inertials = {}
    for lk in robot.links:
        if lk.inertial is not None and lk.inertial.mass:
            T = np.eye(4) if lk.inertial.origin is None else np.asarray(lk.inertial.origin, float)
            inertials[lk.name] = (float(lk.inertial.mass), T[:3, 3].copy())
    names = tuple(lk.name for lk in robot.links)
    return robot.name, root, names, joints, parent_joint, geometry, inertials, package_dirs(packages)


def _read_urdf(path: Path):
    """yourdfpy's URDF of a file that is well-formed XML (yourdfpy silently recovers from broken
    XML: it is refused first)."""
    import yourdfpy
    from lxml import etree

    note_read(path)
    try:
        etree.parse(str(path), etree.XMLParser(recover=False))
    except (OSError, etree.XMLSyntaxError) as e:
        raise PregraspInputError(
            path, "<file>", f"is not a readable URDF ({e})", "a well-formed URDF robot description"
        ) from None
    try:
        return yourdfpy.URDF.load(
            str(path),
            build_scene_graph=False,
            build_collision_scene_graph=False,
            load_meshes=False,
            load_collision_meshes=False,
        )
    except Exception as e:  # yourdfpy raises lxml / value errors of many kinds
        raise PregraspInputError(
            path,
            "<file>",
            f"is not a readable URDF ({type(e).__name__}: {e})",
            "a well-formed URDF robot description",
        ) from None


def _joint(j, path: Path) -> Joint:
    """One URDF joint, its type, axis, origin and limits checked."""
    if j.type not in JOINT_TYPES:
        raise PregraspInputError(
            path, f"joint {j.name}.type", f"is {j.type!r}", "fixed, revolute, continuous or prismatic"
        )
    origin = np.eye(4) if j.origin is None else np.asarray(j.origin, float)
    axis = np.array([1.0, 0.0, 0.0]) if j.axis is None else np.asarray(j.axis, float)
    if j.type != "fixed" and np.linalg.norm(axis) < 1e-12:
        raise PregraspInputError(path, f"joint {j.name}.axis", "is zero", "a non-zero axis")
    axis = axis / max(np.linalg.norm(axis), 1e-12)
    lim = j.limit
    if j.type == "continuous" or lim is None or lim.lower is None or lim.upper is None:
        lo, hi = (-np.pi, np.pi) if j.type != "prismatic" else (-1.0, 1.0)
    else:
        lo, hi = float(lim.lower), float(lim.upper)
    vel = float(lim.velocity) if lim is not None and lim.velocity else 1.0
    eff = float(lim.effort) if lim is not None and lim.effort else np.inf
    if not (np.all(np.isfinite(origin)) and np.all(np.abs(origin[:3, 3]) <= URDF_BOUND)):
        raise PregraspInputError(
            path, f"joint {j.name}.origin", "is not a finite pose", f"xyz within {URDF_BOUND:g} m, finite rpy"
        )
    if not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi and abs(lo) <= 1e3 and abs(hi) <= 1e3):
        raise PregraspInputError(
            path, f"joint {j.name}.limit", f"is [{lo:g}, {hi:g}]", "finite limits, lower <= upper"
        )
    return Joint(j.name, j.type, j.parent, j.child, origin, axis, lo, hi, vel, eff)


def _single_tree(robot, joints: dict[str, Joint], path: Path) -> str:
    """The root link of the joints' tree over every link (refused: a joint naming an unknown link,
    a link the child of two joints, several roots, a cycle)."""
    link_names = {lk.name for lk in robot.links}
    parent_of: dict[str, str] = {}
    for j in joints.values():
        for end in ("parent", "child"):
            if getattr(j, end) not in link_names:
                raise PregraspInputError(
                    path,
                    f"joint {j.name}.{end}",
                    f"names the link {getattr(j, end)!r}, which the URDF does not define",
                    "the name of one of its links",
                )
        if j.child in parent_of:
            raise PregraspInputError(
                path,
                f"joint {j.name}.child",
                f"makes {j.child!r} the child of a second joint ({parent_of[j.child]} is the first)",
                "a tree: every link the child of at most one joint",
            )
        parent_of[j.child] = j.name
    roots = [lk.name for lk in robot.links if lk.name not in parent_of]
    if len(roots) != 1:
        raise PregraspInputError(
            path,
            "robot",
            f"has {len(roots)} root links {roots[:5]}" + (" (its joints form a cycle)" if not roots else ""),
            "a single tree with exactly one root link",
        )
    reached = set(topological_links(roots[0], joints))
    if reached != link_names:
        lost = sorted(link_names - reached)
        raise PregraspInputError(
            path,
            f"link {lost[0]}",
            "is not connected to the root (its joints form a cycle)",
            "a single tree with exactly one root link",
        )
    return roots[0]


def _collision(link: str, c, path: Path, package_paths, packages: dict) -> Geometry:
    """One collision element of a link as its Geometry (a mesh read and centred on its hull's
    box; the package its URI names recorded in ``packages``), its sizes checked."""
    g = c.geometry
    T = np.eye(4) if c.origin is None else np.asarray(c.origin, float)
    if g.box is not None:
        geom = Geometry(link, Shape("box", tuple(map(float, g.box.size))), T)
    elif g.cylinder is not None:
        geom = Geometry(link, Shape("cylinder", (float(g.cylinder.radius), float(g.cylinder.length))), T)
    elif g.sphere is not None:
        geom = Geometry(link, Shape("sphere", (float(g.sphere.radius),)), T)
    elif getattr(g, "mesh", None) is not None:
        field = f"link {link!r} collision mesh"
        mesh_path = resolve_uri(g.mesh.filename, path, field, package_paths, packages)
        note_read(mesh_path)
        scale = _mesh_scale(g.mesh.scale, path, field)
        try:
            mesh = load_mesh(mesh_path, scale)
        except ValueError as e:
            raise PregraspInputError(mesh_path, field, str(e), "a mesh file with a volume") from None
        geom = Geometry(link, Shape("mesh", scale, mesh), T @ _translation(mesh.centre))
    else:
        raise PregraspInputError(
            path,
            f"link {link!r} collision",
            "has no geometry this reader knows",
            "a box, cylinder, sphere or mesh",
        )
    if not (
        all(np.isfinite(d) and 0 < abs(d) <= URDF_BOUND for d in geom.dims)
        and (geom.kind != "mesh" or np.all(geom.mesh.half <= URDF_BOUND))
        and (geom.kind == "mesh" or min(geom.dims) > 0)
        and np.all(np.isfinite(geom.T_link_geom))
    ):
        raise PregraspInputError(
            path,
            f"link {link!r} collision {geom.kind}",
            f"has dimensions {list(geom.dims)}",
            f"finite sizes in (0, {URDF_BOUND:g}] m at a finite origin",
        )
    return geom


def package_dirs(packages: dict) -> tuple[str, ...]:
    """Where the packages resolved (name -> directory) are found the way pinocchio and ROS look
    (each directory holds the package's under its name): their parents. A package found by its
    package.xml under another directory name has no such directory; it is left out."""
    return tuple(dict.fromkeys(str(d.parent) for n, d in packages.items() if d.name == n))


def _translation(p) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = p
    return T


def _mesh_scale(scale, path: Path, field: str) -> tuple[float, float, float]:
    if scale is None:
        return (1.0, 1.0, 1.0)
    s = np.broadcast_to(np.asarray(scale, float).reshape(-1), (3,)) if np.size(scale) in (1, 3) else None
    if s is None or not np.all(np.isfinite(s)) or np.any(s == 0):
        raise PregraspInputError(
            path, f"{field}.scale", f"is {scale!r}", "one or three finite non-zero factors"
        )
    return tuple(float(v) for v in s)


def _load_plain_urdf(
    path: Path, tool: str | None = None, base: str | None = None, srdf: str | Path | None = None
) -> RobotModel:
    """A URDF alone: one group ``arm`` of the movable joints from ``base`` (default: the root) to
    ``tool`` (default: the end of the chain, when the movable joints form a single chain; a tree
    must name it). Movable joints off that chain stay at 0; their links are static obstacles.
    Self-collision exclusions: the SRDF's ``disable_collisions`` pairs when ``srdf`` is given, else
    computed (:func:`computed_exclusions`)."""
    name, root, links, joints, parent_joint, geometry, inertials, pkg_dirs = _parse_urdf(path)
    movable = [j for j in joints.values() if j.type != "fixed"]
    if not movable:
        raise PregraspInputError(path, "robot", "has no movable joint", "a serial chain with joints")

    def ancestry(lk: str) -> list[str]:  # joints from the root down to lk
        out = []
        while lk in parent_joint:
            out.append(parent_joint[lk])
            lk = joints[parent_joint[lk]].parent
        return out[::-1]

    kids = {j.parent for j in joints.values()}
    leaves = [lk for lk in links if lk not in kids]
    semantic = read_srdf(Path(srdf), joints, set(links)) if srdf is not None else None
    if tool is None and semantic is not None and len(semantic.end_effectors) == 1:
        tool = next(iter(semantic.end_effectors.values()))[0]  # the SRDF's end effector
    if tool is None:
        # the leaf whose ancestry holds every movable joint: the chain's end
        ends = [lk for lk in leaves if {j.name for j in movable} <= set(ancestry(lk))]
        if not ends:
            tips = sorted(lk for lk in leaves if any(joints[j].type != "fixed" for j in ancestry(lk)))
            raise PregraspInputError(
                path,
                "tool",
                f"is not given and the URDF is a tree ({len(tips)} branches with movable joints)",
                "tool=<link> naming the chain's end, one of " + ", ".join(tips[:8]),
            )
        depth = {lk: len(ancestry(lk)) for lk in ends}
        tool = max(ends, key=lambda lk: depth[lk])
    elif tool not in links:
        raise PregraspInputError(path, "tool", f"names {tool!r}, which is not a link", "one of its links")
    chain_joints = ancestry(tool)
    if base is not None:
        if base not in links:
            raise PregraspInputError(path, "base", f"names {base!r}, which is not a link", "one of its links")
        above = ancestry(base)
        if chain_joints[: len(above)] != above or base == tool:
            raise PregraspInputError(
                path, "base", f"{base!r} is not above the tool {tool!r}", "an ancestor link of the tool"
            )
        chain_joints = chain_joints[len(above) :]
    group_joints = [joints[j] for j in chain_joints if joints[j].type != "fixed"]
    if not group_joints:
        raise PregraspInputError(path, "tool", f"{tool!r} is moved by no joint", "a link a joint moves")
    home = np.zeros(len(group_joints))
    names = [j.name for j in group_joints]
    for state in semantic.states.values() if semantic is not None else ():
        if set(names) <= set(state):  # the SRDF's first state of these joints
            home = np.array([state[n] for n in names])
            break
    home = np.clip(home, [j.lower for j in group_joints], [j.upper for j in group_joints])
    group = GroupSpec("arm", tuple(j.name for j in group_joints), tool, home)
    model = RobotModel(
        name,
        path,
        root,
        links,
        joints,
        parent_joint,
        geometry,
        (),
        {"arm": group},
        frozenset(),
        inertials,
        package_dirs=pkg_dirs,
    )
    exclude = semantic.disabled if semantic is not None else computed_exclusions(model)
    model = dataclasses.replace(model, self_collision_exclude=frozenset(exclude))
    return dataclasses.replace(model, spheres=_generated_spheres(model, SPHERE_TOLERANCE, path))


@dataclasses.dataclass(frozen=True)
class Srdf:
    """What an SRDF (MoveIt's semantic description) says: the link pairs never checked, the
    groups' movable joints (from ``<joint>``, ``<chain>`` and nested ``<group>``), the named
    states and the end effectors (name -> (parent link, arm group))."""

    path: Path
    disabled: frozenset
    groups: dict
    states: dict  # (group, state name) -> {joint: value}
    end_effectors: dict

    def group_joints(self, name: str, field: str) -> list[str]:
        if name not in self.groups:
            raise PregraspInputError(
                self.path,
                field,
                f"names the group {name!r}, which the SRDF does not define",
                "one of " + ", ".join(sorted(self.groups)),
            )
        return self.groups[name]

    def state(self, group: str, name: str, field: str) -> dict:
        for (g, n), values in self.states.items():
            if n == name and (g == group or set(self.groups.get(group, ())) <= set(values)):
                return values
        raise PregraspInputError(
            self.path,
            field,
            f"names the state {name!r}, which the SRDF does not give for {group!r}",
            "one of " + ", ".join(sorted({n for g, n in self.states})) if self.states else "a group_state",
        )


def read_srdf(path: Path, joints: dict, links: set) -> Srdf:
    """Parse an SRDF against its URDF's joints and links (every name it uses must exist)."""
    from lxml import etree

    note_read(path)
    try:
        root = etree.parse(str(path), etree.XMLParser(recover=False, resolve_entities=False)).getroot()
    except (OSError, etree.XMLSyntaxError) as e:
        raise PregraspInputError(
            path, "<file>", f"is not a readable SRDF ({e})", "a well-formed SRDF"
        ) from None

    def known(name, names, field: str, what: str) -> str:
        if name not in names:
            raise PregraspInputError(
                path, field, f"names {name!r}, not a {what} of the URDF", f"{what} names"
            )
        return name

    out = set()
    for i, el in enumerate(root.iter("disable_collisions")):
        pair = [known(el.get(k), links, f"disable_collisions[{i}]", "link") for k in ("link1", "link2")]
        out.add(frozenset(pair))
    parent_joint = {j.child: j for j in joints.values()}
    elements = {g.get("name"): g for g in root.findall("group")}

    def members(name: str, seen: tuple) -> list[str]:
        if name in seen or name not in elements:
            raise PregraspInputError(
                path,
                f"group {seen[-1] if seen else name}",
                f"refers to the group {name!r}, which is "
                + ("its own member" if name in seen else "not defined"),
                "groups that are defined, without cycles",
            )
        got: list[str] = []
        for el in elements[name]:
            if el.tag == "joint":
                got.append(known(el.get("name"), joints, f"group {name}.joint", "joint"))
            elif el.tag == "chain":
                base, tip = el.get("base_link"), el.get("tip_link")
                chain, lk = [], tip
                while lk != base:
                    if lk not in parent_joint:
                        raise PregraspInputError(
                            path,
                            f"group {name}.chain",
                            f"{base!r} is not above {tip!r}",
                            "base_link an ancestor of tip_link",
                        )
                    chain.append(parent_joint[lk].name)
                    lk = parent_joint[lk].parent
                got.extend(chain[::-1])
            elif el.tag == "group":
                got.extend(members(el.get("name"), (*seen, name)))
        return list(dict.fromkeys(j for j in got if joints[j].type != "fixed"))

    groups = {name: members(name, ()) for name in elements}
    states = {}
    for st in root.findall("group_state"):
        field = f"group_state {st.get('name')}"
        states[(st.get("group"), st.get("name"))] = {
            known(el.get("name"), joints, field, "joint"): float(el.get("value", "0").split()[0])
            for el in st.findall("joint")
        }
    effectors = {}
    for el in root.findall("end_effector"):
        lk = known(el.get("parent_link"), links, f"end_effector {el.get('name')}", "link")
        effectors[el.get("name")] = (lk, el.get("parent_group") or el.get("group"))
    return Srdf(path, frozenset(out), groups, states, effectors)


def computed_exclusions(model: RobotModel, samples: int = 64, seed: int = 0) -> set[frozenset]:
    """Link pairs whose collision geometry touches at every one of ``samples`` configurations
    (uniform in the joint limits, seeded) and at home: pairs that can never be apart, whose
    contact says nothing (MoveIt's setup assistant rule "always in collision"). Joint neighbours
    are excluded anyway (:meth:`RobotModel.excluded`)."""
    from ..exact import distance

    by_link: dict[str, list] = {}
    for g in model.geometry:
        by_link.setdefault(g.link, []).append((g.shape.coal(), g.T_link_geom))
    names = sorted(by_link)
    pairs = [(a, b) for i, a in enumerate(names) for b in names[i + 1 :] if not model.excluded(a, b)]
    movable = model.movable_joints
    lo = np.array([model.joints[j].lower for j in movable])
    hi = np.array([model.joints[j].upper for j in movable])
    rng = np.random.default_rng(seed)
    configs = [model.home_positions()] + [
        dict(zip(movable, q, strict=True)) for q in rng.uniform(lo, hi, (samples, len(movable)))
    ]
    always = set(pairs)
    for q in configs:
        if not always:
            break
        T = model.link_poses(q)
        for a, b in list(always):
            touching = any(
                distance(ga, T[a] @ Ta, gb, T[b] @ Tb) <= 0.0
                for ga, Ta in by_link[a]
                for gb, Tb in by_link[b]
            )
            if not touching:
                always.discard((a, b))
    return {frozenset(p) for p in always}


def _load_robot_yaml(path: Path) -> RobotModel:
    doc = load_yaml(path)
    doc.unknown_keys(
        {
            "name",
            "urdf",
            "srdf",
            "package_paths",
            "spheres",
            "sphere_models",
            "groups",
            "joint_positions",
            "position_margin",
            "self_collision_exclude",
        }
    )
    raw_paths = doc.raw("package_paths", [])
    if not isinstance(raw_paths, list) or not all(isinstance(p, str) for p in raw_paths):
        raise doc.error(
            "package_paths", f"is {raw_paths!r}", "a list of directories (relative to the robot file)"
        )
    package_paths = [path.parent / p for p in raw_paths]
    urdf_path = resolve_uri(doc.string("urdf"), path, "urdf", package_paths).resolve()
    name, root, links, joints, parent_joint, geometry, inertials, pkg_dirs = _parse_urdf(
        urdf_path, package_paths
    )
    link_set = set(links)
    srdf = None
    if doc.has("srdf"):  # MoveIt's semantic description: disabled pairs, groups, states
        srdf = read_srdf(resolve_uri(doc.string("srdf"), path, "srdf", package_paths), joints, link_set)
    overrides: list[tuple[Path, Sphere]] = []
    exclude: set[frozenset] = set()
    for sm in doc.nodes("sphere_models", []):
        sm.unknown_keys({"file", "prefix"})
        prefix = sm.string("prefix", "")
        sfile = path.parent / sm.string("file")
        sdoc = load_yaml(sfile)
        sdoc.unknown_keys({"spheres", "self_collision_exclude"})
        for s in sdoc.nodes("spheres", []):
            s.unknown_keys({"name", "link", "center", "radius"})
            link = prefix + s.string("link")
            if link not in link_set:
                raise s.error(
                    "link", f"{link!r} is not a link of {urdf_path.name}", "a link name of the URDF"
                )
            sph = Sphere(
                prefix + s.string("name", s.string("link")),
                link,
                np.array(s.vector("center", 3)),
                s.number("radius", positive=True),
            )
            overrides.append((sfile, sph))
        exclude |= _pairs(sdoc, "self_collision_exclude", prefix, link_set, urdf_path)
    exclude |= _pairs(doc, "self_collision_exclude", "", link_set, urdf_path)
    if srdf is not None:
        exclude |= srdf.disabled
    sn = doc.mapping("spheres", optional=True)
    sn.unknown_keys({"tolerance"})
    tolerance = sn.number("tolerance", SPHERE_TOLERANCE, positive=True)
    gnodes = doc.mapping("groups")
    groups = {g: _group(gnodes.mapping(g), g, srdf, joints, link_set, urdf_path, path) for g in gnodes.data}
    held = _held_joints(doc, joints, groups)
    model = RobotModel(
        doc.string("name", name),
        urdf_path,
        root,
        links,
        joints,
        parent_joint,
        geometry,
        (),
        groups,
        frozenset(exclude),
        inertials,
        held,
        pkg_dirs,
        doc.number("position_margin", POSITION_MARGIN, nonnegative=True, bound=0.5, unit=" rad"),
    )
    spheres = _generated_spheres(model, tolerance, path)
    if overrides:
        spheres = _apply_overrides(model, spheres, overrides)
    return dataclasses.replace(model, spheres=tuple(spheres))


def _group(gn: Node, gname: str, srdf, joints: dict, link_set: set, urdf_path: Path, path: Path) -> GroupSpec:
    """One group of a robot file: its joints (listed, or an SRDF group's), tool frame, fingers,
    home (values, or an SRDF state) and stow within the limits, drives and motion limits."""
    gn.unknown_keys(
        {"joints", "srdf_group", "tool_frame", "fingers", "drives", "limits", "home", "stow", "hand"}
    )
    if gn.has("srdf_group"):
        if srdf is None:
            raise gn.error("srdf_group", "is given without an srdf", "an srdf: field in the robot file")
        jn = srdf.group_joints(gn.string("srdf_group"), f"groups.{gname}.srdf_group")
    else:
        jn = gn.raw("joints")
    if not isinstance(jn, list) or not jn:
        raise gn.error("joints", f"is {jn!r}", "a non-empty list of joint names")
    for j in jn:
        if j not in joints or joints[j].type == "fixed":
            raise gn.error(
                "joints", f"{j!r} is not a movable joint of {urdf_path.name}", "movable joint names"
            )
    tool = gn.string("tool_frame")
    if tool not in link_set:
        raise gn.error("tool_frame", f"{tool!r} is not a link of {urdf_path.name}", "a link name")
    if isinstance(gn.raw("home"), str):  # a named state of the SRDF
        if srdf is None:
            raise gn.error("home", "names a state without an srdf", "a list of joint values")
        state = srdf.state(gn.string("srdf_group", gname), gn.string("home"), f"groups.{gname}.home")
        missing = [j for j in jn if j not in state]
        if missing:
            raise gn.error("home", f"names a state without {missing[0]!r}", "a state of every joint")
        home = np.array([state[j] for j in jn])
    else:
        home = np.array(gn.vector("home", len(jn)))
    stow = np.array(gn.vector("stow", len(jn))) if gn.has("stow") else None
    for key, values in (("home", home), ("stow", stow)):
        for i, j in enumerate(jn if values is not None else []):
            if not joints[j].lower - 1e-9 <= values[i] <= joints[j].upper + 1e-9:
                raise gn.error(
                    f"{key}[{i}]",
                    f"is {values[i]:g}, outside {j}'s limits [{joints[j].lower:g}, {joints[j].upper:g}]",
                    "a value within the joint limits",
                )
    fingers = tuple(gn.raw("fingers", []))
    for f in fingers:
        if f not in link_set:
            raise gn.error("fingers", f"{f!r} is not a link of {urdf_path.name}", "link names")
    drives = parse_drives(gn, path, len(jn))
    hand = _hand_of(gn.mapping("hand"), joints, set(jn), urdf_path, path) if gn.has("hand") else None
    return GroupSpec(
        gname, tuple(jn), tool, home, fingers, stow, *drives, parse_limits(gn, path, len(jn)), hand
    )


def _hand_of(hn: Node, joints: dict, arm: set, urdf_path: Path, path: Path) -> HandSpec:
    """An arm group's ``hand``: inline (:func:`_hand`), or ``{file, prefix}``: a hand file beside
    the robot file, shared by identical hands, its name and joint names prefixed (as sphere models
    are)."""
    if not hn.has("file"):
        return _hand(hn, joints, arm, urdf_path, path)
    hn.unknown_keys({"file", "prefix"})
    prefix, hfile = hn.string("prefix", ""), path.parent / hn.string("file")
    return _hand(load_yaml(hfile), joints, arm, urdf_path, hfile, prefix)


def _hand(hn: Node, joints: dict, arm: set, urdf_path: Path, path: Path, prefix: str = "") -> HandSpec:
    """An arm group's ``hand``: its name (the plan's group), each finger's joints from the palm
    out (movable joints of the URDF outside the arm), their open values within the limits, the
    side they close toward and the joints' motion limits (``prefix`` before the name and each
    joint's)."""
    hn.unknown_keys({"name", "fingers", "open", "closes_toward", "limits"})
    toward = hn.string("closes_toward", "upper", choices=("upper", "lower"))
    raw = hn.raw("fingers")
    if not isinstance(raw, list) or not raw or not all(isinstance(f, list) and f for f in raw):
        raise hn.error(
            "fingers", f"is {raw!r}", "a list of fingers, each a list of its joints from the palm out"
        )
    fingers = tuple(tuple(prefix + str(j) for j in f) for f in raw)
    flat = [j for f in fingers for j in f]
    for j in flat:
        if j not in joints or joints[j].type == "fixed" or j in arm:
            raise hn.error(
                "fingers",
                f"{j!r} is not a movable joint of {urdf_path.name} outside the arm",
                "finger joints",
            )
    if len(set(flat)) != len(flat):
        raise hn.error("fingers", "names a joint twice", "each finger joint once")
    opened = np.array(hn.vector("open", len(flat)))
    for i, j in enumerate(flat):
        lo, hi = joints[j].lower, joints[j].upper
        room = hi - opened[i] if toward == "upper" else opened[i] - lo
        if not (lo - 1e-9 <= opened[i] <= hi + 1e-9 and room > 1e-9):
            raise hn.error(
                f"open[{i}]",
                f"is {opened[i]:g}, with no room to close toward {j}'s {toward} limit ([{lo:g}, {hi:g}])",
                f"a value within the limits, away from the {toward} one (closes_toward)",
            )
    return HandSpec(
        prefix + hn.string("name"),
        fingers,
        opened,
        parse_limits(hn, path, len(flat)),
        toward,
    )


def _held_joints(doc: Node, joints: dict, groups: dict) -> dict:
    """A robot file's ``joint_positions``: movable joints no group moves, held at these values."""
    in_groups = {j for g in groups.values() for j in g.joints}
    held = {}
    jp = doc.mapping("joint_positions", optional=True)
    for j in jp.data:
        if j not in joints or joints[j].type == "fixed" or j in in_groups:
            raise jp.error(j, "is not a movable joint outside every group", "a joint no group moves")
        held[j] = jp.number(j)
        if not joints[j].lower - 1e-9 <= held[j] <= joints[j].upper + 1e-9:
            raise jp.error(
                j,
                f"is {held[j]:g}, outside [{joints[j].lower:g}, {joints[j].upper:g}]",
                "a value within the limits",
            )
    return held


def _generated_spheres(model: RobotModel, tolerance: float, source: Path) -> tuple[Sphere, ...]:
    """Spheres covering the collision primitives of every link some group moves (module doc)."""
    moved: set[str] = set()
    for g in model.groups.values():
        moved |= model.moved_links(g.joints)
    out: list[Sphere] = []
    count: dict[str, int] = {}
    for g in model.geometry:
        if g.link not in moved:
            continue
        try:
            cover = cover_geometry(g, tolerance)
        except ValueError as e:
            raise PregraspInputError(
                source,
                f"spheres.tolerance (link {g.link})",
                f"is {tolerance:g} m: {e}",
                "a larger tolerance or smaller collision primitives",
            ) from None
        for c, r in zip(cover.centers, cover.radii, strict=True):
            k = count.get(g.link, 0)
            count[g.link] = k + 1
            out.append(Sphere(f"{g.link}_{k}", g.link, c, float(r)))
    return tuple(out)


def _apply_overrides(model: RobotModel, generated, overrides) -> list[Sphere]:
    """Hand-written spheres replace the generated ones of their links, if they cover them."""
    links = {s.link for _, s in overrides}
    hand = [s for _, s in overrides]
    gaps = coverage_gaps([g for g in model.geometry if g.link in links], hand)
    if gaps:
        gap = gaps[0]
        source = next(f for f, s in overrides if s.link == gap.link)
        raise PregraspInputError(
            source,
            f"spheres (link {gap.link})",
            f"leave a point of the link's collision geometry {gap.gap * 1000:.1f} mm outside every "
            f"sphere (at {np.round(gap.point, 3).tolist()} in the link frame)",
            "spheres that contain every point of the link's URDF collision primitives "
            "(or no override: generated spheres always do)",
        )
    return [s for s in generated if s.link not in links] + hand


def _pairs(doc: Node, key: str, prefix: str, links: set, urdf: Path) -> set[frozenset]:
    out = set()
    for i, pair in enumerate(doc.raw(key, [])):
        if not (isinstance(pair, list) and len(pair) == 2):
            raise doc.error(f"{key}[{i}]", f"is {pair!r}", "a pair [link_a, link_b]")
        a, b = prefix + pair[0], prefix + pair[1]
        for lk in (a, b):
            if lk not in links:
                raise doc.error(f"{key}[{i}]", f"{lk!r} is not a link of {urdf.name}", "link names")
        out.add(frozenset((a, b)))
    return out

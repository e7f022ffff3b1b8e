"""Loading robots: a shipped name, a robot YAML file (groups, homes, collision data) over its URDF,
or any URDF with its chain's end named; self-collision exclusions from the robot file, an SRDF,
or computed. Every field is validated; an error names the file and the field.
"""

from __future__ import annotations

import dataclasses
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import PregraspInputError
from ..io import Node, file_digest, load_yaml, note_read, track_reads
from .drives import parse_drives
from .model import (
    JOINT_TYPES,
    URDF_BOUND,
    Geometry,
    GroupSpec,
    Joint,
    RobotModel,
    Sphere,
    topological_links,
)
from .spheres import SPHERE_TOLERANCE, cover_in_frame, coverage_gaps


def robots_dir() -> Path:
    return Path(str(resources.files("pregrasp") / "data" / "robots"))


def shipped_robots() -> list[str]:
    return sorted(p.stem for p in robots_dir().glob("*.yaml") if (robots_dir() / f"{p.stem}.urdf").exists())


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


def _parse_urdf(path: Path):
    import yourdfpy
    from lxml import etree

    note_read(path)
    try:  # yourdfpy silently recovers from broken XML: insist on well-formed input first
        etree.parse(str(path), etree.XMLParser(recover=False))
    except (OSError, etree.XMLSyntaxError) as e:
        raise PregraspInputError(
            path, "<file>", f"is not a readable URDF ({e})", "a well-formed URDF robot description"
        ) from None
    try:
        urdf = yourdfpy.URDF.load(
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
    robot = urdf.robot
    if not robot.links:
        raise PregraspInputError(path, "robot", "has no links", "a URDF with at least one link")
    joints: dict[str, Joint] = {}
    for j in robot.joints:
        if j.type not in JOINT_TYPES:
            raise PregraspInputError(
                path,
                f"joint {j.name}.type",
                f"is {j.type!r}",
                "fixed, revolute, continuous or prismatic",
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
                path,
                f"joint {j.name}.origin",
                "is not a finite pose",
                f"xyz within {URDF_BOUND:g} m, finite rpy",
            )
        if not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi and abs(lo) <= 1e3 and abs(hi) <= 1e3):
            raise PregraspInputError(
                path, f"joint {j.name}.limit", f"is [{lo:g}, {hi:g}]", "finite limits, lower <= upper"
            )
        joints[j.name] = Joint(j.name, j.type, j.parent, j.child, origin, axis, lo, hi, vel, eff)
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
    geometry = []
    for lk in robot.links:
        for c in lk.collisions:
            g = c.geometry
            T = np.eye(4) if c.origin is None else np.asarray(c.origin, float)
            if g.box is not None:
                geometry.append(Geometry(lk.name, "box", tuple(map(float, g.box.size)), T))
            elif g.cylinder is not None:
                geometry.append(
                    Geometry(lk.name, "cylinder", (float(g.cylinder.radius), float(g.cylinder.length)), T)
                )
            elif g.sphere is not None:
                geometry.append(Geometry(lk.name, "sphere", (float(g.sphere.radius),), T))
            else:  # a mesh (or anything else): no sphere cover for it yet; refuse, never ignore
                kind = "mesh" if getattr(g, "mesh", None) is not None else "unknown geometry"
                raise PregraspInputError(
                    path,
                    f"link {lk.name!r} collision",
                    f"is a {kind}: the collision model covers boxes, cylinders and spheres only",
                    "collision geometry made of box, cylinder and sphere primitives",
                )
    for g in geometry:
        if not (
            all(np.isfinite(d) and 0 < d <= URDF_BOUND for d in g.dims) and np.all(np.isfinite(g.T_link_geom))
        ):
            raise PregraspInputError(
                path,
                f"link {g.link!r} collision {g.kind}",
                f"has dimensions {list(g.dims)}",
                f"finite sizes in (0, {URDF_BOUND:g}] m at a finite origin",
            )
    parent_joint = {j.child: j.name for j in joints.values()}
    inertials = {}
    for lk in robot.links:
        if lk.inertial is not None and lk.inertial.mass:
            T = np.eye(4) if lk.inertial.origin is None else np.asarray(lk.inertial.origin, float)
            inertials[lk.name] = (float(lk.inertial.mass), T[:3, 3].copy())
    return (
        robot.name,
        roots[0],
        tuple(lk.name for lk in robot.links),
        joints,
        parent_joint,
        tuple(geometry),
        inertials,
    )


def _load_plain_urdf(
    path: Path, tool: str | None = None, base: str | None = None, srdf: str | Path | None = None
) -> RobotModel:
    """A URDF alone: one group ``arm`` of the movable joints from ``base`` (default: the root) to
    ``tool`` (default: the end of the chain, when the movable joints form a single chain; a tree
    must name it). Movable joints off that chain stay at 0; their links are static obstacles.
    Self-collision exclusions: the SRDF's ``disable_collisions`` pairs when ``srdf`` is given, else
    computed (:func:`computed_exclusions`)."""
    name, root, links, joints, parent_joint, geometry, inertials = _parse_urdf(path)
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
    home = np.clip(
        np.zeros(len(group_joints)), [j.lower for j in group_joints], [j.upper for j in group_joints]
    )
    group = GroupSpec("arm", tuple(j.name for j in group_joints), tool, home)
    model = RobotModel(
        name, path, root, links, joints, parent_joint, geometry, (), {"arm": group}, frozenset(), inertials
    )
    exclude = srdf_exclusions(Path(srdf), set(links)) if srdf is not None else computed_exclusions(model)
    model = dataclasses.replace(model, self_collision_exclude=frozenset(exclude))
    return dataclasses.replace(model, spheres=_generated_spheres(model, SPHERE_TOLERANCE, path))


def srdf_exclusions(path: Path, links: set) -> set[frozenset]:
    """The ``<disable_collisions link1= link2=/>`` pairs of an SRDF (MoveIt's format)."""
    from lxml import etree

    note_read(path)
    try:
        root = etree.parse(str(path), etree.XMLParser(recover=False, resolve_entities=False)).getroot()
    except (OSError, etree.XMLSyntaxError) as e:
        raise PregraspInputError(
            path, "<file>", f"is not a readable SRDF ({e})", "a well-formed SRDF"
        ) from None
    out = set()
    for i, el in enumerate(root.iter("disable_collisions")):
        a, b = el.get("link1"), el.get("link2")
        for lk in (a, b):
            if lk not in links:
                raise PregraspInputError(
                    path, f"disable_collisions[{i}]", f"names {lk!r}, not a link of the URDF", "link names"
                )
        out.add(frozenset((a, b)))
    return out


def computed_exclusions(model: RobotModel, samples: int = 64, seed: int = 0) -> set[frozenset]:
    """Link pairs whose collision geometry touches at every one of ``samples`` configurations
    (uniform in the joint limits, seeded) and at home: pairs that can never be apart, whose
    contact says nothing (MoveIt's setup assistant rule "always in collision"). Joint neighbours
    are excluded anyway (:meth:`RobotModel.excluded`)."""
    from ..exact import coal_shape, distance

    by_link: dict[str, list] = {}
    for g in model.geometry:
        by_link.setdefault(g.link, []).append((coal_shape(g.kind, g.dims), g.T_link_geom))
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
    doc.unknown_keys({"name", "urdf", "srdf", "spheres", "sphere_models", "groups", "self_collision_exclude"})
    urdf_path = (path.parent / doc.string("urdf")).resolve()
    if not urdf_path.exists():
        raise doc.error(
            "urdf",
            f"names {urdf_path}, which does not exist",
            "a URDF path relative to the robot file",
        )
    name, root, links, joints, parent_joint, geometry, inertials = _parse_urdf(urdf_path)
    link_set = set(links)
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
    if doc.has("srdf"):  # MoveIt's disable_collisions pairs
        srdf_path = path.parent / doc.string("srdf")
        if not srdf_path.exists():
            raise doc.error(
                "srdf", f"names {srdf_path}, which does not exist", "an SRDF path relative to the robot file"
            )
        exclude |= srdf_exclusions(srdf_path, link_set)
    sn = doc.mapping("spheres", optional=True)
    sn.unknown_keys({"tolerance"})
    tolerance = sn.number("tolerance", SPHERE_TOLERANCE, positive=True)
    groups = {}
    gnodes = doc.mapping("groups")
    for gname in gnodes.data:
        gn = gnodes.mapping(gname)
        gn.unknown_keys({"joints", "tool_frame", "fingers", "drives", "home", "stow"})
        jn = gn.raw("joints")
        if not isinstance(jn, list) or not jn:
            raise gn.error("joints", f"is {jn!r}", "a non-empty list of joint names")
        for j in jn:
            if j not in joints or joints[j].type == "fixed":
                raise gn.error(
                    "joints",
                    f"{j!r} is not a movable joint of {urdf_path.name}",
                    "movable joint names",
                )
        tool = gn.string("tool_frame")
        if tool not in link_set:
            raise gn.error("tool_frame", f"{tool!r} is not a link of {urdf_path.name}", "a link name")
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
        groups[gname] = GroupSpec(
            gname, tuple(jn), tool, home, fingers, stow, *parse_drives(gn, path, len(jn))
        )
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
    )
    spheres = _generated_spheres(model, tolerance, path)
    if overrides:
        spheres = _apply_overrides(model, spheres, overrides)
    return dataclasses.replace(model, spheres=tuple(spheres))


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
            cover = cover_in_frame(g.kind, g.dims, g.T_link_geom, tolerance)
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

"""Resolving a robot description's file URIs the ROS way.

A URDF names its meshes ``package://<package>/<path>``, ``file://<absolute path>`` or by a path
relative to the URDF. A package is found, in this order, under

1. the robot file's ``package_paths`` (directories, relative to the robot file);
2. ``ROS_PACKAGE_PATH`` (``:``-separated directories, as ROS 1 and colcon workspaces set it);
3. the share directories of installed Python packages that ship descriptions: every
   ``<site-packages>/cmeel.prefix/share`` (example-robot-data, pinocchio's models) and
   ``<prefix>/share``.

Under each root a package is the root itself, a directory of that name, or a directory (at most
two levels down) whose ``package.xml`` names it (``<name>``), as catkin and ament find packages.
A package or file that cannot be found is refused in one line naming it and where it was sought.
"""

from __future__ import annotations

import functools
import os
import re
import site
import sys
from pathlib import Path

from ..errors import PregraspInputError


def installed_share_dirs() -> list[Path]:
    """Share directories of installed Python packages that may ship robot descriptions."""
    bases = list(dict.fromkeys([*site.getsitepackages(), site.getusersitepackages(), *sys.path]))
    out = [Path(b) / "cmeel.prefix" / "share" for b in bases if b]
    out.append(Path(sys.prefix) / "share")
    return [p for p in dict.fromkeys(out) if p.is_dir()]


def search_roots(package_paths=()) -> list[Path]:
    """Where packages are sought, in order (module docstring)."""
    ros = [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    return list(dict.fromkeys([*map(Path, package_paths), *ros, *installed_share_dirs()]))


_NAME = re.compile(rb"<name>\s*([^<\s]+)\s*</name>")


@functools.lru_cache(maxsize=256)
def _packages_under(root: str) -> dict[str, str]:
    """{package name: directory} of the packages under one root (directory names and the names
    their package.xml gives), two levels deep."""
    out: dict[str, str] = {}
    base = Path(root)

    def visit(d: Path, depth: int) -> None:
        xml = d / "package.xml"
        if xml.is_file():
            m = _NAME.search(xml.read_bytes()[:4096])
            if m:
                out.setdefault(m.group(1).decode(), str(d))
        out.setdefault(d.name, str(d))
        if depth < 2:
            try:
                kids = sorted(k for k in d.iterdir() if k.is_dir() and not k.name.startswith("."))
            except OSError:
                return
            for k in kids:
                visit(k, depth + 1)

    if base.is_dir():
        visit(base, 0)
    return out


def find_package(name: str, package_paths=()) -> Path | None:
    for root in search_roots(package_paths):
        hit = _packages_under(str(root.resolve())).get(name)
        if hit is not None:
            return Path(hit)
    return None


def resolve_uri(uri: str, source: Path, field: str, package_paths=(), found: dict | None = None) -> Path:
    """The file a description's URI names (module docstring). ``source`` is the file that holds
    the URI (relative paths start at its directory); ``field`` names the URI's place in it;
    ``found``: a dict that gets each package resolved (name -> its directory)."""
    if uri.startswith("package://"):
        rest = uri[len("package://") :]
        name, _, sub = rest.partition("/")
        pkg = find_package(name, package_paths)
        if pkg is None:
            roots = search_roots(package_paths)
            raise PregraspInputError(
                source,
                field,
                f"names the package {name!r}, which is in none of "
                + (", ".join(str(r) for r in roots[:4]) or "no search path")
                + (f" and {len(roots) - 4} more" if len(roots) > 4 else ""),
                "the package's directory in ROS_PACKAGE_PATH or the robot file's package_paths, "
                "or its Python package installed (e.g. pip install example-robot-data)",
            )
        path = pkg / sub
        if found is not None:
            found[name] = pkg
    elif uri.startswith("file://"):
        path = Path(uri[len("file://") :])
    else:
        path = Path(uri) if Path(uri).is_absolute() else source.parent / uri
    if not path.is_file():
        raise PregraspInputError(
            source, field, f"names {uri!r}, but {path} does not exist", "an existing file"
        )
    return path

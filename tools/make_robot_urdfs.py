"""Write the shipped robot URDFs (wam7, herb, arms) from the facts in DESIGN.md section 6.

The URDFs are the data the package reads; this script only exists so that the three files stay
consistent with each other (one WAM description, placed three ways). Run it after changing a fact:

    python tools/make_robot_urdfs.py

Link geometry is primitive (cylinders, spheres, boxes) sized to cover the real WAM and a
simplified Barrett hand (palm and three fingers in a fixed grasp preshape). The tool frame
``<prefix>tool`` sits at the grasp point between the finger pads.
"""

from __future__ import annotations

import math
from pathlib import Path

OUT = Path(__file__).resolve().parents[1] / "src" / "pregrasp" / "data" / "robots"
PI = math.pi

# (name, xyz, rpy, lower, upper, velocity, effort) -- DESIGN.md section 6.
# Effort (N m): the joint torque limits the drill task checks; their values and source are
# documented in data/robots/README.md (kinematics does not use them).
WAM_JOINTS = [
    ("j1", (0.22, 0.14, 0.346), (0, 0, 0), -2.6, 2.6, 0.75, 62.6),
    ("j2", (0, 0, 0), (-PI / 2, 0, 0), -2.0, 2.0, 0.75, 42.1),
    ("j3", (0, 0, 0), (PI / 2, 0, 0), -2.8, 2.8, 2.0, 42.1),
    ("j4", (0.045, 0, 0.55), (-PI / 2, 0, 0), -0.9, 3.1, 2.0, 26.8),
    ("j5", (-0.045, 0, 0), (PI / 2, 0, 0), -4.76, 1.24, 2.5, 3.45),
    ("j6", (0, 0, 0.3), (-PI / 2, 0, 0), -1.6, 1.6, 2.5, 3.45),
    ("j7", (0, 0, 0), (PI / 2, 0, 0), -3.0, 3.0, 2.5, 1.36),
]

# Hand: flange -> F/T sensor 0.06 m -> hand base 0.012 m more, yawed pi/2 (DESIGN.md section 6).
HAND_BASE_Z = 0.06 + 0.012
PALM_HEIGHT = 0.08  # hand base to the palm's finger knuckles
TOOL_Z = 0.16  # grasp point, measured from the hand base along its z axis
# Finger preshape: proximal link tilted 10 deg inward, distal a further 10 deg.
PROX_LEN, DIST_LEN = 0.07, 0.056
PROX_TILT, DIST_TILT = math.radians(10.0), math.radians(10.0)
# Fingers 1 and 2 spread on one side of the palm, finger 3 (the thumb) opposite.
FINGER_BASES = {"f1": (0.025, 0.05), "f2": (-0.025, 0.05), "f3": (0.0, -0.05)}

# Link masses (kg): rounded values as we recall them from the WAM manual's inertial table, not
# re-checked against it here. The drill task's torque check uses them (the arm's own weight), so
# treat its absolute torques as approximate.
WAM_MASS = {
    "wam_base": 9.97,
    "wam1": 8.39,
    "wam2": 4.85,
    "wam3": 1.73,
    "wam4": 2.40,
    "wam5": 0.12,
    "wam6": 0.42,
    "wam7": 0.07,
    "hand": 1.20,
}


# Centres of mass (link frames): the middle of each link's main geometry -- an approximation of
# the manual's inertial table, good enough for the holding-torque check (stated in the README).
WAM_COM = {
    "wam1": (0, 0, 0),
    "wam2": (0, 0, 0),
    "wam3": (0, 0, 0.3),
    "wam4": (0, 0, 0),
    "wam5": (0, 0, 0.14),
    "wam6": (0, 0, 0),
    "wam7": (0, 0, 0.03),
}


def _f(x: float) -> str:
    return f"{x:.9g}"


def _v(v) -> str:
    return " ".join(_f(x) for x in v)


def _origin(xyz=(0, 0, 0), rpy=(0, 0, 0)) -> str:
    return f'<origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>'


def _geom(kind: str, dims, xyz=(0, 0, 0), rpy=(0, 0, 0)) -> str:
    if kind == "cylinder":
        g = f'<cylinder radius="{_f(dims[0])}" length="{_f(dims[1])}"/>'
    elif kind == "sphere":
        g = f'<sphere radius="{_f(dims[0])}"/>'
    else:
        g = f'<box size="{_v(dims)}"/>'
    body = f"{_origin(xyz, rpy)}<geometry>{g}</geometry>"
    return f"    <visual>{body}</visual>\n    <collision>{body}</collision>\n"


def _link(name: str, geoms: list[str], mass: float = 0.1, com=(0, 0, 0)) -> str:
    inertial = (
        f'    <inertial><origin xyz="{_v(com)}"/><mass value="{_f(mass)}"/>'
        '<inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>\n'
    )
    return f'  <link name="{name}">\n{inertial}{"".join(geoms)}  </link>\n'


def _fixed(name: str, parent: str, child: str, xyz=(0, 0, 0), rpy=(0, 0, 0)) -> str:
    return (
        f'  <joint name="{name}" type="fixed"><parent link="{parent}"/><child link="{child}"/>'
        f"{_origin(xyz, rpy)}</joint>\n"
    )


def wam(prefix: str, parent: str, xyz, rpy, j1_limits=(-2.6, 2.6)) -> str:
    """One WAM with its hand, its base fixed to ``parent`` at (xyz, rpy)."""
    p = prefix
    s = _fixed(f"{p}wam_mount", parent, f"{p}wam_base", xyz, rpy)
    s += _link(
        f"{p}wam_base",
        [_geom("box", (0.26, 0.26, 0.22), (0.16, 0.14, 0.11))],
        WAM_MASS["wam_base"],
    )
    # Link geometry, in each link's own frame (the child frame of joint jN).
    link_geoms = {
        "wam1": [_geom("cylinder", (0.1, 0.3), (0, 0, 0))],
        "wam2": [_geom("sphere", (0.11,), (0, 0, 0))],
        "wam3": [_geom("cylinder", (0.055, 0.48), (0, 0, 0.3))],
        "wam4": [_geom("sphere", (0.065,), (0, 0, 0))],
        "wam5": [_geom("cylinder", (0.048, 0.26), (0, 0, 0.14))],
        "wam6": [_geom("sphere", (0.05,), (0, 0, 0))],
        "wam7": [_geom("cylinder", (0.045, 0.06), (0, 0, 0.03))],
    }
    prev = f"{p}wam_base"
    for i, (jn, jxyz, jrpy, lo, hi, vel, eff) in enumerate(WAM_JOINTS):
        child = f"{p}wam{i + 1}"
        if jn == "j1":
            lo, hi = j1_limits
        s += (
            f'  <joint name="{p}{jn}" type="revolute"><parent link="{prev}"/>'
            f'<child link="{child}"/>{_origin(jxyz, jrpy)}<axis xyz="0 0 1"/>'
            f'<limit lower="{_f(lo)}" upper="{_f(hi)}" velocity="{_f(vel)}" effort="{_f(eff)}"/>'
            "</joint>\n"
        )
        s += _link(child, link_geoms[f"wam{i + 1}"], WAM_MASS[f"wam{i + 1}"], WAM_COM[f"wam{i + 1}"])
        prev = child
    # Hand base: flange + F/T + adapter, yawed pi/2.
    s += _fixed(f"{p}hand_mount", prev, f"{p}hand", (0, 0, HAND_BASE_Z), (0, 0, PI / 2))
    s += _link(
        f"{p}hand",
        [_geom("cylinder", (0.045, PALM_HEIGHT), (0, 0, PALM_HEIGHT / 2))],
        WAM_MASS["hand"],
        (0, 0, PALM_HEIGHT / 2),
    )
    for f, (fx, fy) in FINGER_BASES.items():
        # Fingers tilt toward the palm axis: about +x for fingers at y > 0.
        sign = 1.0 if fy > 0 else -1.0
        s += _fixed(
            f"{p}{f}_knuckle",
            f"{p}hand",
            f"{p}{f}_prox",
            (fx, fy, PALM_HEIGHT),
            (sign * -PROX_TILT, 0, 0),
        )
        s += _link(f"{p}{f}_prox", [_geom("box", (0.025, 0.02, PROX_LEN), (0, 0, PROX_LEN / 2))])
        s += _fixed(
            f"{p}{f}_joint",
            f"{p}{f}_prox",
            f"{p}{f}_dist",
            (0, 0, PROX_LEN),
            (sign * -DIST_TILT, 0, 0),
        )
        s += _link(f"{p}{f}_dist", [_geom("box", (0.022, 0.018, DIST_LEN), (0, 0, DIST_LEN / 2))])
    s += _fixed(f"{p}tool_joint", f"{p}hand", f"{p}tool", (0, 0, TOOL_Z))
    s += f'  <link name="{p}tool"/>\n'
    return s


def robot(name: str, body: str) -> str:
    header = '<?xml version="1.0"?>\n<!-- generated by tools/make_robot_urdfs.py -->\n'
    return f'{header}<robot name="{name}">\n{body}</robot>\n'


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    # wam7: one arm on a fixed world link.
    body = '  <link name="world"/>\n' + wam("", "world", (0, 0, 0), (0, 0, 0))
    (OUT / "wam7.urdf").write_text(robot("wam7", body))

    # herb: base footprint; the arm frame is 1.05 m above it, yawed -pi/2; two WAMs hang from it.
    body = '  <link name="base_footprint"/>\n'
    body += _fixed("frame_joint", "base_footprint", "herb_frame", (0, 0, 1.05), (0, 0, -PI / 2))
    body += _link("herb_frame", [_geom("box", (0.5, 0.25, 0.3), (-0.15, -0.15, 0.05))], 20.0)
    body += _fixed("base_joint", "base_footprint", "herb_base")
    body += _link("herb_base", [_geom("box", (0.6, 0.6, 0.35), (-0.1, 0.15, 0.175))], 60.0)
    mount_rpy = (0, -PI / 2, -PI / 2)
    herb_j1 = (0.5416, 5.7416)  # HERB's arms: j1 range shifted by pi (DESIGN.md section 6)
    body += wam("right_", "herb_frame", (0.050805, 0.005376, -0.357421), mount_rpy, herb_j1)
    body += wam("left_", "herb_frame", (-0.355924, 0.005376, -0.357421), mount_rpy, herb_j1)
    (OUT / "herb.urdf").write_text(robot("herb", body))

    # arms: two WAMs on a fixed torso (ARM-S style): the same arm mount as HERB, a taller rigid
    # torso column and no mobile base. See data/robots/README.md.
    body = '  <link name="torso_base"/>\n'
    body += _fixed("torso_joint", "torso_base", "torso", (0, 0, 1.15), (0, 0, -PI / 2))
    body += _link("torso", [_geom("box", (0.5, 0.25, 0.4), (-0.15, -0.15, 0.0))], 30.0)
    body += _fixed("column_joint", "torso_base", "column")
    body += _link("column", [_geom("box", (0.3, 0.3, 0.75), (-0.15, 0.0, 0.375))], 40.0)
    body += wam("right_", "torso", (0.050805, 0.005376, -0.357421), mount_rpy, herb_j1)
    body += wam("left_", "torso", (-0.355924, 0.005376, -0.357421), mount_rpy, herb_j1)
    (OUT / "arms.urdf").write_text(robot("arms", body))
    print(f"wrote {sorted(p.name for p in OUT.glob('*.urdf'))}")


if __name__ == "__main__":
    main()

"""Write the shipped robot URDFs (wam7, herb, arms) from the facts in docs/design.md §6.

The URDFs are the data the package reads; this script only exists so that the three files stay
consistent with each other (one WAM description, placed three ways). Run it after changing a fact:

    python tools/make_robot_urdfs.py

Link geometry is primitive (cylinders, spheres, boxes) sized to cover the real WAM and a
simplified Barrett hand (palm and three fingers; each finger's proximal knuckle and distal joint
are revolute joints, closing toward their upper limits from an open preshape at 0). The tool
frame ``<prefix>tool`` sits at the grasp point between the finger pads.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from pregrasp.geometry import make_transform

OUT = Path(__file__).resolve().parents[1] / "src" / "pregrasp" / "data" / "robots"
PI = math.pi

# (name, xyz, rpy, lower, upper, velocity) -- docs/design.md §6. The URDF's effort values come
# from the drives (joint_effort_limits); kinematics does not use them.
WAM_JOINTS = [
    ("j1", (0.22, 0.14, 0.346), (0, 0, 0), -2.6, 2.6, 0.75),
    ("j2", (0, 0, 0), (-PI / 2, 0, 0), -2.0, 2.0, 0.75),
    ("j3", (0, 0, 0), (PI / 2, 0, 0), -2.8, 2.8, 2.0),
    ("j4", (0.045, 0, 0.55), (-PI / 2, 0, 0), -0.9, 3.1, 2.0),
    ("j5", (-0.045, 0, 0), (PI / 2, 0, 0), -4.76, 1.24, 2.5),
    ("j6", (0, 0, 0.3), (-PI / 2, 0, 0), -1.6, 1.6, 2.5),
    ("j7", (0, 0, 0), (PI / 2, 0, 0), -3.0, 3.0, 2.5),
]

# Hand: flange -> F/T sensor 0.06 m -> hand base 0.012 m more, yawed pi/2 (docs/design.md §6).
HAND_BASE_Z = 0.06 + 0.012
PALM_HEIGHT = 0.08  # hand base to the palm's finger knuckles
TOOL_Z = 0.16  # grasp point, measured from the hand base along its z axis
# Finger preshape (the joints at 0): proximal link splayed 10 deg out from the palm's axis, the
# distal a further 10 deg: the hand open around the spine.
PROX_LEN, DIST_LEN = 0.07, 0.056
PROX_TILT, DIST_TILT = math.radians(10.0), math.radians(10.0)
# The finger joints (closing from the preshape at 0): the BarrettHand's proximal joint travels
# 140 deg and its distal 48 deg; its fingers close in about 1 s. Velocity 1 rad/s (slower than the
# hand can: a closing onto an object is slow). Effort: 20 N at the fingertip (Barrett's BH8-280
# system wiki: "2 kg at finger tip is about 20 N", the range of its fingertip torque sensor), times
# each joint's lever to the tip. A finger opens FINGER_OPEN_MORE past the preshape
# (so that the preshape is inside the planning's position margin).
FINGER_OPEN_MORE = 0.05
PROX_RANGE, DIST_RANGE = math.radians(140.0), math.radians(48.0)
FINGER_VELOCITY = 1.0
FINGERTIP_FORCE = 20.0
# Fingers 1 and 2 spread on one side of the palm, finger 3 (the thumb) opposite.
FINGER_BASES = {"f1": (0.025, 0.05), "f2": (-0.025, 0.05), "f3": (0.0, -0.05)}

# Link inertials of the 7-DOF WAM: libbarrett's config/wam7w.conf ("From inertial specifications
# Sept 2008"), given there in the standard Denavit-Hartenberg frames of the same file. They are
# moved into this file's link frames (the joint frames of herb_description) by the constant
# transform between the two frame conventions, computed below and checked at random configurations.
WAM_DH = [  # (alpha / pi, a, d) per joint, libbarrett config/wam7w.conf
    (-0.5, 0.0, 0.0),
    (0.5, 0.0, 0.0),
    (-0.5, 0.045, 0.55),
    (0.5, -0.045, 0.0),
    (-0.5, 0.0, 0.3),
    (0.5, 0.0, 0.0),
    (-0.5, 0.0, 0.0609),
]
WAM_INERTIALS_DH = [  # (mass kg, centre of mass m, inertia about the COM kg m^2), DH frame i
    (
        10.7677,
        (-4.43e-3, 121.89e-3, -0.66e-3),
        (
            (134880.33e-6, -2130.41e-6, -124.85e-6),
            (-2130.41e-6, 113283.69e-6, 685.55e-6),
            (-124.85e-6, 685.55e-6, 90463.30e-6),
        ),
    ),
    (
        3.8749,
        (-2.37e-3, 31.06e-3, 15.42e-3),
        (
            (21409.58e-6, 271.72e-6, 24.61e-6),
            (271.72e-6, 13778.75e-6, -1819.20e-6),
            (24.61e-6, -1819.20e-6, 15589.06e-6),
        ),
    ),
    (
        1.8023,
        (-38.26e-3, 207.51e-3, 0.03e-3),
        (
            (59110.77e-6, -2496.12e-6, 7.38e-6),
            (-2496.12e-6, 3245.50e-6, -17.67e-6),
            (7.38e-6, -17.67e-6, 59270.43e-6),
        ),
    ),
    (
        2.17266212,
        (0.00553408, 0.00006822, 0.11927695),
        (
            (0.01067491, 0.00004503, -0.00135557),
            (0.00004503, 0.01058659, -0.00011002),
            (-0.00135557, -0.00011002, 0.00282036),
        ),
    ),
    (
        0.35655692,
        (0.00005483, 0.02886286, 0.00148493),
        (
            (0.00037112, -0.00000008, -0.00000003),
            (-0.00000008, 0.00019434, -0.00001613),
            (-0.00000003, -0.00001613, 0.00038209),
        ),
    ),
    (
        0.40915886,
        (-0.00005923, -0.01686123, 0.02419052),
        (
            (0.00054889, 0.00000019, -0.00000010),
            (0.00000019, 0.00023846, -0.00004430),
            (-0.00000010, -0.00004430, 0.00045133),
        ),
    ),
    (
        0.07548270,
        (0.00014836, 0.00007252, -0.00335185),
        ((0.00003911, 0.00000019, 0.0), (0.00000019, 0.00003877, 0.0), (0.0, 0.0, 0.00007614)),
    ),
]
# Not in libbarrett's table (a fixed link, or not part of the arm): stated approximations.
WAM_BASE_MASS = 9.97  # the base does not move: it enters no joint torque
# A BarrettHand with its adapter, about 1.2 kg: 0.9 kg in the palm (centre of mass mid-palm) and
# 0.05 kg in each of the six finger links.
HAND_MASS = 0.9
FINGER_LINK_MASS = 0.05


def joint_effort_limits() -> list[float]:
    """URDF ``effort`` per joint (N m): the most torque the joint can hold alone (the other joints
    at zero torque) with every motor within its continuous torque, from data/robots/wam_drives.yaml.
    The coupled joints (2-3, 5-6) get both motors of their differential; the drill task checks the
    motors themselves, so the coupling is kept there."""
    import yaml

    doc = yaml.safe_load((OUT / "wam_drives.yaml").read_text())
    limit = np.array(doc["motor_continuous_torque"], float)
    A = np.linalg.inv(np.array(doc["joint_to_motor"], float).T)  # tau_m = A tau_j
    return [float(min(limit[k] / abs(A[k, i]) for k in range(7) if abs(A[k, i]) > 1e-12)) for i in range(7)]


def _urdf_joint(xyz, rpy, q: float) -> np.ndarray:
    """A revolute joint about its z axis, as the package's kinematics reads it: origin, then q."""
    return make_transform(xyz, rpy) @ make_transform(rpy=(0.0, 0.0, q))


def _dh(q: float, alpha_pi: float, a: float, d: float) -> np.ndarray:
    """Standard Denavit-Hartenberg link transform Rz(q) Tz(d) Tx(a) Rx(alpha)."""
    return make_transform((0.0, 0.0, d), (0.0, 0.0, q)) @ make_transform(
        (a, 0.0, 0.0), (alpha_pi * PI, 0.0, 0.0)
    )


def wam_link_inertials() -> list[tuple[float, np.ndarray, np.ndarray]]:
    """libbarrett's inertials (mass, com, inertia) expressed in this file's link frames wam1..wam7.

    The DH base is this file's wam1 frame at q1 = 0; X_i = (DH frame i)^-1 (URDF frame i) must be
    the same at every configuration (asserted at random ones) for the two descriptions to agree."""
    rng = np.random.default_rng(0)
    Xs = []
    for q in [np.zeros(7)] + [rng.uniform(-1.5, 1.5, 7) for _ in range(5)]:
        T_u, T_d, X = np.eye(4), None, []
        for i, (_, xyz, rpy, *_) in enumerate(WAM_JOINTS):
            T_u = T_u @ _urdf_joint(xyz, rpy, q[i])
            if T_d is None:
                T_d = T_u @ make_transform(rpy=(0.0, 0.0, -q[0]))
            T_d = T_d @ _dh(q[i], *WAM_DH[i])
            X.append(np.linalg.inv(T_d) @ T_u)
        Xs.append(X)
    for X in Xs[1:]:
        assert all(np.abs(a - b).max() < 1e-6 for a, b in zip(X, Xs[0], strict=True)), "DH and URDF differ"
    out = []
    for X, (m, com, inertia) in zip(Xs[0], WAM_INERTIALS_DH, strict=True):
        Xi = np.linalg.inv(X)
        R = Xi[:3, :3]
        out.append((m, R @ np.array(com) + Xi[:3, 3], R @ np.array(inertia) @ R.T))
    return out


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


def _link(name: str, geoms: list[str], mass: float = 0.1, com=(0, 0, 0), inertia=None) -> str:
    I = np.eye(3) * 1e-3 if inertia is None else inertia
    inertial = (
        f'    <inertial><origin xyz="{_v(com)}"/><mass value="{_f(mass)}"/>'
        f'<inertia ixx="{_f(I[0, 0])}" ixy="{_f(I[0, 1])}" ixz="{_f(I[0, 2])}" iyy="{_f(I[1, 1])}" '
        f'iyz="{_f(I[1, 2])}" izz="{_f(I[2, 2])}"/></inertial>\n'
    )
    return f'  <link name="{name}">\n{inertial}{"".join(geoms)}  </link>\n'


def _fixed(name: str, parent: str, child: str, xyz=(0, 0, 0), rpy=(0, 0, 0)) -> str:
    return (
        f'  <joint name="{name}" type="fixed"><parent link="{parent}"/><child link="{child}"/>'
        f"{_origin(xyz, rpy)}</joint>\n"
    )


def _finger_joint(name, parent, child, xyz, rpy, sign, upper, effort) -> str:
    """A finger joint: about the link's x axis, toward the palm's axis as it rises (``sign``: +1
    for the fingers at y > 0), from the preshape at 0 to ``upper``
    (and FINGER_OPEN_MORE wider)."""
    return (
        f'  <joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'{_origin(xyz, rpy)}<axis xyz="{_f(sign)} 0 0"/>'
        f'<limit lower="{_f(-FINGER_OPEN_MORE)}" upper="{_f(upper)}"'
        f' velocity="{_f(FINGER_VELOCITY)}" effort="{_f(effort)}"/>'
        "</joint>\n"
    )


def wam(prefix: str, parent: str, xyz, rpy, j1_limits=(-2.6, 2.6)) -> str:
    """One WAM with its hand, its base fixed to ``parent`` at (xyz, rpy)."""
    p = prefix
    s = _fixed(f"{p}wam_mount", parent, f"{p}wam_base", xyz, rpy)
    s += _link(
        f"{p}wam_base",
        [_geom("box", (0.26, 0.26, 0.22), (0.16, 0.14, 0.11))],
        WAM_BASE_MASS,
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
    inertials = wam_link_inertials()
    efforts = joint_effort_limits()
    for i, (jn, jxyz, jrpy, lo, hi, vel) in enumerate(WAM_JOINTS):
        eff = efforts[i]
        child = f"{p}wam{i + 1}"
        if jn == "j1":
            lo, hi = j1_limits
        s += (
            f'  <joint name="{p}{jn}" type="revolute"><parent link="{prev}"/>'
            f'<child link="{child}"/>{_origin(jxyz, jrpy)}<axis xyz="0 0 1"/>'
            f'<limit lower="{_f(lo)}" upper="{_f(hi)}" velocity="{_f(vel)}" effort="{_f(eff)}"/>'
            "</joint>\n"
        )
        s += _link(child, link_geoms[f"wam{i + 1}"], *inertials[i])
        prev = child
    # Hand base: flange + F/T + adapter, yawed pi/2.
    s += _fixed(f"{p}hand_mount", prev, f"{p}hand", (0, 0, HAND_BASE_Z), (0, 0, PI / 2))
    s += _link(
        f"{p}hand",
        [_geom("cylinder", (0.045, PALM_HEIGHT), (0, 0, PALM_HEIGHT / 2))],
        HAND_MASS,
        (0, 0, PALM_HEIGHT / 2),
    )
    for f, (fx, fy) in FINGER_BASES.items():
        # The preshape splays a finger away from the palm's axis; closing turns it back (+x for y > 0).
        sign = 1.0 if fy > 0 else -1.0
        s += _finger_joint(
            f"{p}{f}_knuckle",
            f"{p}hand",
            f"{p}{f}_prox",
            (fx, fy, PALM_HEIGHT),
            (sign * -PROX_TILT, 0, 0),
            sign,
            PROX_RANGE,
            FINGERTIP_FORCE * (PROX_LEN + DIST_LEN),
        )
        s += _link(
            f"{p}{f}_prox",
            [_geom("box", (0.025, 0.02, PROX_LEN), (0, 0, PROX_LEN / 2))],
            FINGER_LINK_MASS,
            (0, 0, PROX_LEN / 2),
        )
        s += _finger_joint(
            f"{p}{f}_joint",
            f"{p}{f}_prox",
            f"{p}{f}_dist",
            (0, 0, PROX_LEN),
            (sign * -DIST_TILT, 0, 0),
            sign,
            DIST_RANGE,
            FINGERTIP_FORCE * DIST_LEN,
        )
        s += _link(
            f"{p}{f}_dist",
            [_geom("box", (0.022, 0.018, DIST_LEN), (0, 0, DIST_LEN / 2))],
            FINGER_LINK_MASS,
            (0, 0, DIST_LEN / 2),
        )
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
    herb_j1 = (0.5416, 5.7416)  # HERB's arms: j1 range shifted by pi (docs/design.md §6)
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

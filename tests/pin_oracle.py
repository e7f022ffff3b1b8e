"""pinocchio (an independent URDF parser, kinematics and dynamics) set up for one of our arm chains."""

import pinocchio as pin


class PinArm:
    """pinocchio's model of a robot's URDF, with our group's joints mapped to its configuration."""

    def __init__(self, robot, chain):
        self.model = pin.buildModelFromUrdf(str(robot.urdf_path))
        self.data = self.model.createData()
        self.robot, self.chain = robot, chain
        self.cols = [self.model.joints[self.model.getJointId(j)].idx_v for j in chain.joint_names]

    def q(self, q):
        """Full pinocchio configuration: the group's joints from q, every other joint at home."""
        m = self.model
        qf = pin.neutral(m)
        for name, v in [*self.robot.home_positions().items(), *zip(self.chain.joint_names, q, strict=True)]:
            qf[m.joints[m.getJointId(name)].idx_q] = v
        return qf


class StartGeometry:
    """pinocchio's model and collision geometry of a scene's robot (its URDF), with the scene's
    start configuration (the planning arm at start_q, the other groups at q_other) in ``q``;
    :meth:`place` puts the geometry where pinocchio's FK has it (joints overridden by name)."""

    def __init__(self, scene):
        robot, chain = scene.robot, scene.chain()
        arm = PinArm(robot, chain)
        self.scene, self.model, self.data = scene, arm.model, arm.data
        self.geom = pin.buildGeomFromUrdf(self.model, str(robot.urdf_path), pin.GeometryType.COLLISION)
        self.gdata = self.geom.createData()
        self.q = pin.neutral(self.model)
        for name, v in [*scene.q_other.items(), *zip(chain.joint_names, scene.start_q, strict=True)]:
            self.set(name, v)

    def set(self, joint: str, value: float) -> None:
        m = self.model
        self.q[m.joints[m.getJointId(joint)].idx_q] = value

    def place(self) -> None:
        pin.framesForwardKinematics(self.model, self.data, self.q)
        pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata, self.q)

    def link_of(self, k: int) -> str:
        return self.model.frames[self.geom.geometryObjects[k].parentFrame].name

    def T_world(self, k: int):
        """World pose (4, 4) of geometry object k (after :meth:`place`)."""
        return self.scene.T_world_robot @ self.gdata.oMg[k].homogeneous


def start_clearance(scene):
    """The robot's smallest signed distance at the scene's start to the table, the shelf's boxes,
    the obstacles and the object (pinocchio's URDF collision geometry at pinocchio's FK, coal's
    distance), with the pair: (distance, link, shape name). Independent of pregrasp's robot model
    and of its start check; boxes only (the scenes it is used on have no mesh obstacles)."""
    import coal
    import numpy as np

    g = StartGeometry(scene)
    g.place()
    T_obj = scene.T_world_object_start
    others = [(b.name, b.size, b.T_world_box) for b in scene.static_shapes()]
    others += [
        (f"object.{p.name}", p.dims, T_obj @ p.T_object_part) for p in scene.obj.parts if p.kind == "box"
    ]
    req = coal.DistanceRequest()
    req.enable_signed_distance = True
    best = (np.inf, "", "")
    for k, go in enumerate(g.geom.geometryObjects):
        T = g.T_world(k)
        for name, size, Tb in others:
            dist = coal.distance(
                go.geometry,
                coal.Transform3s(T[:3, :3], T[:3, 3]),
                coal.Box(*size),
                coal.Transform3s(Tb[:3, :3], Tb[:3, 3]),
                req,
                coal.DistanceResult(),
            )
            if dist < best[0]:
                best = (float(dist), g.link_of(k), name)
    return best

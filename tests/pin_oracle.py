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


def start_clearance(scene):
    """The robot's smallest signed distance at the scene's start to the table, the shelf's boxes,
    the obstacles and the object (pinocchio's URDF collision geometry at pinocchio's FK, coal's
    distance), with the pair: (distance, link, shape name). Independent of pregrasp's robot model
    and of its start check; boxes only (the scenes it is used on have no mesh obstacles)."""
    import coal
    import numpy as np

    robot, chain = scene.robot, scene.chain()
    arm = PinArm(robot, chain)
    m, d = arm.model, arm.data
    geom = pin.buildGeomFromUrdf(m, str(robot.urdf_path), pin.GeometryType.COLLISION)
    gdata = geom.createData()
    qf = pin.neutral(m)
    for name, v in [*scene.q_other.items(), *zip(chain.joint_names, scene.start_q, strict=True)]:
        qf[m.joints[m.getJointId(name)].idx_q] = v
    pin.framesForwardKinematics(m, d, qf)
    pin.updateGeometryPlacements(m, d, geom, gdata, qf)
    T_root = scene.T_world_robot
    T_obj = scene.T_world_object_start
    others = [(b.name, b.size, b.T_world_box) for b in scene.static_shapes()]
    others += [
        (f"object.{p.name}", p.dims, T_obj @ p.T_object_part) for p in scene.obj.parts if p.kind == "box"
    ]
    req = coal.DistanceRequest()
    req.enable_signed_distance = True
    best = (np.inf, "", "")
    for k, go in enumerate(geom.geometryObjects):
        T = T_root @ gdata.oMg[k].homogeneous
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
                best = (float(dist), m.frames[go.parentFrame].name, name)
    return best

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

# Universal Robots UR5 as example-robot-data publishes it (pip install 'pregrasp[robots]'):
# ur5_gripper.urdf (STL collision meshes; a fixed two-plate gripper on tool0, 5.5 cm between the
# plates) and its SRDF's disabled pairs. The gripper has no joints: it pushes and holds as a fixed hand.
name: ur5
urdf: package://example-robot-data/robots/ur_description/urdf/ur5_gripper.urdf
srdf: package://example-robot-data/robots/ur_description/srdf/ur5_gripper.srdf
spheres: {tolerance: 0.02}      # fitted to each mesh's hull: protrusion <= 2 cm (robot/spheres.py)
groups:
  arm:
    joints: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
    tool_frame: tool0
    fingers: [tool0]              # the plates are bodies of tool0: they push, and hold the book
    limits: ur_limits.yaml
    home: [0.0, -1.9, 1.9, -1.571, -1.571, 0.0]

# A Universal Robots UR5e (6 DOF) on a pedestal, with a two-finger parallel gripper (data/robots/README.md).
name: ur5e
urdf: ur5e.urdf
srdf: ur5e.srdf                 # self-collision pairs never checked (MoveIt's disable_collisions)
spheres: {tolerance: 0.01}      # generated from the URDF collision primitives: protrusion <= 1 cm
groups:
  arm:
    joints: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
    tool_frame: tool
    fingers: [left_finger, right_finger]
    limits: ur_limits.yaml
    home: [0.0, -1.9, 1.9, -1.571, -1.571, 0.0]

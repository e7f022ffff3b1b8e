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
    hand:                       # the gripper's two fingers close on a grasped object (pregrasp.robot.hand)
      name: gripper
      fingers: [[left_finger_joint], [right_finger_joint]]
      open: [0.0, 0.0]          # the open preshape: 48 mm between the pads
      limits:
        acceleration: [0.5, 0.5]
        source: "2F-85-like gripper, not a published one: conservative choice, 0.5 m/s^2"
    limits: ur_limits.yaml
    home: [0.0, -1.9, 1.9, -1.571, -1.571, 0.0]

# Franka Emika Panda as example-robot-data publishes it (pip install 'pregrasp[robots]'): its URDF
# (STL collision meshes; box fingers), its SRDF (the disabled pairs, the arm group, the default
# state) and nothing copied. The hand's two fingers open 3.5 cm from the centre (7 cm between the
# pads: the planning margin inside the URDF's 4 cm) and close on the book.
name: panda
urdf: package://example-robot-data/robots/panda_description/urdf/panda.urdf
srdf: package://example-robot-data/robots/panda_description/srdf/panda.srdf
spheres: {tolerance: 0.02}      # fitted to each mesh's hull: protrusion <= 2 cm (robot/spheres.py)
groups:
  arm:
    srdf_group: arm
    tool_frame: panda_hand_tcp    # the SRDF's end effector: between the finger pads
    fingers: [panda_leftfinger, panda_rightfinger]
    home: default                 # the SRDF's group_state
    limits:                       # Franka's published joint limits (velocities: the URDF's)
      acceleration: [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]
      jerk: [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0]
      source: "Franka Emika, Panda robot and interface specifications (joint space limits)"
    hand:                         # the two fingers close on a grasped object (pregrasp.robot.hand)
      name: hand
      fingers: [[panda_finger_joint1], [panda_finger_joint2]]
      open: [0.035, 0.035]
      closes_toward: lower        # the URDF's finger joints measure the opening
      limits:
        acceleration: [0.5, 0.5]
        source: "not published by Franka: conservative choice, 0.5 m/s^2 (0.05 m/s, the hand's speed, in 0.1 s)"

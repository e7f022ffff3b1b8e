# The BarrettHand's fingers close on a grasped object (pregrasp.robot.hand): one file for every
# WAM's hand, its joint names and name prefixed by the robot file (hand: {file, prefix}).
name: hand
fingers:                  # each finger's joints from the palm out: proximal knuckle, distal
  - [f1_knuckle, f1_joint]
  - [f2_knuckle, f2_joint]
  - [f3_knuckle, f3_joint]
open: [0, 0, 0, 0, 0, 0]  # the preshape around the spine (the joints close toward their upper limits)
limits: barrett_hand_limits.yaml

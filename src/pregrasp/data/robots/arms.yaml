# Two Barrett WAMs on a fixed torso (the paper's second, ARM-S style platform), for the drill task.
name: arms
urdf: arms.urdf
spheres: {tolerance: 0.01}     # generated from the URDF collision primitives: protrusion <= 1 cm
sphere_models:                  # self-collision exclusions per arm (and optional hand-written spheres)
  - {file: wam_collision.yaml, prefix: right_}
  - {file: wam_collision.yaml, prefix: left_}
groups:
  right_arm:
    joints: [right_j1, right_j2, right_j3, right_j4, right_j5, right_j6, right_j7]
    tool_frame: right_tool
    fingers: [right_f1_prox, right_f1_dist, right_f2_prox, right_f2_dist, right_f3_prox, right_f3_dist]
    hand: {file: barrett_hand.yaml, prefix: right_}   # the BarrettHand's fingers close
    drives: wam_drives.yaml
    limits: wam_limits.yaml
    home: [3.68, -1.90, 0.0, 2.20, 0.0, 0.0, 0.0]
    stow: [5.68, -1.95, 0.0, -0.85, 0.0, 0.0, 0.0]   # hanging at the side, out of the workspace
  left_arm:
    joints: [left_j1, left_j2, left_j3, left_j4, left_j5, left_j6, left_j7]
    tool_frame: left_tool
    fingers: [left_f1_prox, left_f1_dist, left_f2_prox, left_f2_dist, left_f3_prox, left_f3_dist]
    hand: {file: barrett_hand.yaml, prefix: left_}   # the BarrettHand's fingers close
    drives: wam_drives.yaml
    limits: wam_limits.yaml
    home: [2.60, -1.90, 0.0, 2.20, 0.0, 0.0, 0.0]
    stow: [0.60, -1.95, 0.0, -0.85, 0.0, 0.0, 0.0]   # hanging at the side, out of the workspace

# The torso's box is a stand-in for geometry we do not have: it is not checked against the
# shoulder links it surrounds (the real mount keeps them apart).
self_collision_exclude:
  - [torso, right_wam_base]
  - [torso, right_wam1]
  - [torso, right_wam2]
  - [torso, left_wam_base]
  - [torso, left_wam1]
  - [torso, left_wam2]

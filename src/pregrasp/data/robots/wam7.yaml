# One Barrett WAM (7 DOF) with a simplified Barrett hand, base at the world origin.
name: wam7
urdf: wam7.urdf
spheres: {tolerance: 0.01}     # generated from the URDF collision primitives: protrusion <= 1 cm
sphere_models:                  # self-collision exclusions per arm (and optional hand-written spheres)
  - {file: wam_collision.yaml, prefix: ""}
groups:
  right_arm:
    joints: [j1, j2, j3, j4, j5, j6, j7]
    tool_frame: tool
    fingers: [f1_prox, f1_dist, f2_prox, f2_dist, f3_prox, f3_dist]
    hand: {file: barrett_hand.yaml, prefix: ""}   # the BarrettHand's fingers close
    drives: wam_drives.yaml
    limits: wam_limits.yaml
    home: [0.0, -1.90, 0.0, 2.20, 0.0, 0.0, 0.0]

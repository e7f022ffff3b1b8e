# One Barrett WAM (7 DOF) with a simplified Barrett hand, base at the world origin.
name: wam7
urdf: wam7.urdf
sphere_models:
  - {file: wam_spheres.yaml, prefix: ""}
groups:
  right_arm:
    joints: [j1, j2, j3, j4, j5, j6, j7]
    tool_frame: tool
    drives: wam_drives.yaml
    home: [0.0, -1.90, 0.0, 2.20, 0.0, 0.0, 0.0]

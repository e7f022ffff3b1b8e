# A Franka Panda as example-robot-data publishes it (pip install 'pregrasp[robots]'), on a stand
# level with the table top: push the book from the middle of the table to an edge, grasp its
# spine between the open fingers, hold it up beside the table.
name: panda_book_01
description: "Franka Panda (example-robot-data's URDF, SRDF and meshes): push the book to an edge, grasp the spine, hold it up."
robot:
  name: panda
  base: {xyz: [0.0, 0.0, 0.74], rpy: [0.0, 0.0, 0.0]}
  arm: arm
  start: home
table:
  center: [0.55, 0.0]        # world x, y of the top's centre, m
  yaw: 0.0
  size: [0.50, 0.60]         # along table x, y, m
  height: 0.74               # world z of the top surface, m
  thickness: 0.04
obstacles: []
object:
  type: book
  size: [0.28, 0.21, 0.03]   # length (x), width (y), thickness (z), m; spine along x at y = -0.105
  mass: 0.8                  # kg
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.0, 0.05, 0.0]    # table-frame x, y (m), theta (rad)
  grasp:                     # T_tool_object: the spine between the finger pads, 1 cm behind their centre
    xyz: [0.0, 0.015, 0.095]
    rpy: [1.5707963267948966, 0.0, 0.0]
task:
  goal: pose                 # held flat, 26 cm above the table, beside it
  pose: {xyz: [0.30, -0.45, 1.00], rpy: [0.0, 0.0, -2.2]}   # (yaw -2.5: joint 5 within 0.02 rad of its limit)

# Open table, no shelf: slide the book to an edge, grasp it and hold it up at a pose (goal: pose).
name: book_10
description: "Open table, no shelf: push the book to an edge, grasp it and hold it up, flat, in front of the robot."
robot:
  name: herb
  base: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  arm: right_arm
  start: home
table:
  center: [0.85, -0.05]      # world x, y of the top's centre, m
  yaw: 0.0
  size: [0.60, 0.70]         # along table x, y, m
  height: 0.74               # world z of the top surface, m
  thickness: 0.04
obstacles: []
object:
  type: book
  size: [0.28, 0.21, 0.03]   # length (x), width (y), thickness (z), m; spine along x at y = -0.105
  mass: 0.8                  # kg
  mu_table: 0.35             # book-table friction coefficient
  mu_finger: 0.6             # finger-book friction coefficient
  start: [0.0, 0.10, 0.0]             # table-frame x, y (m), theta (rad)
  grasp:                     # T_tool_object: the spine between the finger pads, 2 cm deep
    xyz: [0.0, -0.015, 0.085]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task:
  goal: pose                 # hand the book over: held flat, lifted 26 cm, in front of the robot
  pose: {xyz: [0.75, -0.35, 1.00], rpy: [0.0, 0.0, 0.0]}

# book_01 mirrored about the robot's sagittal plane (world y -> -y): the shelf on the robot's left,
# beyond the right arm's reach. The scene still names right_arm: the left arm grasps (task_for).
name: book_01_mirrored
description: "book_01 mirrored: the shelf on the robot's left"
robot:
  name: herb
  base: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  arm: right_arm
  start: home
table:
  center: [0.85, 0.05]      # world x, y of the top's centre, m
  yaw: 0.0
  size: [0.60, 0.70]         # along table x, y, m
  height: 0.74               # world z of the top surface, m
  thickness: 0.04
bookshelf:
  pose: {xyz: [1.10, 0.72, 0.0], rpy: [0.0, 0.0, -1.5707963267948966]}   # opening faces the robot (-x)
  boxes:                     # shelf frame: x along the row, y into the shelf, z up
    - {name: shelf_side_a, size: [0.02, 0.30, 1.30], pose: {xyz: [0.26, 0.0, 0.65]}}
    - {name: shelf_side_b, size: [0.02, 0.30, 1.30], pose: {xyz: [-0.26, 0.0, 0.65]}}
    - {name: shelf_back, size: [0.54, 0.02, 1.30], pose: {xyz: [0.0, 0.16, 0.65]}}
    - {name: shelf_board_low, size: [0.50, 0.30, 0.02], pose: {xyz: [0.0, 0.0, 0.50]}}
    - {name: shelf_board_mid, size: [0.50, 0.30, 0.02], pose: {xyz: [0.0, 0.0, 0.95]}}
    - {name: shelf_board_top, size: [0.50, 0.30, 0.02], pose: {xyz: [0.0, 0.0, 1.35]}}
    - {name: shelf_books_a, size: [0.20, 0.20, 0.28], pose: {xyz: [0.15, 0.05, 1.10]}}
    - {name: shelf_books_b, size: [0.20, 0.20, 0.28], pose: {xyz: [-0.15, 0.05, 1.10]}}
  slot:                      # the book's goal pose: upright, spine 1 cm inside the opening
    pose: {xyz: [-0.015, -0.035, 1.10], rpy: [0.0, -1.5707963267948966, 0.0]}
    size: [0.10, 0.30, 0.38]
obstacles: []
object:
  type: book
  size: [0.28, 0.21, 0.03]   # length (x), width (y), thickness (z), m; spine along x at y = -0.105
  mass: 0.8                  # kg
  mu_table: 0.35             # book-table friction coefficient
  mu_finger: 0.6             # finger-book friction coefficient
  start: [0.0, -0.10, 3.141592653589793]   # table-frame x, y (m), theta (rad): the spine mirrored
  grasp:                     # T_tool_object: the spine between the finger pads, 2 cm deep
    xyz: [0.0, -0.015, 0.085]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task:
  goal: shelf_slot

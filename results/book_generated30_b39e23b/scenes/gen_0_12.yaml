# Generated (seed 0, scene 12, draw 0): 0 box(es) on the table, the book at (0.054, 0.170, -1.578).
name: gen_0_12
description: 'Generated (seed 0, scene 12, draw 0): 0 box(es) on the table, the book at (0.054, 0.170,
  -1.578).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.6842, -0.05]
  yaw: 0.277
  size: [0.6, 0.7]
  height: 0.7364
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.2213, -0.5543, 0.0]
    rpy: [0.0, 0.0, -1.293796]
  boxes:
  - name: shelf_side_a
    size: [0.02, 0.3, 1.3]
    pose:
      xyz: [-0.26, 0.0, 0.65]
  - name: shelf_side_b
    size: [0.02, 0.3, 1.3]
    pose:
      xyz: [0.26, 0.0, 0.65]
  - name: shelf_back
    size: [0.54, 0.02, 1.3]
    pose:
      xyz: [0.0, 0.16, 0.65]
  - name: shelf_board_low
    size: [0.5, 0.3, 0.02]
    pose:
      xyz: [0.0, 0.0, 0.5]
  - name: shelf_board_mid
    size: [0.5, 0.3, 0.02]
    pose:
      xyz: [0.0, 0.0, 0.95]
  - name: shelf_board_top
    size: [0.5, 0.3, 0.02]
    pose:
      xyz: [0.0, 0.0, 1.35]
  - name: shelf_books_a
    size: [0.2, 0.2, 0.28]
    pose:
      xyz: [-0.15, 0.05, 1.1]
  - name: shelf_books_b
    size: [0.2, 0.2, 0.28]
    pose:
      xyz: [0.15, 0.05, 1.1]
  slot:
    pose:
      xyz: [0.015, -0.0296, 1.0668]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles: []
object:
  type: book
  size: [0.2135, 0.2209, 0.0245]
  mass: 0.52
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.0538, 0.1701, -1.578]
  grasp:
    xyz: [0.0, -0.0123, 0.0905]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

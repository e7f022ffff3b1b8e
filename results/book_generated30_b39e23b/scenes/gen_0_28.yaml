# Generated (seed 0, scene 28, draw 0): 0 box(es) on the table, the book at (0.133, 0.226, 0.046).
name: gen_0_28
description: 'Generated (seed 0, scene 28, draw 0): 0 box(es) on the table, the book at (0.133, 0.226,
  0.046).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.894, -0.05]
  yaw: -0.1038
  size: [0.6, 0.7]
  height: 0.8375
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.1827, -0.7423, 0.0]
    rpy: [0.0, 0.0, -1.674596]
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
      xyz: [0.015, -0.0011, 1.1095]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles: []
object:
  type: book
  size: [0.2989, 0.2779, 0.0177]
  mass: 0.6616
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.1331, 0.2264, 0.046]
  grasp:
    xyz: [0.0, -0.0089, 0.119]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

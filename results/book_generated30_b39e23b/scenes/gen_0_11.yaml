# Generated (seed 0, scene 11, draw 1): 1 box(es) on the table, the book at (0.114, -0.147, -0.938).
name: gen_0_11
description: 'Generated (seed 0, scene 11, draw 1): 1 box(es) on the table, the book at (0.114, -0.147,
  -0.938).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.7701, -0.05]
  yaw: -0.1383
  size: [0.6, 0.7]
  height: 0.7067
  thickness: 0.04
bookshelf:
  pose:
    xyz: [0.9027, -0.7349, 0.0]
    rpy: [0.0, 0.0, -1.709096]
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
      xyz: [0.015, -0.0575, 1.068]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.0461, 0.0897, 0.1701]
  pose:
    xyz: [0.0373, 0.107, 0.085]
    rpy: [0.0, 0.0, -0.7367]
object:
  type: book
  size: [0.216, 0.165, 0.0561]
  mass: 0.8997
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.1145, -0.1468, -0.9385]
  grasp:
    xyz: [-0.0, -0.028, 0.0625]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

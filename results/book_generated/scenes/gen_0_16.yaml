# Generated (seed 0, scene 16, draw 2): 2 box(es) on the table, the book at (0.046, 0.036, -2.638).
name: gen_0_16
description: 'Generated (seed 0, scene 16, draw 2): 2 box(es) on the table, the book at (0.046, 0.036,
  -2.638).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.85, -0.05]
  yaw: 0.0
  size: [0.6, 0.7]
  height: 0.74
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.1, -0.72, 0.0]
    rpy: [0.0, 0.0, -1.5707963267948966]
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
      xyz: [0.015, -0.035, 1.1]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.099, 0.0587, 0.0864]
  pose:
    xyz: [-0.1606, 0.1979, 0.0432]
    rpy: [0.0, 0.0, 0.9578]
- name: box_b
  size: [0.0641, 0.081, 0.2127]
  pose:
    xyz: [0.041, -0.1724, 0.1063]
    rpy: [0.0, 0.0, -0.7707]
object:
  type: book
  size: [0.28, 0.21, 0.03]
  mass: 0.8
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.0457, 0.0356, -2.6378]
  grasp:
    xyz: [0.0, -0.015, 0.085]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

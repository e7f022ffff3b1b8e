# Generated (seed 0, scene 22, draw 0): 2 box(es) on the table, the book at (-0.074, -0.006, 1.888).
name: gen_0_22
description: 'Generated (seed 0, scene 22, draw 0): 2 box(es) on the table, the book at (-0.074, -0.006,
  1.888).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.8171, -0.05]
  yaw: -0.238
  size: [0.6, 0.7]
  height: 0.6822
  thickness: 0.04
bookshelf:
  pose:
    xyz: [0.961, -0.7768, 0.0]
    rpy: [0.0, 0.0, -1.808796]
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
      xyz: [0.015, -0.0721, 1.0639]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.0842, 0.1688, 0.2008]
  pose:
    xyz: [0.1109, -0.0031, 0.1004]
    rpy: [0.0, 0.0, 0.4392]
- name: box_b
  size: [0.0529, 0.0428, 0.0693]
  pose:
    xyz: [-0.2087, 0.1841, 0.0346]
    rpy: [0.0, 0.0, 0.6067]
object:
  type: book
  size: [0.2078, 0.1359, 0.0247]
  mass: 0.3139
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.0744, -0.0063, 1.8883]
  grasp:
    xyz: [0.0, -0.0123, 0.048]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

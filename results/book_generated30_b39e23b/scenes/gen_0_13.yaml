# Generated (seed 0, scene 13, draw 0): 1 box(es) on the table, the book at (0.029, 0.231, -1.870).
name: gen_0_13
description: 'Generated (seed 0, scene 13, draw 0): 1 box(es) on the table, the book at (0.029, 0.231,
  -1.870).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.7604, -0.05]
  yaw: -0.0595
  size: [0.6, 0.7]
  height: 0.767
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.045, -0.7854, 0.0]
    rpy: [0.0, 0.0, -1.630296]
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
      xyz: [0.015, -0.071, 1.0783]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.1196, 0.1337, 0.1432]
  pose:
    xyz: [0.1718, 0.0426, 0.0716]
    rpy: [0.0, 0.0, -0.207]
object:
  type: book
  size: [0.2366, 0.138, 0.0313]
  mass: 0.4599
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.0292, 0.2315, -1.8703]
  grasp:
    xyz: [-0.0, -0.0156, 0.049]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

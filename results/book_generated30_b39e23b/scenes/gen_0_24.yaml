# Generated (seed 0, scene 24, draw 1): 2 box(es) on the table, the book at (0.020, 0.215, -1.538).
name: gen_0_24
description: 'Generated (seed 0, scene 24, draw 1): 2 box(es) on the table, the book at (0.020, 0.215,
  -1.538).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.9268, -0.05]
  yaw: -0.0011
  size: [0.6, 0.7]
  height: 0.7291
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.2846, -0.675, 0.0]
    rpy: [0.0, 0.0, -1.571896]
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
      xyz: [0.015, -0.0205, 1.038]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.1023, 0.0401, 0.2415]
  pose:
    xyz: [-0.112, -0.0072, 0.1207]
    rpy: [0.0, 0.0, -1.2032]
- name: box_b
  size: [0.1767, 0.0874, 0.138]
  pose:
    xyz: [0.0477, -0.1961, 0.069]
    rpy: [0.0, 0.0, -1.2648]
object:
  type: book
  size: [0.1559, 0.239, 0.0217]
  mass: 0.3638
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.0203, 0.215, -1.5382]
  grasp:
    xyz: [0.0, -0.0109, 0.0995]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

# Generated (seed 0, scene 19, draw 0): 2 box(es) on the table, the book at (0.150, 0.157, 0.357).
name: gen_0_19
description: 'Generated (seed 0, scene 19, draw 0): 2 box(es) on the table, the book at (0.150, 0.157,
  0.357).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.7151, -0.05]
  yaw: -0.2545
  size: [0.6, 0.7]
  height: 0.6759
  thickness: 0.04
bookshelf:
  pose:
    xyz: [0.7408, -0.803, 0.0]
    rpy: [0.0, 0.0, -1.825296]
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
      xyz: [0.015, -0.0326, 1.0457]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.1869, 0.159, 0.1798]
  pose:
    xyz: [-0.1221, 0.0534, 0.0899]
    rpy: [0.0, 0.0, 0.9145]
- name: box_b
  size: [0.0996, 0.062, 0.0752]
  pose:
    xyz: [-0.103, -0.2518, 0.0376]
    rpy: [0.0, 0.0, 0.3592]
object:
  type: book
  size: [0.1714, 0.2148, 0.0188]
  mass: 0.3115
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.15, 0.1566, 0.3571]
  grasp:
    xyz: [0.0, -0.0094, 0.0874]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

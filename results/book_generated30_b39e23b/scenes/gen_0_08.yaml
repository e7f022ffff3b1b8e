# Generated (seed 0, scene 8, draw 1): 1 box(es) on the table, the book at (0.091, 0.192, 2.013).
name: gen_0_08
description: 'Generated (seed 0, scene 8, draw 1): 1 box(es) on the table, the book at (0.091, 0.192,
  2.013).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.7503, -0.05]
  yaw: -0.1847
  size: [0.6, 0.7]
  height: 0.7024
  thickness: 0.04
bookshelf:
  pose:
    xyz: [0.9726, -0.8167, 0.0]
    rpy: [0.0, 0.0, -1.755496]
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
      xyz: [0.015, -0.0705, 1.0754]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.1432, 0.1073, 0.0696]
  pose:
    xyz: [-0.0543, -0.2188, 0.0348]
    rpy: [0.0, 0.0, -1.3871]
object:
  type: book
  size: [0.2307, 0.1391, 0.0168]
  mass: 0.2426
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.0909, 0.1924, 2.0133]
  grasp:
    xyz: [0.0, -0.0084, 0.0496]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

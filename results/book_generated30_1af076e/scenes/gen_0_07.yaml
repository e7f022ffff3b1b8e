# Generated (seed 0, scene 7, draw 0): 2 box(es) on the table, the book at (-0.014, 0.209, 2.087).
name: gen_0_07
description: 'Generated (seed 0, scene 7, draw 0): 2 box(es) on the table, the book at (-0.014, 0.209,
  2.087).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.7906, -0.05]
  yaw: 0.269
  size: [0.6, 0.7]
  height: 0.8182
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.1512, -0.6769, 0.0]
    rpy: [0.0, 0.0, -1.301796]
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
      xyz: [0.015, -0.0179, 1.0379]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.0735, 0.1945, 0.1814]
  pose:
    xyz: [0.2352, 0.0807, 0.0907]
    rpy: [0.0, 0.0, -0.0002]
- name: box_b
  size: [0.0606, 0.0425, 0.2107]
  pose:
    xyz: [0.0992, -0.0015, 0.1053]
    rpy: [0.0, 0.0, -0.8031]
object:
  type: book
  size: [0.1558, 0.2443, 0.05]
  mass: 0.8564
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.0137, 0.2092, 2.0867]
  grasp:
    xyz: [0.0, -0.015, 0.1022]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

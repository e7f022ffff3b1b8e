# Generated (seed 0, scene 8, draw 0): 2 box(es) on the table, the book at (0.064, -0.092, 2.435).
name: gen_0_08
description: 'Generated (seed 0, scene 8, draw 0): 2 box(es) on the table, the book at (0.064, -0.092,
  2.435).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.631, -0.05]
  yaw: 0.0209
  size: [0.6, 0.7]
  height: 0.746
  thickness: 0.04
bookshelf:
  pose:
    xyz: [0.9596, -0.7533, 0.0]
    rpy: [0.0, 0.0, -1.549896]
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
      xyz: [0.015, -0.018, 1.092]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.1109, 0.0709, 0.1052]
  pose:
    xyz: [-0.1619, 0.2288, 0.0526]
    rpy: [0.0, 0.0, -1.5125]
- name: box_b
  size: [0.0666, 0.1906, 0.1135]
  pose:
    xyz: [-0.1705, 0.0851, 0.0567]
    rpy: [0.0, 0.0, -1.321]
object:
  type: book
  size: [0.264, 0.2441, 0.0175]
  mass: 0.5075
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.0642, -0.0915, 2.4353]
  grasp:
    xyz: [0.0, -0.015, 0.1021]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

# Generated (seed 0, scene 24, draw 0): 2 box(es) on the table, the book at (0.143, 0.175, -0.235).
name: gen_0_24
description: 'Generated (seed 0, scene 24, draw 0): 2 box(es) on the table, the book at (0.143, 0.175,
  -0.235).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.6497, -0.05]
  yaw: 0.1881
  size: [0.6, 0.7]
  height: 0.8442
  thickness: 0.04
bookshelf:
  pose:
    xyz: [0.981, -0.7336, 0.0]
    rpy: [0.0, 0.0, -1.382696]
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
      xyz: [0.015, -0.0678, 1.0648]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.0797, 0.1162, 0.0737]
  pose:
    xyz: [-0.039, 0.0203, 0.0368]
    rpy: [0.0, 0.0, 0.379]
- name: box_b
  size: [0.1938, 0.1462, 0.1245]
  pose:
    xyz: [0.1285, -0.1442, 0.0623]
    rpy: [0.0, 0.0, 1.2273]
object:
  type: book
  size: [0.2096, 0.1444, 0.0298]
  mass: 0.4059
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.1426, 0.1753, -0.2348]
  grasp:
    xyz: [0.0, -0.015, 0.0522]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

# Generated (seed 0, scene 6, draw 0): 1 box(es) on the table, the book at (-0.111, -0.162, -3.029).
name: gen_0_06
description: 'Generated (seed 0, scene 6, draw 0): 1 box(es) on the table, the book at (-0.111, -0.162,
  -3.029).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.8184, -0.05]
  yaw: 0.076
  size: [0.6, 0.7]
  height: 0.7566
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.2213, -0.6518, 0.0]
    rpy: [0.0, 0.0, -1.494796]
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
      xyz: [0.015, -0.063, 1.0659]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.0868, 0.0508, 0.1433]
  pose:
    xyz: [0.1453, -0.2704, 0.0716]
    rpy: [0.0, 0.0, 0.9231]
object:
  type: book
  size: [0.2118, 0.1541, 0.0464]
  mass: 0.6815
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.1106, -0.1617, -3.029]
  grasp:
    xyz: [-0.0, -0.0232, 0.0571]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

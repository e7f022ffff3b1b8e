# Generated (seed 0, scene 14, draw 0): 2 box(es) on the table, the book at (-0.073, 0.143, 2.785).
name: gen_0_14
description: 'Generated (seed 0, scene 14, draw 0): 2 box(es) on the table, the book at (-0.073, 0.143,
  2.785).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.7226, -0.05]
  yaw: 0.0415
  size: [0.6, 0.7]
  height: 0.7962
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.1004, -0.6912, 0.0]
    rpy: [0.0, 0.0, -1.529296]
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
      xyz: [0.015, -0.0672, 1.0766]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.0913, 0.0784, 0.2493]
  pose:
    xyz: [0.1555, -0.1671, 0.1247]
    rpy: [0.0, 0.0, -0.4218]
- name: box_b
  size: [0.1234, 0.0724, 0.2174]
  pose:
    xyz: [-0.1167, -0.0361, 0.1087]
    rpy: [0.0, 0.0, -1.1652]
object:
  type: book
  size: [0.2332, 0.1457, 0.0524]
  mass: 0.8012
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.073, 0.1432, 2.7848]
  grasp:
    xyz: [-0.0, -0.0262, 0.0529]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

# Generated (seed 0, scene 25, draw 0): 2 box(es) on the table, the book at (-0.029, 0.031, -2.509).
name: gen_0_25
description: 'Generated (seed 0, scene 25, draw 0): 2 box(es) on the table, the book at (-0.029, 0.031,
  -2.509).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.6018, -0.05]
  yaw: 0.2424
  size: [0.6, 0.7]
  height: 0.6798
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.1284, -0.6497, 0.0]
    rpy: [0.0, 0.0, -1.328396]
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
      xyz: [0.015, -0.0527, 1.0603]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.1487, 0.0665, 0.194]
  pose:
    xyz: [0.2007, 0.129, 0.097]
    rpy: [0.0, 0.0, -0.9272]
- name: box_b
  size: [0.1031, 0.1173, 0.0653]
  pose:
    xyz: [-0.0636, -0.232, 0.0327]
    rpy: [0.0, 0.0, -1.2627]
object:
  type: book
  size: [0.2005, 0.1747, 0.0543]
  mass: 0.8559
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.0288, 0.0305, -2.5094]
  grasp:
    xyz: [-0.0, -0.0272, 0.0674]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

# Generated (seed 0, scene 0, draw 0): 2 box(es) on the table, the book at (0.013, 0.221, 1.985).
name: gen_0_00
description: 'Generated (seed 0, scene 0, draw 0): 2 box(es) on the table, the book at (0.013, 0.221,
  1.985).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.6066, -0.05]
  yaw: 0.2477
  size: [0.6, 0.7]
  height: 0.8127
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.0779, -0.6832, 0.0]
    rpy: [0.0, 0.0, -1.323096]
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
      xyz: [0.015, -0.0584, 1.0828]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.1502, 0.1022, 0.0857]
  pose:
    xyz: [0.0096, -0.0921, 0.0428]
    rpy: [0.0, 0.0, 0.6958]
- name: box_b
  size: [0.0534, 0.1732, 0.2095]
  pose:
    xyz: [0.1495, -0.2219, 0.1048]
    rpy: [0.0, 0.0, -0.8188]
object:
  type: book
  size: [0.2455, 0.1632, 0.012]
  mass: 0.2164
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.0131, 0.2208, 1.9846]
  grasp:
    xyz: [0.0, -0.015, 0.0616]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

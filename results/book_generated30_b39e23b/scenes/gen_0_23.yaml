# Generated (seed 0, scene 23, draw 0): 2 box(es) on the table, the book at (-0.007, -0.082, 2.823).
name: gen_0_23
description: 'Generated (seed 0, scene 23, draw 0): 2 box(es) on the table, the book at (-0.007, -0.082,
  2.823).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.8655, -0.05]
  yaw: -0.2756
  size: [0.6, 0.7]
  height: 0.7552
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.0159, -0.8137, 0.0]
    rpy: [0.0, 0.0, -1.846396]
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
      xyz: [0.015, -0.0538, 1.0733]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.1553, 0.1121, 0.1183]
  pose:
    xyz: [0.0579, 0.2151, 0.0592]
    rpy: [0.0, 0.0, -0.3513]
- name: box_b
  size: [0.0424, 0.108, 0.1437]
  pose:
    xyz: [-0.1439, 0.2512, 0.0719]
    rpy: [0.0, 0.0, 0.8095]
object:
  type: book
  size: [0.2266, 0.1725, 0.0131]
  mass: 0.2304
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.0071, -0.0815, 2.8229]
  grasp:
    xyz: [0.0, -0.0065, 0.0663]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

# Generated (seed 0, scene 11, draw 0): 2 box(es) on the table, the book at (-0.143, -0.042, 0.303).
name: gen_0_11
description: 'Generated (seed 0, scene 11, draw 0): 2 box(es) on the table, the book at (-0.143, -0.042,
  0.303).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.6557, -0.05]
  yaw: 0.12
  size: [0.6, 0.7]
  height: 0.8434
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.0209, -0.6385, 0.0]
    rpy: [0.0, 0.0, -1.450796]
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
      xyz: [0.015, -0.0659, 1.074]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.1286, 0.0967, 0.0647]
  pose:
    xyz: [0.2035, -0.0081, 0.0324]
    rpy: [0.0, 0.0, -0.1404]
- name: box_b
  size: [0.1582, 0.096, 0.2377]
  pose:
    xyz: [0.1332, 0.242, 0.1189]
    rpy: [0.0, 0.0, 0.6312]
object:
  type: book
  size: [0.228, 0.1483, 0.0286]
  mass: 0.4352
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.1432, -0.0417, 0.3026]
  grasp:
    xyz: [0.0, -0.015, 0.0542]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

# Generated (seed 0, scene 15, draw 1): 2 box(es) on the table, the book at (-0.082, -0.159, -2.354).
name: gen_0_15
description: 'Generated (seed 0, scene 15, draw 1): 2 box(es) on the table, the book at (-0.082, -0.159,
  -2.354).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.9148, -0.05]
  yaw: -0.2275
  size: [0.6, 0.7]
  height: 0.7998
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.0192, -0.8076, 0.0]
    rpy: [0.0, 0.0, -1.798296]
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
      xyz: [0.015, -0.0693, 1.0937]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.061, 0.1164, 0.0787]
  pose:
    xyz: [0.1773, 0.1074, 0.0393]
    rpy: [0.0, 0.0, 0.3569]
- name: box_b
  size: [0.0901, 0.1457, 0.1591]
  pose:
    xyz: [-0.1222, 0.1957, 0.0796]
    rpy: [0.0, 0.0, -1.0921]
object:
  type: book
  size: [0.2674, 0.1414, 0.019]
  mass: 0.3233
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.0821, -0.1593, -2.3538]
  grasp:
    xyz: [0.0, -0.0095, 0.0507]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

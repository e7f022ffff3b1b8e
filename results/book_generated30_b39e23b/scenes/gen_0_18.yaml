# Generated (seed 0, scene 18, draw 0): 2 box(es) on the table, the book at (-0.121, -0.108, 1.747).
name: gen_0_18
description: 'Generated (seed 0, scene 18, draw 0): 2 box(es) on the table, the book at (-0.121, -0.108,
  1.747).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.7106, -0.05]
  yaw: -0.0467
  size: [0.6, 0.7]
  height: 0.7312
  thickness: 0.04
bookshelf:
  pose:
    xyz: [0.974, -0.6954, 0.0]
    rpy: [0.0, 0.0, -1.617496]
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
      xyz: [0.015, -0.0641, 1.1025]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.1094, 0.1543, 0.0642]
  pose:
    xyz: [0.1432, -0.165, 0.0321]
    rpy: [0.0, 0.0, 0.0385]
- name: box_b
  size: [0.1456, 0.0481, 0.0716]
  pose:
    xyz: [-0.0286, 0.1991, 0.0358]
    rpy: [0.0, 0.0, -0.8624]
object:
  type: book
  size: [0.285, 0.1519, 0.0322]
  mass: 0.6273
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.1206, -0.1084, 1.7471]
  grasp:
    xyz: [-0.0, -0.0161, 0.056]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

# Generated (seed 0, scene 5, draw 0): 3 box(es) on the table, the book at (-0.127, 0.006, -0.499).
name: gen_0_05
description: 'Generated (seed 0, scene 5, draw 0): 3 box(es) on the table, the book at (-0.127, 0.006,
  -0.499).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.7476, -0.05]
  yaw: 0.0672
  size: [0.6, 0.7]
  height: 0.6777
  thickness: 0.04
bookshelf:
  pose:
    xyz: [0.9699, -0.7522, 0.0]
    rpy: [0.0, 0.0, -1.503596]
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
      xyz: [0.015, -0.0362, 1.0636]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.1611, 0.1073, 0.2442]
  pose:
    xyz: [0.1626, 0.2039, 0.1221]
    rpy: [0.0, 0.0, 0.7679]
- name: box_b
  size: [0.0489, 0.1244, 0.144]
  pose:
    xyz: [0.0857, -0.0205, 0.072]
    rpy: [0.0, 0.0, 1.1736]
- name: box_c
  size: [0.1374, 0.1712, 0.1442]
  pose:
    xyz: [0.0466, -0.1822, 0.0721]
    rpy: [0.0, 0.0, -0.2955]
object:
  type: book
  size: [0.2073, 0.2076, 0.0306]
  mass: 0.5926
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.127, 0.0059, -0.4986]
  grasp:
    xyz: [-0.0, -0.0153, 0.0838]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

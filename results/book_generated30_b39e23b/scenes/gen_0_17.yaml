# Generated (seed 0, scene 17, draw 1): 2 box(es) on the table, the book at (-0.011, 0.105, -0.903).
name: gen_0_17
description: 'Generated (seed 0, scene 17, draw 1): 2 box(es) on the table, the book at (-0.011, 0.105,
  -0.903).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.8051, -0.05]
  yaw: 0.0744
  size: [0.6, 0.7]
  height: 0.6726
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.0542, -0.6971, 0.0]
    rpy: [0.0, 0.0, -1.496396]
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
      xyz: [0.015, -0.0457, 1.0794]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.1768, 0.0817, 0.0743]
  pose:
    xyz: [0.1751, -0.184, 0.0372]
    rpy: [0.0, 0.0, -1.0296]
- name: box_b
  size: [0.0455, 0.1126, 0.1792]
  pose:
    xyz: [0.1895, 0.1012, 0.0896]
    rpy: [0.0, 0.0, 0.7119]
object:
  type: book
  size: [0.2387, 0.1887, 0.0423]
  mass: 0.8574
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.011, 0.1049, -0.9028]
  grasp:
    xyz: [-0.0, -0.0211, 0.0744]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

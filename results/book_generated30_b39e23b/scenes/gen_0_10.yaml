# Generated (seed 0, scene 10, draw 0): 2 box(es) on the table, the book at (-0.108, -0.084, -2.423).
name: gen_0_10
description: 'Generated (seed 0, scene 10, draw 0): 2 box(es) on the table, the book at (-0.108, -0.084,
  -2.423).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.729, -0.05]
  yaw: -0.2867
  size: [0.6, 0.7]
  height: 0.7726
  thickness: 0.04
bookshelf:
  pose:
    xyz: [0.7019, -0.8443, 0.0]
    rpy: [0.0, 0.0, -1.857496]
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
      xyz: [0.015, -0.0636, 1.0724]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.1644, 0.0427, 0.1511]
  pose:
    xyz: [0.0865, 0.1835, 0.0756]
    rpy: [0.0, 0.0, 0.4606]
- name: box_b
  size: [0.1293, 0.0534, 0.1057]
  pose:
    xyz: [0.1643, -0.2393, 0.0529]
    rpy: [0.0, 0.0, -0.7256]
object:
  type: book
  size: [0.2248, 0.1529, 0.0409]
  mass: 0.6326
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.1084, -0.0842, -2.4228]
  grasp:
    xyz: [-0.0, -0.0204, 0.0565]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

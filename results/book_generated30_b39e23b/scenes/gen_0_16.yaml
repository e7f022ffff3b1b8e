# Generated (seed 0, scene 16, draw 0): 2 box(es) on the table, the book at (-0.150, -0.048, -0.751).
name: gen_0_16
description: 'Generated (seed 0, scene 16, draw 0): 2 box(es) on the table, the book at (-0.150, -0.048,
  -0.751).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.9727, -0.05]
  yaw: -0.1909
  size: [0.6, 0.7]
  height: 0.6867
  thickness: 0.04
bookshelf:
  pose:
    xyz: [0.9859, -0.8231, 0.0]
    rpy: [0.0, 0.0, -1.761696]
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
      xyz: [0.015, -0.0343, 1.0935]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.0945, 0.0835, 0.0952]
  pose:
    xyz: [0.136, 0.0764, 0.0476]
    rpy: [0.0, 0.0, -0.3285]
- name: box_b
  size: [0.0977, 0.0648, 0.0844]
  pose:
    xyz: [0.0747, 0.2506, 0.0422]
    rpy: [0.0, 0.0, 0.3488]
object:
  type: book
  size: [0.2669, 0.2115, 0.046]
  mass: 1.1685
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.1496, -0.0479, -0.751]
  grasp:
    xyz: [-0.0, -0.023, 0.0858]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

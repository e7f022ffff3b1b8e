# Generated (seed 0, scene 20, draw 0): 2 box(es) on the table, the book at (0.123, -0.066, -1.895).
name: gen_0_20
description: 'Generated (seed 0, scene 20, draw 0): 2 box(es) on the table, the book at (0.123, -0.066,
  -1.895).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.8599, -0.05]
  yaw: 0.2122
  size: [0.6, 0.7]
  height: 0.7334
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.207, -0.714, 0.0]
    rpy: [0.0, 0.0, -1.358596]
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
      xyz: [0.015, -0.0681, 1.0934]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.1144, 0.1046, 0.1591]
  pose:
    xyz: [-0.1239, -0.1427, 0.0795]
    rpy: [0.0, 0.0, 0.9162]
- name: box_b
  size: [0.1478, 0.0688, 0.0878]
  pose:
    xyz: [0.0245, 0.1757, 0.0439]
    rpy: [0.0, 0.0, -1.4589]
object:
  type: book
  size: [0.2667, 0.1438, 0.0172]
  mass: 0.2968
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.1228, -0.0656, -1.895]
  grasp:
    xyz: [0.0, -0.0086, 0.0519]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

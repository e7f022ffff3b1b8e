# Generated (seed 0, scene 1, draw 0): 3 box(es) on the table, the book at (0.068, 0.078, -3.116).
name: gen_0_01
description: 'Generated (seed 0, scene 1, draw 0): 3 box(es) on the table, the book at (0.068, 0.078,
  -3.116).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.9826, -0.05]
  yaw: -0.1582
  size: [0.6, 0.7]
  height: 0.6617
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.2275, -0.717, 0.0]
    rpy: [0.0, 0.0, -1.728996]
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
      xyz: [0.015, -0.0355, 1.1018]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.0453, 0.0935, 0.1101]
  pose:
    xyz: [-0.0309, -0.1883, 0.055]
    rpy: [0.0, 0.0, 0.6353]
- name: box_b
  size: [0.1148, 0.1323, 0.1646]
  pose:
    xyz: [-0.2042, -0.2528, 0.0823]
    rpy: [0.0, 0.0, 1.4165]
- name: box_c
  size: [0.0632, 0.1662, 0.2359]
  pose:
    xyz: [-0.2251, 0.1329, 0.118]
    rpy: [0.0, 0.0, 0.0778]
object:
  type: book
  size: [0.2835, 0.2091, 0.05]
  mass: 1.3338
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.0677, 0.0784, -3.1161]
  grasp:
    xyz: [-0.0, -0.025, 0.0846]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

# Generated (seed 0, scene 17, draw 0): 0 box(es) on the table, the book at (-0.130, 0.107, -1.345).
name: gen_0_17
description: 'Generated (seed 0, scene 17, draw 0): 0 box(es) on the table, the book at (-0.130, 0.107,
  -1.345).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.6659, -0.05]
  yaw: -0.0325
  size: [0.6, 0.7]
  height: 0.8008
  thickness: 0.04
bookshelf:
  pose:
    xyz: [0.8714, -0.8024, 0.0]
    rpy: [0.0, 0.0, -1.603296]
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
      xyz: [0.015, -0.0099, 1.0621]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles: []
object:
  type: book
  size: [0.2041, 0.2603, 0.0504]
  mass: 1.2049
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.1302, 0.1069, -1.3452]
  grasp:
    xyz: [0.0, -0.015, 0.1101]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

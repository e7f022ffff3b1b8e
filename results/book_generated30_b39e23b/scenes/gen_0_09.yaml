# Generated (seed 0, scene 9, draw 0): 0 box(es) on the table, the book at (0.017, 0.159, 3.060).
name: gen_0_09
description: 'Generated (seed 0, scene 9, draw 0): 0 box(es) on the table, the book at (0.017, 0.159,
  3.060).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.8678, -0.05]
  yaw: -0.2049
  size: [0.6, 0.7]
  height: 0.8347
  thickness: 0.04
bookshelf:
  pose:
    xyz: [0.9744, -0.7634, 0.0]
    rpy: [0.0, 0.0, -1.775696]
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
      xyz: [0.015, -0.0012, 1.0776]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles: []
object:
  type: book
  size: [0.2351, 0.2776, 0.0218]
  mass: 0.6402
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.0172, 0.1587, 3.0597]
  grasp:
    xyz: [0.0, -0.0109, 0.1188]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

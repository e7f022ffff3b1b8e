# Generated (seed 0, scene 27, draw 0): 0 box(es) on the table, the book at (-0.059, 0.246, 0.593).
name: gen_0_27
description: 'Generated (seed 0, scene 27, draw 0): 0 box(es) on the table, the book at (-0.059, 0.246,
  0.593).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.962, -0.05]
  yaw: 0.0526
  size: [0.6, 0.7]
  height: 0.7876
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.3619, -0.7889, 0.0]
    rpy: [0.0, 0.0, -1.518196]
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
      xyz: [0.015, -0.0374, 1.0929]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles: []
object:
  type: book
  size: [0.2658, 0.2053, 0.0201]
  mass: 0.4936
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.0588, 0.246, 0.5927]
  grasp:
    xyz: [0.0, -0.01, 0.0827]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

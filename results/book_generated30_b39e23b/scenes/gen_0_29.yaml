# Generated (seed 0, scene 29, draw 0): 1 box(es) on the table, the book at (0.137, 0.021, -1.502).
name: gen_0_29
description: 'Generated (seed 0, scene 29, draw 0): 1 box(es) on the table, the book at (0.137, 0.021,
  -1.502).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.9114, -0.05]
  yaw: -0.0948
  size: [0.6, 0.7]
  height: 0.7297
  thickness: 0.04
bookshelf:
  pose:
    xyz: [0.9947, -0.8207, 0.0]
    rpy: [0.0, 0.0, -1.665596]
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
      xyz: [0.015, -0.0415, 1.0353]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.0561, 0.0418, 0.1061]
  pose:
    xyz: [0.057, 0.2617, 0.0531]
    rpy: [0.0, 0.0, 0.377]
object:
  type: book
  size: [0.1505, 0.197, 0.019]
  mass: 0.2535
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.1366, 0.0207, -1.5015]
  grasp:
    xyz: [0.0, -0.0095, 0.0785]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

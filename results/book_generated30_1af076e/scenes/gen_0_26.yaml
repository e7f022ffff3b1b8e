# Generated (seed 0, scene 26, draw 0): 3 box(es) on the table, the book at (0.122, -0.082, 1.517).
name: gen_0_26
description: 'Generated (seed 0, scene 26, draw 0): 3 box(es) on the table, the book at (0.122, -0.082,
  1.517).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.7991, -0.05]
  yaw: 0.1638
  size: [0.6, 0.7]
  height: 0.8297
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.3131, -0.7304, 0.0]
    rpy: [0.0, 0.0, -1.406996]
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
      xyz: [0.015, -0.0128, 1.1084]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.089, 0.1513, 0.1802]
  pose:
    xyz: [-0.1713, -0.0167, 0.0901]
    rpy: [0.0, 0.0, 1.3026]
- name: box_b
  size: [0.11, 0.0963, 0.1219]
  pose:
    xyz: [0.0697, 0.2555, 0.061]
    rpy: [0.0, 0.0, -0.609]
- name: box_c
  size: [0.0578, 0.1573, 0.0994]
  pose:
    xyz: [-0.1665, 0.2304, 0.0497]
    rpy: [0.0, 0.0, -1.1759]
object:
  type: book
  size: [0.2967, 0.2545, 0.0482]
  mass: 1.6378
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.1221, -0.0819, 1.5166]
  grasp:
    xyz: [0.0, -0.015, 0.1073]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

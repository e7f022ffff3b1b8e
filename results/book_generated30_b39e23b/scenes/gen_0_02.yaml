# Generated (seed 0, scene 2, draw 2): 1 box(es) on the table, the book at (0.061, -0.055, -1.040).
name: gen_0_02
description: 'Generated (seed 0, scene 2, draw 2): 1 box(es) on the table, the book at (0.061, -0.055,
  -1.040).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.7785, -0.05]
  yaw: 0.0786
  size: [0.6, 0.7]
  height: 0.6512
  thickness: 0.04
bookshelf:
  pose:
    xyz: [0.9871, -0.6792, 0.0]
    rpy: [0.0, 0.0, -1.492196]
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
      xyz: [0.015, -0.0525, 1.0411]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.0498, 0.1329, 0.1368]
  pose:
    xyz: [0.0208, 0.1461, 0.0684]
    rpy: [0.0, 0.0, -0.2897]
object:
  type: book
  size: [0.1622, 0.175, 0.0434]
  mass: 0.5544
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.0614, -0.0553, -1.0395]
  grasp:
    xyz: [-0.0, -0.0217, 0.0675]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

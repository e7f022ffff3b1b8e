# Generated (seed 0, scene 2, draw 0): 1 box(es) on the table, the book at (-0.006, -0.082, -0.115).
name: gen_0_02
description: 'Generated (seed 0, scene 2, draw 0): 1 box(es) on the table, the book at (-0.006, -0.082,
  -0.115).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.658, -0.05]
  yaw: -0.1038
  size: [0.6, 0.7]
  height: 0.6731
  thickness: 0.04
bookshelf:
  pose:
    xyz: [0.7665, -0.7415, 0.0]
    rpy: [0.0, 0.0, -1.674596]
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
      xyz: [0.015, -0.0478, 1.0411]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.0965, 0.0793, 0.2131]
  pose:
    xyz: [-0.1108, -0.2618, 0.1066]
    rpy: [0.0, 0.0, 0.1977]
object:
  type: book
  size: [0.1621, 0.1844, 0.0401]
  mass: 0.5394
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.0061, -0.0824, -0.1153]
  grasp:
    xyz: [0.0, -0.015, 0.0722]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

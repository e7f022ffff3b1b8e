# Generated (seed 0, scene 4, draw 0): 1 box(es) on the table, the book at (0.090, 0.096, 0.685).
name: gen_0_04
description: 'Generated (seed 0, scene 4, draw 0): 1 box(es) on the table, the book at (0.090, 0.096,
  0.685).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.7787, -0.05]
  yaw: -0.1682
  size: [0.6, 0.7]
  height: 0.8043
  thickness: 0.04
bookshelf:
  pose:
    xyz: [0.972, -0.8374, 0.0]
    rpy: [0.0, 0.0, -1.738996]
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
      xyz: [0.015, -0.0617, 1.1013]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.1906, 0.1153, 0.2249]
  pose:
    xyz: [-0.127, 0.1907, 0.1125]
    rpy: [0.0, 0.0, 0.5691]
object:
  type: book
  size: [0.2825, 0.1566, 0.0305]
  mass: 0.6072
  mu_table: 0.35
  mu_finger: 0.6
  start: [0.0896, 0.096, 0.685]
  grasp:
    xyz: [-0.0, -0.0152, 0.0583]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

# Generated (seed 0, scene 15, draw 0): 1 box(es) on the table, the book at (-0.122, 0.224, -1.778).
name: gen_0_15
description: 'Generated (seed 0, scene 15, draw 0): 1 box(es) on the table, the book at (-0.122, 0.224,
  -1.778).'
robot:
  name: herb
  base:
    xyz: [0.0, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  arm: right_arm
  start: home
table:
  center: [0.6739, -0.05]
  yaw: 0.2898
  size: [0.6, 0.7]
  height: 0.7995
  thickness: 0.04
bookshelf:
  pose:
    xyz: [1.1948, -0.6243, 0.0]
    rpy: [0.0, 0.0, -1.280996]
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
      xyz: [0.015, -0.0567, 1.0817]
      rpy: [0.0, -1.5707963267948966, 0.0]
    size: [0.1, 0.3, 0.38]
obstacles:
- name: box_a
  size: [0.1753, 0.1703, 0.1688]
  pose:
    xyz: [-0.0269, -0.1167, 0.0844]
    rpy: [0.0, 0.0, -0.2146]
object:
  type: book
  size: [0.2433, 0.1666, 0.0488]
  mass: 0.8901
  mu_table: 0.35
  mu_finger: 0.6
  start: [-0.1217, 0.2239, -1.7778]
  grasp:
    xyz: [0.0, -0.015, 0.0633]
    rpy: [1.5707963267948966, 0.0, 3.141592653589793]
task: {goal: shelf_slot}

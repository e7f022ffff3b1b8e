# A heavy drill on a table in front of the two-arm torso: slide it before lifting it outward.
name: drill_01
description: "Heavy drill far out on the table; reconfigure it so that the lift stays within torque limits."
robot:
  name: arms
  base: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
  arm: right_arm
  start: home
table:
  center: [0.85, -0.15]
  yaw: 0.0
  size: [0.80, 1.00]
  height: 0.74
  thickness: 0.04
obstacles: []
object:
  type: drill
  parts:                     # object frame: origin at the footprint centre on the table
    - {name: battery, type: box, size: [0.11, 0.08, 0.06], pose: {xyz: [0.0, 0.0, 0.03]}}
    - {name: handle, type: box, size: [0.045, 0.055, 0.13], pose: {xyz: [0.0, 0.0, 0.125]}}
    - {name: body, type: cylinder, radius: 0.035, length: 0.24,
       pose: {xyz: [0.04, 0.0, 0.225], rpy: [0.0, 1.5707963267948966, 0.0]}}
  mass: 2.0                  # kg: a small impact drill with its battery
  com: [0.02, 0.0, 0.12]     # object frame, m
  footprint: [0.11, 0.08]    # the battery's base: the support rectangle, m
  mu_table: 0.4
  mu_finger: 0.8
  start: [0.25, 0.05, 0.0]   # table-frame x, y (m), theta (rad)
  grasp:                     # T_tool_object: the handle's middle between the finger pads
    xyz: [-0.125, 0.0, 0.0]
    rpy: [1.5707963267948966, 0.0, 1.5707963267948966]
task:
  goal: pose
  pose: {xyz: [0.80, -0.50, 1.00], rpy: [0.0, 0.0, -0.7853981633974483]}   # after the lift: held out, body pointing forward-right

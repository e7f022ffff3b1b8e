# The Barrett WAM's drives: how joint torques reach the motors, and what the motors can hold.
#
# A joint torque vector tau_j comes from the motor torques tau_m through the cable transmissions:
# motor angles are joint_to_motor @ joint angles, so (by virtual work) tau_j = joint_to_motor^T tau_m
# and tau_m = joint_to_motor^-T tau_j. Joints 2-3 share motors 2 and 3 (Barrett's shoulder cable
# differential) and joints 5-6 share motors 5 and 6 (the wrist differential), so their limits are
# coupled: a lift is within limits when every |tau_m| is at most its motor's continuous torque.
#
# Sources:
#   joint_to_motor: libbarrett, config/wam7w.conf, low_level.j2mp (rows: motors, columns: joints).
#   motor_continuous_torque: Barrett support wiki, "WAM Specifications: Motors" -- max continuous
#     torque 1.490 N m (motors 1-4), 0.356 N m (5-6), 0.091 N m (7).
# Peak torques are higher; continuous is the safe figure for holding a payload for seconds.
motor_continuous_torque: [1.490, 1.490, 1.490, 1.490, 0.356, 0.356, 0.091]
joint_to_motor:
  - [-42.0,    0.0,      0.0,     0.0,  0.0,  0.0,    0.0]
  - [  0.0,  28.25, -16.8155,     0.0,  0.0,  0.0,    0.0]
  - [  0.0, -28.25, -16.8155,     0.0,  0.0,  0.0,    0.0]
  - [  0.0,    0.0,      0.0,   -18.0,  0.0,  0.0,    0.0]
  - [  0.0,    0.0,      0.0,     0.0,  9.7, -9.7,    0.0]
  - [  0.0,    0.0,      0.0,     0.0,  9.7,  9.7,    0.0]
  - [  0.0,    0.0,      0.0,     0.0,  0.0,  0.0, -14.93]

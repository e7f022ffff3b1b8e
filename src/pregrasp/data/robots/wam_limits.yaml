# The Barrett WAM's joint acceleration limits (velocity and position limits are the URDF's).
#
# Barrett does not publish per-joint acceleration or jerk limits. These are conservative choices,
# within the 20 rad/s^2 the execution issue allows: 10 rad/s^2 for the shoulder and elbow (joints
# 1-4 move the whole arm through cable drives: the largest inertia, the lowest natural frequency)
# and 20 rad/s^2 for the wrist (joints 5-7, light links). No jerk limit is stated.
acceleration: [10.0, 10.0, 10.0, 10.0, 20.0, 20.0, 20.0]
source: "not published by Barrett: conservative choice, 10 rad/s^2 (joints 1-4), 20 rad/s^2 (5-7); wam_limits.yaml"

# Universal Robots' arms (UR5, UR5e): joint acceleration limits (velocities and positions: the URDF).
#
# UR publishes no per-joint acceleration limit in its datasheets. The figure UR itself uses is the
# default joint acceleration of URScript's movej, a = 1.4 rad/s^2 (UR Script Manual), taken here on
# every joint: what a UR controller does when nothing else is said. No jerk limit is stated.
acceleration: [1.4, 1.4, 1.4, 1.4, 1.4, 1.4]
source: "URScript movej default joint acceleration, 1.4 rad/s^2 (UR Script Manual); ur_limits.yaml"

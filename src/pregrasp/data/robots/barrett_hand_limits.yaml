# The BarrettHand's finger joint acceleration limits (velocity and position limits are the URDF's).
#
# Barrett does not publish finger accelerations. The fingers are light (0.05 kg links) and close
# fully in about 1 s; 10 rad/s^2 brings a finger to the URDF's 1 rad/s in 0.1 s. No jerk limit.
acceleration: [10.0, 10.0, 10.0, 10.0, 10.0, 10.0]
source: "not published by Barrett: conservative choice, 10 rad/s^2 on every finger joint; barrett_hand_limits.yaml"

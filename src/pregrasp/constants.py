"""The few numbers several modules share, each defined once (task-specific numbers are task facts:
data/tasks/<type>.yaml; a robot's are its robot file).

- ``MOTION_RESOLUTION``: the most any point of the robot (or the held object) moves between two
  configurations that are checked: the exact whole-robot check, the sphere model's motion checks,
  the sampled planners' motions and the optimizer's final check.
- ``CONTACT_TOLERANCE``: a penetration shallower than this is numerical noise, not contact.
- ``STABILITY_MARGIN``: an object's centre of mass stays this far inside the table top (the
  scene's check of its start, the push lattice, the book's start set).
- ``PUSH_SPEED``: the pushed object's speed, and the hand's coming into contact (slow enough for
  the quasi-static model: docs/design.md §4).
- ``MAX_JOINT_STEP``: the largest joint change between consecutive poses an arm follows along a
  push (a larger one is an IK branch switch, not a motion).
"""

MOTION_RESOLUTION = 0.01  # m
CONTACT_TOLERANCE = 1e-4  # m
STABILITY_MARGIN = 0.02  # m
PUSH_SPEED = 0.03  # m/s
MAX_JOINT_STEP = 0.25  # rad
GRAVITY = 9.81  # m/s^2

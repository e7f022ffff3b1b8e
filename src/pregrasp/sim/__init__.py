"""Plans run in physics (MuJoCo): the robot from its URDF and the scene's boxes, the object as a
free body on a support of many contacts, the robot's joints servoed along the plan's timed
segments, and a report of where the object ends up."""

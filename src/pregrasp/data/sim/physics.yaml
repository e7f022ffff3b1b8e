# Physics of `pregrasp simulate` (MuJoCo): every parameter in one place, each with why.
timestep: 0.001        # s: pushes move the book at 3 cm/s (30 um per step); the stiff contacts below
                       # need a timestep at most half their time constant
integrator: implicitfast   # stable with stiff contacts and the weld, without the full implicit cost
cone: elliptic         # the true friction cone: a pyramidal cone over-states friction off its axes,
                       # which turns a pushed box about the wrong centre
solver: Newton         # converges in a few iterations on the small contact sets here
iterations: 50
impratio: 10.0         # friction 10x stiffer than the normal direction (MuJoCo's advice with elliptic cones)
contact_solref: [0.002, 1.0]  # s, damping ratio: MuJoCo's contacts are soft, and a slowly slipping soft
                       # contact carries less than mu N: at its default (0.02 s) a pushed book turns as on
                       # viscous friction (the centre of rotation 42 % off Coulomb theory); the stiffest the
                       # timestep allows (2 dt) brings it within 15 % (tests/test_sim.py); for the
                       # support, the world and the object's hull
hand_solref: [0.002, 1.0]  # the hand's contacts as stiff: a softer hand contact creeps along the pushed face
                       # (at 0.02 s the centre of rotation is 35 % off theory)
support_grid: [9, 7]   # support contacts under the book (along its length, width): a flat, evenly
                       # supported book, the quasi-static model's assumption; few contacts let the
                       # friction moment of a sliding, turning box be over-stated by MuJoCo
support_radius: 0.001  # m: the support contacts' spheres (the book's bottom face, 1 mm up)
hand_friction: null    # null: the scene's mu_finger, between the hand and the book
table_friction: null   # null: the scene's mu_table, between the book's support contacts and the table
weld_solref: [0.005, 1.0]  # the grasp's weld (--weld): stiff (5 ms time constant), critically damped
# A hand that closes (plan schema 8) holds the object by its fingers' contacts and friction: from
# its close segment to its open one each finger joint is a position servo whose gain and torque cap
# (the URDF's effort) are its finger's share of the grip (the plan's grip_shares: the squeeze
# balanced, a thumb against two fingers at twice their force), aiming past the planned contact by
# what presses there with finger_grip of the cap; before and after, the fingers are held open as
# rigid parts of the hand (a large armature: a light finger dof would yield within a step under the
# pushing contact, which changes the push; measured, tests/test_sim.py).
finger_kp: [200.0, 5000.0]  # a turning finger's (N m/rad) and a sliding finger's (N/m) servo gain at a
                       # share of 1: stiff enough that the pinch barely moves under the book's weight
                       # (a saturated servo has none: a pinch of two saturated fingers drifts sideways,
                       # measured with the Panda), light enough for 1 ms steps (omega dt < 0.6)
finger_grip: 0.8       # below the caps: the servos stay springs, so the pinch keeps its stiffness
finger_min_share: 0.1  # a finger whose grip share is 0 (it touches nothing) still servos to its place
finger_armature: [0.001, 10.0]  # kg m^2: grasping (a finger's own inertia scale, 1 ms steps stable
                       # at kp 20: omega dt 0.14), and rigid
contact_margin: 0.0005 # m: contacts begin this far out (so the push's 1 mm press is felt)
unexpected_depth: 0.002  # m: a contact not allowed by the plan is reported when deeper than this
check_every: 10        # steps between contact reports (10 ms)
goal_tolerance: {distance: 0.02, angle_deg: 10.0}  # the book "in the slot": within this of the goal

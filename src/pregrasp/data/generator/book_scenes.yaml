# Random book scenes for `pregrasp scenes generate`: everything not drawn here is the template's
# (the robot, the shelf's boxes, the goal). Distances in m, angles in rad. Every valid draw is kept,
# whether or not a plan exists: `scenes generate` reports the infeasible ones as such.
template: book_01            # a shipped scene (or a path to one)
obstacles:
  count: [0, 3]              # drawn uniformly, inclusive
  size_xy: [0.04, 0.20]      # each side of a box's footprint
  height: [0.06, 0.25]
  yaw: [-1.5707963, 1.5707963]
  edge_margin: 0.02          # a box's footprint stays this far inside the table top
  clearance: 0.03            # from the book's start footprint and from the other boxes
book:
  x: [-0.15, 0.15]           # table-frame range of the book's start position
  y: [-0.20, 0.25]
  theta: [-3.1415927, 3.1415927]
book_size:                   # optional (absent: the template's book, grasp and slot)
  length: [0.15, 0.30]       # along the spine
  width: [0.12, 0.28]        # across it
  thickness: [0.01, 0.06]
  density: 450.0             # kg/m^3: the mass follows the size (the template's book: 0.8 kg)
# (the grasp holds the spine as deep as the template's does, the book's mid-plane where the
#  template's is, and the slot, sized to the book, puts its spine as far inside the opening and
#  its end on the same board)
table:                       # optional (absent: the template's table)
  distance: [0.6, 1.0]       # world x of the top's centre: how far in front of the robot
  height: [0.65, 0.85]       # world z of the top
  yaw: [-0.3, 0.3]
shelf:                       # optional (absent: the template's shelf): moved with the table, then by
  offset_x: [-0.10, 0.15]    # this along the table's x
  offset_y: [-0.05, 0.10]    # and this away from its -y edge (the template's gap kept at 0)
attempts: 200                # draws per scene before giving up (each one validated)

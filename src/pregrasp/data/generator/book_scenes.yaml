# Random book scenes for `pregrasp scenes generate`: everything not drawn here is the template's
# (robot, table, bookshelf and slot, the book, its grasp, the goal). Distances in m, angles in rad.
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
attempts: 200                # draws per scene before giving up (each one validated)

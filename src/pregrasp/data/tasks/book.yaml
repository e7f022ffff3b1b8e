# The book task's facts (paper Sec. VI-A): how the book is held, lifted, placed and where it may be
# grasped. Read by pregrasp.tasks.facts; every field is documented in docs/tasks.md.
type: book
held_object:
  sphere_tolerance: 0.015    # m: the held book's spheres protrude at most this beyond it (48 spheres)
liftoff:
  fraction: 0.05             # of the transport: the book rests on (rises from) its support over this
  contact_depth: 0.002       # m: its lowest points stay at most this deep in the support there
  lifted_clearance: 0.001    # m: a sampled transport keeps the book this far above the table after
  lifts: [0.06, 0.04, 0.025] # m: a sampled transport starts by lifting the book straight up this far
grasp:
  approach: [0.10, 0.08, 0.065]  # m: the hand slides onto the spine along its approach axis from this far
  release: 0.10              # m: and leaves the placed book the same way
  spine_step: 0.03           # m: the grasp set's points along the spine this far apart, over the
                             # stretch where the fingers hold the spine with the book's centre of
                             # mass between them (BookTask.grasp_set)
  turned_over: true          # and both palm orientations about the spine, where the goal accepts
                             # the book turned over (a slot's turned_over, default true)
  depth_step: 0.01           # m: where a grasp's overhang band is empty (a narrow book: the hand
  depth_max: 0.05            # needs more overhang than the book's centre of mass allows), the hand
                             # farther out from the spine, this finely up to this far, at the least
                             # depth whose band holds one (pregrasp.tasks.grasps)
  bite: 0.01                 # m: there every closed finger touches the book at least this far in
                             # from the spine
  arms: every                # the arm that grasps: the scene's, or where it reaches no goal or no
                             # S, another with its hand (HERB's left arm; pregrasp.tasks.task_for)
start_set:                   # S: the spine parallel to a table edge, overhanging it (the graspable rule)
  rule: table_edge
  overhang: 0.08             # m: preferred; moved into the book's band (BookTask.overhang_band)
  overhang_step: 0.0         # m: S holds the band's overhangs this far apart too (0: the preferred
                             # only; at 0.01 ur5_book_01's S grows from 88 to 686 poses and its seed-0
                             # plan, a 1.1 m push, leaves the book off the table in physics)
  step: 0.01                 # m: S is discretized along each edge this finely
reconfiguration:
  model: push                # realised by a planar push path (pregrasp.push) and the pushing arm
  end_tolerance: {distance: 0.005, angle_deg: 1.0}  # the push ends at the grasp's object pose
  snap_reach: 0.03           # m: where no push reaches o_tau, o_tau may move this far to a lattice pose
  replans: 100               # the push is searched again this often without the edges whose hand
                             # placement the pushing arm could not take (book_03 needs 31-48)
  pushing_arms: every        # every arm with the planning arm's hand may push (BookTask.pushers)
optimizer:                   # ChompOptions fields (tuned on book_01; README "Settings"); the rest defaults
  obstacle_weight: 30.0
  obstacle_eps: 0.1          # m
  self_weight: 30.0
  s0: 1.0                    # speed floor: static parts of the arm count as much as moving ones
algorithms: [reconfiguration, pregrasp, startset, fixed_start]

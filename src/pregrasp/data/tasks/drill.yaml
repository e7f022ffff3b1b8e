# The drill task's facts (paper Sec. VI-B): a heavy object slid on the table, then lifted to a pose
# within the motors' limits. Read by pregrasp.tasks.facts; every field is documented in docs/tasks.md.
type: drill
held_object:
  sphere_tolerance: 0.015    # m
liftoff:
  fraction: 0.1              # of the lift: the drill rises from the table over this
  contact_depth: 0.002       # m
  lifted_clearance: 0.001    # m
  lifts: [0.06, 0.04, 0.025] # m
grasp:
  approach: [0.10, 0.08, 0.065]  # m: the hand closes on the handle moving along its approach axis
  release: 0.10              # m
start_set:
  rule: table_plane          # the drill flat on the table anywhere (14); the start cost decides
  overhang: 0.0
  step: 0.01
  stability_margin: 0.05     # m: the drill's footprint this far inside the table top
reconfiguration:
  model: slide               # realised by sliding the grasped drill on the table (Cartesian line)
  weights: {beta_f: 1.0, beta_d: 10.0, rho: 0.0}   # the start cost (16): ours (see the drill report)
  end_tolerance: {distance: 0.005, angle_deg: 1.0}
  snap_reach: 0.0
optimizer:                   # ChompOptions fields (pregrasp.chomp.optimizer); the rest its defaults
  obstacle_weight: 10.0
  obstacle_eps: 0.12         # m
  self_weight: 10.0
  s0: 1.0                    # speed floor, as the book's: the arm kept off obstacles at the slow start
  min_iterations: all        # every run takes all its iterations (the drill benchmark's protocol)
algorithms: [reconfiguration, startset, fixed_start, posture]

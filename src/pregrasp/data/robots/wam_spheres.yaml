# Collision sphere model of one Barrett WAM with its Barrett hand (DESIGN.md section 6: the model
# of the original planner, placed in this package's URDF link frames).
# One deliberate change: finger spheres are r 0.035 (inner) and 0.03 (tip), not 0.04. A Barrett
# finger is about 2.5 cm wide, and with r 0.04 every spine grasp of a book overhanging a table
# edge by less than half its width puts the lower fingertip sphere into the table.
# Link names are relative to an arm prefix ("right_", "left_" or ""), given by the robot file.
# center: metres, in the link's frame.  radius: metres.
spheres:
  - {name: shoulder, link: wam_base, center: [0.22, 0.14, 0.346], radius: 0.15}
  - {name: upper_arm_1, link: wam3, center: [0.0, 0.0, 0.2], radius: 0.06}
  - {name: upper_arm_2, link: wam3, center: [0.0, 0.0, 0.3], radius: 0.06}
  - {name: upper_arm_3, link: wam3, center: [0.0, 0.0, 0.4], radius: 0.06}
  - {name: upper_arm_4, link: wam3, center: [0.0, 0.0, 0.5], radius: 0.06}
  - {name: elbow, link: wam4, center: [0.0, 0.0, 0.0], radius: 0.06}
  - {name: forearm_1, link: wam5, center: [0.0, 0.0, 0.1], radius: 0.06}
  - {name: forearm_2, link: wam5, center: [0.0, 0.0, 0.2], radius: 0.06}
  - {name: forearm_3, link: wam5, center: [0.0, 0.0, 0.3], radius: 0.06}
  - {name: hand, link: wam7, center: [0.0, 0.0, 0.1], radius: 0.06}
  - {name: f1_inner, link: f1_prox, center: [0.0, 0.0, 0.035], radius: 0.035}
  - {name: f1_tip, link: f1_dist, center: [0.0, 0.0, 0.028], radius: 0.03}
  - {name: f2_inner, link: f2_prox, center: [0.0, 0.0, 0.035], radius: 0.035}
  - {name: f2_tip, link: f2_dist, center: [0.0, 0.0, 0.028], radius: 0.03}
  - {name: f3_inner, link: f3_prox, center: [0.0, 0.0, 0.035], radius: 0.035}
  - {name: f3_tip, link: f3_dist, center: [0.0, 0.0, 0.028], radius: 0.03}

# Link pairs never checked against each other: neighbours along the chain, which overlap by
# construction (the elbow's spheres touch both arm segments), and the rigid hand assembly.
self_collision_exclude:
  - [wam_base, wam1]
  - [wam_base, wam2]
  - [wam_base, wam3]
  - [wam1, wam2]
  - [wam1, wam3]
  - [wam2, wam3]
  - [wam3, wam4]
  - [wam3, wam5]
  - [wam4, wam5]
  - [wam4, wam6]
  - [wam5, wam6]
  - [wam5, wam7]
  - [wam6, wam7]
  - [wam5, hand]
  - [wam6, hand]
  - [wam7, hand]
  - [wam5, f1_prox]
  - [wam5, f2_prox]
  - [wam5, f3_prox]
  - [wam7, f1_prox]
  - [wam7, f2_prox]
  - [wam7, f3_prox]
  - [wam7, f1_dist]
  - [wam7, f2_dist]
  - [wam7, f3_dist]
  - [hand, f1_prox]
  - [hand, f2_prox]
  - [hand, f3_prox]
  - [hand, f1_dist]
  - [hand, f2_dist]
  - [hand, f3_dist]
  - [f1_prox, f1_dist]
  - [f2_prox, f2_dist]
  - [f3_prox, f3_dist]
  - [f1_prox, f2_prox]
  - [f1_prox, f2_dist]
  - [f1_dist, f2_prox]
  - [f1_dist, f2_dist]
  - [f1_prox, f3_prox]
  - [f1_prox, f3_dist]
  - [f1_dist, f3_prox]
  - [f1_dist, f3_dist]
  - [f2_prox, f3_prox]
  - [f2_prox, f3_dist]
  - [f2_dist, f3_prox]
  - [f2_dist, f3_dist]

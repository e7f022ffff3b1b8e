# Spheres covering HERB's (stand-in) torso box on herb_frame: 0.5 x 0.25 x 0.3 m centred at
# (-0.15, -0.15, 0.05) in that frame (see the URDF). They let the optimizer keep the arm off the torso.
spheres:
  - {name: torso_1, link: herb_frame, center: [-0.32, -0.15, 0.05], radius: 0.15}
  - {name: torso_2, link: herb_frame, center: [-0.15, -0.15, 0.05], radius: 0.15}
  - {name: torso_3, link: herb_frame, center: [0.02, -0.15, 0.05], radius: 0.15}

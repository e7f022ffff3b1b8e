# Spheres covering the (stand-in) torso box of the arms platform: 0.5 x 0.25 x 0.4 m centred at
# (-0.15, -0.15, 0.0) in that frame (see the URDF). They let the optimizer keep the arm off the torso.
spheres:
  - {name: torso_1, link: torso, center: [-0.32, -0.15, 0.0], radius: 0.15}
  - {name: torso_2, link: torso, center: [-0.15, -0.15, 0.0], radius: 0.15}
  - {name: torso_3, link: torso, center: [0.02, -0.15, 0.0], radius: 0.15}

# The 6-cable, 6-DOF Robocrane-like robot of Section VI of Gouttefarde et al. (2011), Table I.
# Two drawing points at each vertex of a triangle at z = 8 m, two attachment points at each
# vertex of a triangular platform.
name: robocrane-6x6
description: >
  Table I of the paper. 10 mm steel cable, 0.343 kg/m. The paper gives no modulus:
  EA = 7.85e6 N is chosen here (E = 100 GPa, a common effective modulus for stranded
  steel wire rope, over the 78.5 mm^2 nominal section of a 10 mm rope).
gravity: 9.81
platform:
  mass: 50.0
  center_of_mass: [0, 0, 0]
  payload: {min: 0.0, max: 450.0}
cable:
  linear_density: 0.343
  axial_stiffness: 7.85e6
  # Table I gives no tension limits: 10 N keeps the cables taut, 20 kN is about a third of
  # the breaking load of a 10 mm steel wire rope.
  tension: {min: 10.0, max: 20000.0}
cables:
  - {anchor: [-6.982, -4, 8], attachment: [-0.693, 0.4, 0]}
  - {anchor: [-6.982, -4, 8], attachment: [0, -0.8, 0]}
  - {anchor: [6.982, -4, 8], attachment: [0, -0.8, 0]}
  - {anchor: [6.982, -4, 8], attachment: [0.693, 0.4, 0]}
  - {anchor: [0, 8, 8], attachment: [0.693, 0.4, 0]}
  - {anchor: [0, 8, 8], attachment: [-0.693, 0.4, 0]}
workspace:
  # the paper's desired workspace: radius 2.5 m, from z = 0 to z = 5 m
  cylinder: {center: [0, 0, 0], radius: 2.5, height: 5.0}

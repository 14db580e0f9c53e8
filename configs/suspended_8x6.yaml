# An 8-cable, 6-DOF suspended robot of large size: the test bed of the redundant case (m > n)
# and the demo robot of wrenchset.
#
# Frame: four masts on the corners of a 40 m x 30 m rectangle, two winches on each mast
# 25 m up, 0.5 m apart along the two sides of the rectangle that meet at the mast.
# Platform: a 1.6 m x 1.2 m frame whose eight attachment points lie on its top face, 0.5 m
# above the centre of mass (which hangs below them, so the platform is a stable pendulum).
# The two cables of a mast cross over to the platform corners of the two neighbouring masts
# (mast (+x, +y) pulls the corners (+x, -y) and (-x, +y)). Crossing gives the wrench matrix
# a good condition at the centre of the workspace (about 3.5 in the chord basis) and lets
# the robot resist yaw as well as roll and pitch.
#
# Checked when the file was written (linear programme on the chord forces of the parabolic
# model, chord forces kept between 100 N and the tension limit less the cable weight, every
# pose of a 5 x 5 x 5 grid of the workspace box, payload 0 and 500 kg): every pose holds its
# platform, with chord forces up to about 11.5 kN; the centre also holds 0.1 rad of roll or
# pitch and 0.2 rad of yaw. With every vertex of the required set below as well (disturbance
# box and the 500 N push), 94 % of the grid poses are feasible: the two low edges of the box
# (x = +-15 m at z = 3 m) are not, which makes the robot a useful demonstration of the
# wrench-feasible workspace.
name: suspended-8x6
description: >
  Large suspended robot, 40 m x 30 m x 25 m, 300 kg platform with 0-500 kg payload,
  12 mm steel wire rope. Eight cables for six degrees of freedom.
gravity: 9.81
platform:
  mass: 300.0                     # kg: frame, winch-free platform with tool plate
  center_of_mass: [0, 0, 0]       # m, platform frame; the attachments are 0.5 m above it
  payload: {min: 0.0, max: 500.0} # kg, carried at the centre of mass
cable:
  # 12 mm 6x36 IWRC steel wire rope: about 0.58 kg/m, minimum breaking load about 90 kN.
  linear_density: 0.58            # kg/m
  # EA with E = 100 GPa (effective modulus of stranded rope) over the 113.1 mm^2 nominal
  # section of a 12 mm rope, the convention of configs/robocrane_6x6.yaml.
  axial_stiffness: 1.131e7        # N
  # max: breaking load over a safety factor of 5; min: keeps the winch drums spooling.
  tension: {min: 100.0, max: 18000.0}   # N
cables:
  # mast (+20, +15)
  - {name: "NE-1", anchor: [20.0, 14.5, 25.0], attachment: [0.8, -0.6, 0.5]}
  - {name: "NE-2", anchor: [19.5, 15.0, 25.0], attachment: [-0.8, 0.6, 0.5]}
  # mast (-20, +15)
  - {name: "NW-1", anchor: [-20.0, 14.5, 25.0], attachment: [-0.8, -0.6, 0.5]}
  - {name: "NW-2", anchor: [-19.5, 15.0, 25.0], attachment: [0.8, 0.6, 0.5]}
  # mast (-20, -15)
  - {name: "SW-1", anchor: [-20.0, -14.5, 25.0], attachment: [-0.8, 0.6, 0.5]}
  - {name: "SW-2", anchor: [-19.5, -15.0, 25.0], attachment: [0.8, -0.6, 0.5]}
  # mast (+20, -15)
  - {name: "SE-1", anchor: [20.0, -14.5, 25.0], attachment: [0.8, 0.6, 0.5]}
  - {name: "SE-2", anchor: [19.5, -15.0, 25.0], attachment: [-0.8, -0.6, 0.5]}
workspace:
  # 30 m x 20 m x 17 m: 5 m inside the masts in plan, from 3 m above ground to 5 m under
  # the winches.
  box: {min: [-15.0, -10.0, 3.0], max: [15.0, 10.0, 20.0]}
required:
  # Wind on the platform and the reaction of a handling tool, at O_B in the fixed frame,
  # on top of the weight of platform and payload.
  disturbance:
    force:  {min: [-200, -200, -100], max: [200, 200, 100]}   # N
    moment: {min: [-50, -50, -50], max: [50, 50, 50]}         # N m
  wrenches:
    - [500, 0, 0, 0, 0, 0]        # N, N m: pushing a load along x

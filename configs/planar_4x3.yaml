# A 4-cable planar robot: 3 DOF in the vertical x-z plane (x, z and the rotation about y),
# a fully constrained frame with two winches at the top and two at the bottom.
#
# Frame: a 12 m wide, 8 m tall rectangle in the plane y = 0, a winch at each corner.
# Platform: a 1.0 m x 0.6 m plate. The two top cables cross (the left winch pulls the
# right top corner) and so do the two bottom cables: crossed pairs keep the rotation about
# y controllable over the whole workspace, where parallel pairs lose it at the sides.
# The bottom cables rise from their winches to the platform, so their largest tension is
# at the platform end B_i, not at the winch (docs/conventions.md, tension along a cable).
#
# Checked when the file was written (linear programme on the chord forces of the parabolic
# model, a 9 x 9 grid of the workspace, payload 0 and 20 kg, the disturbance box below):
# every pose is held with chord forces between 100 N and about 2.9 kN, and the centre also
# at +-0.3 rad of rotation about y.
name: planar-4x3
description: >
  Planar fully constrained robot, 12 m x 8 m frame in the x-z plane, 40 kg platform with
  0-20 kg payload, 6 mm steel wire rope. Four cables for three degrees of freedom.
motion: planar
gravity: 9.81
platform:
  mass: 40.0                      # kg
  center_of_mass: [0, 0, 0]       # m; y must be 0 for a planar robot
  payload: {min: 0.0, max: 20.0}  # kg
cable:
  linear_density: 0.14            # kg/m, 6 mm steel wire rope
  # E = 100 GPa over the 28.3 mm^2 nominal section of a 6 mm rope
  axial_stiffness: 2.83e6         # N
  tension: {min: 100.0, max: 5000.0}   # N; about a fifth of the breaking load
anchors:                          # m, fixed frame, y = 0
  - [-6.0, 0.0, 8.0]              # top left
  - [6.0, 0.0, 8.0]               # top right
  - [-6.0, 0.0, 0.0]              # bottom left
  - [6.0, 0.0, 0.0]               # bottom right
attachments:                      # m, platform frame, y = 0; one per anchor, in the same order
  - [0.5, 0.0, 0.3]               # top right corner of the plate (crossed)
  - [-0.5, 0.0, 0.3]              # top left corner
  - [0.5, 0.0, -0.3]              # bottom right corner (crossed)
  - [-0.5, 0.0, -0.3]             # bottom left corner
workspace:
  # a flat box in the x-z plane: min[1] = max[1] = 0
  box: {min: [-4.0, 0.0, 1.5], max: [4.0, 0.0, 6.5]}
required:
  disturbance:
    force:  {min: [-100, 0, -100], max: [100, 0, 100]}   # N; Fy must stay 0 in the plane
    moment: {min: [0, -20, 0], max: [0, 20, 0]}         # N m; only My acts in the plane

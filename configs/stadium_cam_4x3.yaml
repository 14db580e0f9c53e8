# A 4-cable point-mass camera robot over a football stadium: 3 DOF (the camera's position),
# every cable attached at the platform origin, and the cables weighing several times more
# than the camera.
#
# Frame: four roof points of the stands, on the corners of a 130 m x 90 m rectangle 45 m
# above the pitch (a 105 m x 68 m field). Camera head 25 kg with up to 5 kg of lens and
# housing. Each cable is a 10 mm jacketed hybrid rope (aramid strength member around the
# power and fibre-optic conductors) of about 0.30 kg/m: from 22 m to 147 m of it hang from
# each roof point, and the four together weigh 950-1190 N against the camera's 245-295 N.
#
# Checked when the file was written (linear programme on the chord forces of the parabolic
# model, a 7 x 7 x 7 grid of the workspace box, payload 0 and 5 kg, every vertex of the
# disturbance box below): every pose is held with chord forces from 100 N up to about 2 kN.
# With so light a load the tensions stay low and the sag is large: at the least-tension
# distribution the validity ratio of the parabolic model (Eq 13) falls to about 0.25, which
# is where the catenary models matter.
name: stadium-cam-4x3
description: >
  Stadium camera robot, 130 m x 90 m at 45 m height, 25 kg camera with 0-5 kg payload,
  heavy 0.30 kg/m hybrid cables. Point mass, four cables for three degrees of freedom.
motion: point
gravity: 9.81
platform:
  mass: 25.0                      # kg, camera head
  payload: {min: 0.0, max: 5.0}   # kg, lens and housing
cable:
  linear_density: 0.30            # kg/m, jacketed aramid/copper/fibre rope
  # EA of the aramid strength member: E = 60 GPa over about 50 mm^2.
  axial_stiffness: 3.0e6          # N
  # max: about a fifth of the rope's breaking load; min: keeps the sheaves loaded.
  tension: {min: 100.0, max: 10000.0}   # N
cables:                           # attachments default to the platform origin
  - {name: "NE", anchor: [65.0, 45.0, 45.0]}
  - {name: "NW", anchor: [-65.0, 45.0, 45.0]}
  - {name: "SW", anchor: [-65.0, -45.0, 45.0]}
  - {name: "SE", anchor: [65.0, -45.0, 45.0]}
workspace:
  # over the whole 105 m x 68 m field, from 5 m to 30 m above the grass
  box: {min: [-52.5, -34.0, 5.0], max: [52.5, 34.0, 30.0]}
required:
  disturbance:
    # gusts on the camera housing, at the camera, fixed frame
    force: {min: [-30, -30, -20], max: [30, 30, 20]}   # N

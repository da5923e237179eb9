# The break: a frozen 15-ball rack on the foot spot of a 9-ft table, the cue ball behind the head
# string (x < -0.635 m) shot at 11 m/s straight at the head ball (a powerful break, REFERENCE.md).
# The camera stands behind the head end and looks down the table at the rack; a 1/120 s shutter
# (as 60 fps video) opening at 0.25 s, just after the cue ball has hit the rack (0.136 s).
camera:
  eye: [-2.55, -0.3, 1.75]
  look_at: [0.2, 0.0, 0.0]
  up: [0, 0, 1]
  fov: 34
  width: 800
  height: 500
  shutter_open: 0.25
  shutter: 0.008333
  spp: 64
lights:
  - {center: [-0.65, 0.0, 1.3], size: [0.9, 0.5], radiance: [11, 11, 10.5]}
  - {center: [0.65, 0.0, 1.3], size: [0.9, 0.5], radiance: [11, 11, 10.5]}
table:
  kind: pool
rack:
  kind: eight
  gap: 0
shot:
  ball: 0
  speed: 11
  aim: 0
  side: 0
  follow: 0
  elevation: 0
sim:
  until: 60
balls:
  - {number: 0, at: [-0.9, 0.0]}

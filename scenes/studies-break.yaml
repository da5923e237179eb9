# The break used by the studies (make tradeoffs, bench-model, the extremes tests): the same set-up
# as scenes/break.yaml — a frozen 15-ball rack on the foot spot of a 9-ft table, the cue ball behind
# the head string shot at 11 m/s straight at the head ball — kept here so that the figures in
# docs/tradeoffs.md do not move when the demo's scene changes.
camera:
  eye: [0.0, -2.0, 2.8]
  look_at: [0.0, 0.0, 0.0]
  up: [0, 0, 1]
  fov: 36
  width: 800
  height: 500
  shutter_open: 0.1
  shutter: 0.008333
  spp: 64
lights:
  - {center: [-0.65, 0.0, 1.6], size: [1.0, 0.6], radiance: [6, 6, 6]}
  - {center: [0.65, 0.0, 1.6], size: [1.0, 0.6], radiance: [6, 6, 6]}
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

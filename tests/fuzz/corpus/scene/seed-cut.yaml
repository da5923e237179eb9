# A cut shot for the studies (make tradeoffs): the cue ball, shot at 3 m/s with no spin, hits the
# 1 ball about a quarter-ball thick; both then run into the cushions and roll out. Few contacts and
# none simultaneous: the plainest case of a fixed-step integrator converging to the event-based
# solution as its step shrinks (docs/tradeoffs.md; the break is the hard case).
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
shot:
  ball: 0
  speed: 3
  aim: 0
sim:
  until: 30
balls:
  - {number: 0, at: [-0.6, 0.0]}
  - {number: 1, at: [0.3, 0.04]}

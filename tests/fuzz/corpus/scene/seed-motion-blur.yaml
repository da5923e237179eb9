# The seed's scene (a 2007 ray-tracing course page, "Pool Balls in Motion"): the cue ball rolls in
# from the left and stops against the 1 ball, which then runs off to the right; the rest sit in a
# loose cluster behind the line of the shot. Motion is linear between keyframes and the balls rest
# outside them ("objects are in motion only between the start and end times").
camera:
  eye: [0, -1.1, 0.55]
  look_at: [0, 0.15, 0]
  up: [0, 0, 1]
  fov: 28
  width: 450
  height: 300
  shutter_open: 0
  shutter: 0.5
  spp: 144
table:
  kind: cloth
balls:
  - number: 0
    keyframes:
      - {t: 0.0, at: [-0.50, 0]}
      - {t: 0.25, at: [-0.05715, 0]}
  - number: 1
    keyframes:
      - {t: 0.2, at: [0, 0]}
      - {t: 1.3, at: [1.5, 0]}
  # numbers turned up towards the camera, which looks down at about 25 degrees (a turn of -25
  # degrees about x takes the -y disc up)
  - {number: 2,  at: [-0.42, 0.24], orientation: {axis: [1, 0, 0], angle: -25}}
  - {number: 3,  at: [-0.34, 0.33], orientation: {axis: [1, 0, 0], angle: -25}}
  - {number: 4,  at: [-0.25, 0.25], orientation: {axis: [1, 0, 0], angle: -25}}
  - {number: 5,  at: [-0.17, 0.37], orientation: {axis: [1, 0, 0], angle: -25}}
  - {number: 6,  at: [-0.09, 0.27], orientation: {axis: [1, 0, 0], angle: -25}}
  - {number: 7,  at: [0.00, 0.40], orientation: {axis: [1, 0, 0], angle: -25}}
  - {number: 8,  at: [0.02, 0.23], orientation: {axis: [1, 0, 0], angle: -25}}
  - {number: 9,  at: [0.10, 0.33], orientation: {axis: [1, 0, 0], angle: -25}}
  - {number: 10, at: [0.18, 0.24], orientation: {axis: [1, 0, 0], angle: -25}}
  - {number: 11, at: [0.26, 0.36], orientation: {axis: [1, 0, 0], angle: -25}}
  - {number: 12, at: [0.33, 0.26], orientation: {axis: [1, 0, 0], angle: -25}}
  - {number: 13, at: [0.40, 0.42], orientation: {axis: [1, 0, 0], angle: -25}}
  - {number: 14, at: [0.45, 0.30], orientation: {axis: [1, 0, 0], angle: -25}}
  - {number: 15, at: [-0.05, 0.52], orientation: {axis: [1, 0, 0], angle: -25}}

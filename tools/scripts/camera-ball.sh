# camera-ball.sh — sourced by tools/scripts/camera-study.sh and tools/scripts/tradeoffs-sensor.sh: the one scene
# both measure. camera_ball_scene FILE [CAMERA-LINES] writes it: the 1 ball at 8 m/s along x (a
# ball of the break) under an overhead camera, 360x240, 64 spp, exposed for 1/60 s (30 fps,
# 180 degrees) centred on t = 0; CAMERA-LINES (indented two spaces) go into its camera section.
camera_ball_scene() {
    cat > "$1" <<EOF
camera:
  eye: [0, 0, 1.5]
  look_at: [0, 0, 0]
  up: [0, 1, 0]
  fov: 20
  width: 360
  height: 240
  spp: 64
  fps: 30
  shutter_angle: 180
  shutter_open: -0.0083333333333333332
${2:-}
lights:
  - {center: [0.3, 0.2, 1.3], size: [0.9, 0.5], radiance: [11, 11, 10.5]}
table: {kind: cloth}
balls:
  - number: 1
    keyframes:
      - {t: -0.5, at: [-4.0, 0.0]}
      - {t: 0.5, at: [4.0, 0.0]}
EOF
}

base: base.yaml
vary:
  shot.speed: [1, 60]
  camera.preset: [none, broadcast]
random:
  count: 2
  seed: 1
  set:
    shot.side: {choice: [0, 0.5, -0.3]}
outputs: [image, coverage, streaks]
format: png

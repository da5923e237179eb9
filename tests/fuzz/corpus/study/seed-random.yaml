base: base.yaml
random:
  count: 5
  seed: 7
  set:
    shot.speed: {uniform: [0.5, 16]}
    shot.aim: {normal: [0, 1]}
    balls.1.at.1: {uniform: [-0.01, 0.01]}
outputs: [summary, traj, events]
max_events: 1000

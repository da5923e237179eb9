rack: {kind: nine, gap: 0.001, jitter: 0.0005, seed: 7}
shot: {speed: 8, aim: 0.5}
balls:
  - {number: 0, at: [-0.8, 0]}

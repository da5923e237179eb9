table: {kind: cloth}
shot: {ball: 0, speed: 3, side: 0.3, follow: -0.4}
balls:
  - {number: 0, at: [0, 0]}
  - {number: 5, at: [0.3, 0.01]}

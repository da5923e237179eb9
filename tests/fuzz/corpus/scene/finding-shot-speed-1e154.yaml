shot: {speed: 1.3e154}
balls:
  - {number: 0, at: [0, 0]}

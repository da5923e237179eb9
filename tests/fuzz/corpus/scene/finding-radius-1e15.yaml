balls:
  - {number: 0, radius: 1e15, at: [0, 0]}

# make bench: the Monte-Carlo breaks, as a study (tools/scripts/study-bench.sh runs it; bench-sim --breaks
# is the same idea inside the engine, with its internal checks). Each job draws the cue ball's
# place behind the head string, a speed of 0-16 m/s, an aim of ±4° (towards the rack from
# most places; unlike bench-sim the aim does not depend on the place), tip offsets and
# (one break in five) an elevation, and a frozen or gapped, jittered or exact rack; simulated for
# up to 300 s. The manifest's invariants column is the check: `ok`, or what failed.
base: ../scenes/break.yaml
vary:
  sim.until: [300]
random:
  count: 1000000
  seed: 1
  set:
    balls.0.at.0: {uniform: [-1.14, -0.64]}
    balls.0.at.1: {uniform: [-0.1, 0.1]}
    shot.speed: {uniform: [0, 16]}
    shot.aim: {uniform: [-4, 4]}
    shot.side: {uniform: [-0.35, 0.35]}
    shot.follow: {uniform: [-0.35, 0.35]}
    shot.elevation: {choice: [0, 0, 0, 0, 0, 0, 0, 0, 10, 25]}
    rack.gap: {choice: [0, 0, 0, 0, 0, 0.00025, 0.0005, 0.001, 0.0015, 0.002]}
    rack.jitter: {choice: [0, 0, 0, 0, 0, 0.0001, 0.0002, 0.0003, 0.0004, 0.0005]}
    rack.seed: {choice: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]}
outputs: [summary]

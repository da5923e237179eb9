# make bench: random breaks of the 15-ball rack, only the cue shot drawn (so that the bare
# simulation, `breakshot-study --bench-bare`, can apply the same draws without the study around
# it). tools/scripts/study-bench.sh runs it with another count.
base: ../scenes/break.yaml
random:
  count: 1000000
  seed: 1
  set:
    shot.speed: {uniform: [0.5, 16]}
    shot.aim: {uniform: [-2, 2]}
    shot.side: {uniform: [-0.5, 0.5]}
    shot.follow: {uniform: [-0.5, 0.5]}
outputs: [summary]
